"""Sader's analytic hydrodynamic functions against independent references."""

import sys
from pathlib import Path

import mpmath as mp
import numpy as np
import pytest

from hydrofem import AIR, WATER, Fluid
from hydrofem.hydrodynamics import (
    BLADE_FIT_RANGE,
    HydrodynamicModel,
    SaderBlade,
    SaderCylinder,
    VanEysdenSader,
)


def _gamma_c_mpmath(re):
    mp.mp.dps = 40
    root = mp.sqrt(1j * mp.mpf(re))
    z = -1j * root
    return complex(1 + 4j * mp.besselk(1, z) / (root * mp.besselk(0, z)))


@pytest.mark.parametrize("re", [1e-8, 1e-5, 3e-3, 0.1, 1.0, 7.7, 1e2, 1e4, 1e6])
def test_cylinder_matches_mpmath(re):
    # Both the Chebyshev fast path and the Bessel path agree with 40-digit mpmath to 1e-12
    # (the fast path is built to 1e-13; the margin covers the mpmath/scipy argument rounding).
    assert SaderCylinder().gamma(re) == pytest.approx(_gamma_c_mpmath(re), rel=1e-12)


def test_cylinder_large_re_asymptote():
    # Gamma_c -> 1 + 2 sqrt(2) (1 + i) / sqrt(Re), next term O(1/Re) (Sader 1998, eq. 18 expanded).
    re = np.array([1e4, 1e6, 1e8])
    g = SaderCylinder().gamma(re)
    asym = 1 + 2 * np.sqrt(2) * (1 + 1j) / np.sqrt(re)
    assert np.all(np.abs(g - asym) < 5.0 / re)


def test_cylinder_finite_to_huge_re():
    g = SaderCylinder().gamma(np.logspace(-12, 12, 241))
    assert np.all(np.isfinite(g)) and np.all(g.imag > 0) and np.all(g.real > 0)


def test_blade_finite_positive_and_continuous():
    re = np.logspace(-8, 8, 3201)
    g = SaderBlade().gamma(re)
    assert np.all(np.isfinite(g)) and np.all(g.real > 0) and np.all(g.imag > 0)
    for edge in BLADE_FIT_RANGE:  # continuous across the ends of Sader's fit range
        lo, hi = SaderBlade().gamma(np.array([edge * (1 - 1e-9), edge * (1 + 1e-9)]))
        assert abs(lo - hi) < 1e-7 * abs(lo)
    # beyond the fit: added mass -> constant, damping -> 0 like 1/sqrt(Re)
    g_hi = SaderBlade().gamma(np.array([1e6, 1e8]))
    assert g_hi[0].imag / g_hi[1].imag == pytest.approx(10.0, rel=1e-12)
    assert g_hi[1].real == pytest.approx(1.0, abs=0.01)


def test_blade_against_sader_values():
    # Omega(Re) at tau = 0 is the ratio of constant terms (eq. 21): 0.91324 - 0.024134 i.
    g = SaderBlade().gamma(1.0) / SaderCylinder().gamma(1.0)
    assert g == pytest.approx(0.91324 - 0.024134j, rel=1e-12)


def test_models_share_the_interface():
    for model in (SaderBlade(), SaderCylinder()):
        assert isinstance(model, HydrodynamicModel)
        out = model.gamma(np.ones((2, 3)))
        assert out.shape == (2, 3) and out.dtype == complex


def test_sader_models_are_scale_free():
    # Gamma of the unbounded cylinder and blade depends on Re alone: width None, not a field
    for model in (SaderBlade(), SaderCylinder()):
        assert model.width is None
        assert np.isscalar(model.gamma(2.0)) and isinstance(model.gamma(2.0), complex)
    assert SaderBlade() == SaderBlade() and "width" not in repr(SaderBlade())


def test_protocol_requires_gamma_and_width():
    class GammaOnly:
        def gamma(self, reynolds):
            return np.ones_like(reynolds, dtype=complex)

    class WithWidth(GammaOnly):
        width = 1e-6

    assert not isinstance(GammaOnly(), HydrodynamicModel)
    assert isinstance(WithWidth(), HydrodynamicModel)


@pytest.mark.parametrize("bad", [0.0, -1.0, np.nan, np.inf, [1.0, -2.0]])
def test_bad_reynolds(bad):
    with pytest.raises(ValueError, match="reynolds"):
        SaderBlade().gamma(bad)


def test_fluid_presets_and_numbers():
    # Table tab:fluid-prop: delta_s,1 = 0.97 um (air, 2.486 MHz), 0.52 um (water, 0.556 MHz).
    assert AIR.stokes_length(2 * np.pi * 2.486e6) == pytest.approx(0.97e-6, abs=0.005e-6)
    assert WATER.stokes_length(2 * np.pi * 0.556e6) == pytest.approx(0.52e-6, abs=0.005e-6)
    omega = 2 * np.pi * 1e6
    re = AIR.reynolds(omega, 0.9e-6)
    assert re == pytest.approx(1.23 * omega * 0.81e-12 / (4 * 1.79e-5), rel=1e-14)
    assert AIR.omega_from_reynolds(re, 0.9e-6) == pytest.approx(omega, rel=1e-14)


