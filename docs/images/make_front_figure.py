"""Draws docs/images/front_spectrum.png, the README's and the getting-started page's figure.

The paper's beam in air at x0 = 1/4: the 11-mode noise spectrum G_W(x0, f) of paper eq. eq:gx
with Sader's blade in unbounded fluid (the paper's theory) and with the FEM Gamma of the real
93 nm section in the paper's box at the two floor gaps of the built-in ``paper-air`` case
(the Gamma table is the one ``hydrofem run`` builds, so a warm disk cache makes this instant).

Run: ``python docs/images/make_front_figure.py`` (from anywhere).
"""

from pathlib import Path

import numpy as np

import hydrofem
from hydrofem.fem import Rectangle
from hydrofem.hydrodynamics import SaderBlade
from hydrofem.report.plotting import floor_gap_colours, plot_spectrum
from hydrofem.tables import GammaTable

OUT = Path(__file__).resolve().parent / "front_spectrum.png"
X0 = 0.25


def main() -> None:
    case = hydrofem.load_case("paper-air")
    beam = case.beam
    f = np.geomspace(case.f_min, case.f_max, 6000)
    section = Rectangle(width=beam.width, thickness=beam.thickness)
    table = GammaTable.build(section, case.wall_gap, list(case.floor_gaps), case.reynolds_grid(),
                             progress=False, **dict(case.fem))
    blade = hydrofem.noise_spectrum(beam, case.fluid, SaderBlade(), X0, f)
    colours = floor_gap_colours(case.floor_gaps)
    comparison, styles = {}, {}
    for gap in sorted(case.floor_gaps, reverse=True):
        label = f"FEM, $l_f$ = {gap * 1e6:g} $\\mu$m"
        comparison[label] = hydrofem.noise_spectrum(beam, case.fluid, table.at_floor_gap(gap),
                                                    X0, f)
        styles[label] = colours[gap]
    plot_spectrum(blade, OUT, title="paper's beam in air, $x_0$ = 1/4", comparison=comparison,
                  show_modes=False, label="Sader blade, unbounded", colours=styles)
    print(f"wrote {OUT} ({OUT.stat().st_size / 1e3:.0f} kB)")


if __name__ == "__main__":
    main()
