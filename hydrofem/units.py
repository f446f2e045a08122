"""Display units: the factors that turn SI values into the units the paper prints.

Every public function of hydrofem takes and returns SI values. Tables, reports, figures and the
command line print the paper's units instead; they convert with these factors (and only with
these), so that "nm^2/GHz" means the same number everywhere::

    f_mhz = f * HZ_TO_MHZ                 # Hz -> MHz
    g = psd * PSD_TO_NM2_PER_GHZ          # m^2/Hz -> nm^2/GHz (1 nm^2/GHz = 1e-27 m^2/Hz)
"""

#: Hz -> MHz.
HZ_TO_MHZ = 1e-6
#: Hz -> kHz.
HZ_TO_KHZ = 1e-3
#: one-sided PSD m^2/Hz -> nm^2/GHz (the paper's G_W unit).
PSD_TO_NM2_PER_GHZ = 1e27
#: m -> um.
M_TO_UM = 1e6
#: m -> nm.
M_TO_NM = 1e9
#: m^2 -> nm^2 (autocorrelation C(t)).
M2_TO_NM2 = 1e18
#: s -> us.
S_TO_US = 1e6
