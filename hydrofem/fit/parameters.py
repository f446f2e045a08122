"""The parameters :func:`hydrofem.fit_spectrum` can fit (names, units, descriptions); the
command line lists them in ``hydrofem fit --help``."""

#: Every parameter name, its unit and its description.
PARAMETERS = {
    "tension": ("N", "axial tension F_T"),
    "floor_gap": ("m", "distance to the floor (needs a GammaTable over several gaps)"),
    "scale": ("data/m^2", "responsivity^2 multiplying G_W"),
    "background": ("data/Hz", "white detection floor"),
    "flicker": ("data", "1/f background coefficient: flicker / f"),
    "x0": ("1", "measurement position / length"),
    "intrinsic_quality_factor": ("1", "Q_int of a viscous structural loss on every mode"),
    "youngs_modulus": ("Pa", "Young's modulus E (moves every f_n as sqrt(E))"),
}