@pytest.mark.parametrize("kwargs, name", [({"density": 0.0}, "density"),
                                          ({"viscosity": -1e-3}, "viscosity"),
                                          ({"mean_free_path": -1.0}, "mean_free_path")])
def test_bad_fluid(kwargs, name):
    params = {"density": 1.0, "viscosity": 1e-5, **kwargs}
    with pytest.raises(ValueError, match=name):
        Fluid(**params)


def test_bad_frequency_for_fluid():
    with pytest.raises(ValueError, match="omega"):
        AIR.reynolds(-1.0, 1e-6)
    with pytest.raises(ValueError, match="width"):
        AIR.reynolds(1.0, 0.0)


# ------------------------------------------------------------------ van Eysden & Sader (2007)
def test_van_eysden_sader_zero_kappa_is_sader_blade():
    from hydrofem.hydrodynamics.ves import load_table

    # the table's kappa = 0 column (Re_ves = 4 Re) against Sader's blade fit: measured <= 1.0e-4
    # in |Gamma| over log10 Re_ves = -4 ... 4 (the fit itself is good to ~1e-3); 2e-4
    lre, kappa, gamma = load_table()
    assert kappa[0] == 0.0 and gamma.shape == (17, 12)
    blade = SaderBlade().gamma(10**lre / 4)
    np.testing.assert_allclose(gamma[:, 0], blade, rtol=2e-4)
    # the model reproduces its nodes (an interpolant) and is Sader's blade at kappa = 0
    model = VanEysdenSader()
    np.testing.assert_allclose(model.gamma(10**lre[:, None] / 4, kappa), gamma, rtol=1e-12)
    assert model.gamma(1.0) == pytest.approx(complex(SaderBlade().gamma(1.0)), rel=2e-4)


def test_van_eysden_sader_suspicious_entry():
    from hydrofem.hydrodynamics.ves import load_table

    # Gamma''(log10 Re_ves = 2.5, kappa = 0.25): the kappa-ratio Gamma''(0.25)/Gamma''(0.125) of
    # the rows above and below (0.9787, 0.9815) predicts 0.3227; the corrected 0.32283 lies within
    # 0.1 % of it, the source's 1.32283 is 4x off (and breaks the monotone decrease in kappa)
    lre, _, raw = load_table(corrected=False)
    _, _, fixed = load_table()
    i = int(np.flatnonzero(lre == 2.5)[0])
    ratio = np.sqrt(raw[i - 1, 2].imag / raw[i - 1, 1].imag * raw[i + 1, 2].imag
                    / raw[i + 1, 1].imag)
    predicted = raw[i, 1].imag * ratio
    assert raw[i, 2].imag == 1.32283 and abs(raw[i, 2].imag / predicted - 1) > 1
    assert fixed[i, 2].imag == pytest.approx(predicted, rel=1e-3)
    assert np.all(np.diff(fixed[i, :6].imag) < 0)
    assert np.count_nonzero(fixed != raw) == 1  # the only change


def test_van_eysden_sader_contract():
    model = VanEysdenSader()
    assert isinstance(model, HydrodynamicModel) and model.width is None and model.axial_flow
    g = model.gamma(np.array([[1.0], [10.0]]), np.array([0.0, 0.5, 1.0]))
    assert g.shape == (2, 3) and np.all(np.diff(g.real, axis=1) < 0)  # axial relief
    assert np.all(np.diff(g.imag, axis=1) < 0)
    for kw, name in ((dict(reynolds=1e-6), "reynolds"), (dict(reynolds=1e4), "reynolds"),
                     (dict(reynolds=1.0, axial_wavenumber=25.0), "axial_wavenumber"),
                     (dict(reynolds=1.0, axial_wavenumber=-1.0), "axial_wavenumber")):
        with pytest.raises(ValueError, match=name):
            model.gamma(**kw)


@pytest.mark.slow
def test_thin_plate_fem_matches_van_eysden_sader():
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "validation"))
    from van_eysden_sader import compare_issue_points, plate_model

    # h/b = 0.005 plate, walls 20 b, default P4: the thickness effect is ~0.2 % (linear in h/b,
    # 0.4 % at h/b = 0.01, kappa = 0), plus the table's interpolation (hydrofem.hydrodynamics.ves);
    # measured 1.2e-3 ... 1.65e-3 (validation/van_eysden_sader.py) -> 3e-3; the FEM is above
    # the blade (thickness adds mass and damping)
    _, _, fem, table = compare_issue_points(plate_model())
    np.testing.assert_allclose(fem, table, rtol=3e-3)
    assert np.all(fem.real > table.real) and np.all(fem.imag > table.imag)
