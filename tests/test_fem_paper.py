"""The paper's beam from the FEM Gamma table: peak tables tab:air-x0p25-fn / -gwn (issue 3).

One cold table build (21 Re x 2 floor gaps, P4, ~10-17 s on 2 cores), so the module is marked
``slow``: the default run (``-m "not slow"``) skips it, ``python -m pytest -q -m slow`` runs it
(CI runs both). The full-resolution comparison with every mode's deviation is in
``hydrofem reproduce`` / validation/.
"""

import numpy as np
import pytest

from hydrofem import AIR, noise_spectrum
from hydrofem.fem import Rectangle
from hydrofem.report.paper import AIR_QUARTER_PEAK_MHZ, AIR_QUARTER_PEAK_PSD_NM2_PER_GHZ, PAPER_BEAM
from hydrofem.tables import GammaTable, reynolds_grid

pytestmark = pytest.mark.slow  # cold P4 table build of the paper's section


@pytest.fixture(scope="module")
def peaks():
    section = Rectangle(PAPER_BEAM.width, PAPER_BEAM.thickness)
    table = GammaTable.build(section, 10e-6, [2e-6, 10e-6], reynolds_grid(1e-3, 1e2, 21),
                             order=4, progress=False)
    f = np.geomspace(1e6, 5e7, 200)
    out = {}
    for gap, key in ((10e-6, "10um"), (2e-6, "2um")):
        s = noise_spectrum(PAPER_BEAM, AIR, table.at_floor_gap(gap), 0.25, f)
        p = s.peaks()
        assert all(q.is_maximum for q in p)
        out[key] = (np.array([q.frequency for q in p]) / 1e6, np.array([q.psd for q in p]) * 1e27)
    return out


@pytest.mark.parametrize("key", ["10um", "2um"])
def test_peak_frequencies_match_theory(peaks, key):
    # Measured |deviation| <= 0.06 % for all 11 modes (the paper's 3D simulation: up to 1.03 %).
    # 0.1 %: the finite thickness adds ~5 % to Gamma' (T0 Gamma' ~ 1e-2, so f_p moves ~0.03 %).
    f, _ = peaks[key]
    np.testing.assert_allclose(f, AIR_QUARTER_PEAK_MHZ[f"theory_{key}"], rtol=1e-3)


def test_peak_psd_unbounded_is_thickness_shifted_blade(peaks):
    # l_f = 10 um is the unbounded Sader-blade column. Our section is 93 nm thick, whose
    # Gamma'' is 2-3.5 % above the zero-thickness blade (validation/fem_convergence.py), so
    # every peak must sit 2-5 % *below* the blade column (measured -3.3 % ... -3.8 %).
    _, g = peaks["10um"]
    deviation = g / AIR_QUARTER_PEAK_PSD_NM2_PER_GHZ["theory_10um"] - 1
    assert np.all((deviation < -0.02) & (deviation > -0.05)), deviation


def test_peak_psd_near_floor_against_tung_column(peaks):
    # l_f = 2 um: the paper's theory column uses Tung et al.'s near-wall fit (coefficients not
    # available here), a fit of stated few-% accuracy that also omits the thickness; the
    # paper's own 3D simulation departs from it by up to 9.2 %. Measured: -0.1 % (mode 1) to
    # -8.6 % (mode 11), so 10 %.
    _, g = peaks["2um"]
    np.testing.assert_allclose(g, AIR_QUARTER_PEAK_PSD_NM2_PER_GHZ["theory_2um"], rtol=0.10)


def test_floor_lowers_the_first_peak(peaks):
    # Paper Sec. IV: the first air peak drops by 18.7 % when the floor comes from 10 to 2 um
    # (3D simulation; its theory columns give 20.6 %). Measured here: 17.6 %.
    drop = 1 - peaks["2um"][1][0] / peaks["10um"][1][0]
    assert 0.15 < drop < 0.21
    # and the floor effect fades with mode number (Stokes layer thinner than the gap)
    ratio = peaks["2um"][1] / peaks["10um"][1]
    assert ratio[0] < ratio[5] < ratio[10] < 1.0
