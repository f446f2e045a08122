"""hydrofem.physics.modal: sine expansion of the modes, Gamma_nm, the coupled-mode spectrum (eqs.
M1-M6)."""

import numpy as np
import pytest
from scipy.integrate import simpson

from hydrofem import AIR, WATER, noise_spectrum
from hydrofem.hydrodynamics import SaderBlade, VanEysdenSader, broadcast_axial
from hydrofem.physics.modal import (
    _coupled_response,
    compare_diagonal,
    coupled_spectrum,
    coupling_strengths,
    diagonal_gamma,
    harmonic_wavenumbers,
    harmonics_convergence,
    modal_gamma,
    mode_wavenumbers,
    response_matrix,
    sine_coefficients,
)
from hydrofem.report.paper import PAPER_BEAM as BEAM

F = np.geomspace(1e5, 6e7, 600)


class FlatBlade:
    """Sader's 2D blade as an axial-flow model that ignores kappa (tests only)."""

    axial_flow = True
    width = None

    def gamma(self, reynolds, axial_wavenumber=0.0):
        re, _, shape = broadcast_axial(reynolds, axial_wavenumber)
        return SaderBlade().gamma(re).reshape(shape)


def test_parseval_and_its_rate():
    # int phi_n phi_m = delta_nm and the sine basis is complete: sum_j c_nj c_mj / 2 -> delta_nm;
    # the odd extension of a clamped mode has a jump in phi'', so the deficit falls like J^-5.
    deficits = []
    for j in (32, 64, 256):
        c = sine_coefficients(BEAM, 11, j)
        gram = 0.5 * c @ c.T
        deficits.append(np.max(np.abs(gram - np.eye(11))))
    assert deficits[2] < 1e-8
    assert 2**4.5 < deficits[0] / deficits[1] < 2**5.5


def test_coefficients_against_independent_quadrature():
    # composite Simpson on 200001 equispaced points is independent of our graded Gauss rule;
    # its error h^4 (j pi)^4 / 180 is < 1e-13 for j <= 40
    c = sine_coefficients(BEAM, 11, 40)
    x = np.linspace(0.0, 1.0, 200_001)
    phi = BEAM.mode_shapes(x, 11)
    for n, j in [(1, 1), (4, 6), (7, 7), (11, 9), (11, 39), (2, 40)]:
        ref = 2.0 * simpson(phi[n - 1] * np.sin(j * np.pi * x), x=x)
        assert abs(c[n - 1, j - 1] - ref) < 1e-12
    # modes symmetric (odd n) or antisymmetric (even n) about x = 1/2 have only the harmonics
    # of their parity
    n, j = np.meshgrid(np.arange(1, 12), np.arange(1, 41), indexing="ij")
    assert np.max(np.abs(c[(n + j) % 2 == 1])) < 1e-13
    assert np.all(np.argmax(np.abs(c), axis=1) == np.arange(11))  # dominant harmonic j = n


def test_wavenumbers():
    kj = harmonic_wavenumbers(BEAM, 3)
    assert np.allclose(kj, np.arange(1, 4) * np.pi * 0.9 / 40.0, rtol=1e-15)
    kn = mode_wavenumbers(BEAM, 11)
    # the kappa_n ~ 0.076 n: 0.08 ... 0.81 for n = 1 ... 11
    assert abs(kn[0] - 0.076) < 1e-3 and abs(kn[-1] - 0.81) < 3e-3
    assert np.all(kn > harmonic_wavenumbers(BEAM, 11))  # beta_n > n pi


def test_diagonal_kappa_independent_equals_eq_gx_to_roundoff():
    for x0 in (0.25, 0.5, 0.37):
        ref = noise_spectrum(BEAM, AIR, SaderBlade(), x0, F)
        s = coupled_spectrum(BEAM, AIR, FlatBlade(), x0, F, coupling="diagonal")
        assert np.max(np.abs(s.psd / ref.psd - 1.0)) < 1e-12
        assert np.max(np.abs(s.modal_psd - ref.modal_psd)) < 1e-12 * ref.psd.max()
        assert np.max(np.abs(s.cross_psd)) < 1e-12 * ref.psd.max()


def test_full_matrix_kappa_independent_is_eq_gx_up_to_parseval():
    # Gamma_nm = Gamma (sum_j c_nj c_mj / 2): the difference from eq. gx is the truncation of
    # the sine series, a few times the Parseval deficit (6.5e-9 at J = 256).
    g = modal_gamma(BEAM, AIR, FlatBlade(), F[:5], 11, 256)
    c = sine_coefficients(BEAM, 11, 256)
    blade = SaderBlade().gamma(AIR.reynolds(2 * np.pi * F[:5], BEAM.width))
    expected = blade[:, None, None] * (0.5 * c @ c.T)
    assert np.max(np.abs(g - expected)) < 1e-13 * np.abs(blade).max()
    ref = noise_spectrum(BEAM, WATER, SaderBlade(), 0.25, F)
    s = coupled_spectrum(BEAM, WATER, FlatBlade(), 0.25, F, n_harmonics=256)
    assert np.max(np.abs(s.psd / ref.psd - 1.0)) < 5e-8


def test_peaks_reproduce_spectrum_peaks():
    ref = noise_spectrum(BEAM, AIR, SaderBlade(), 0.25, F).peaks()
    got = coupled_spectrum(BEAM, AIR, FlatBlade(), 0.25, F[:1], coupling="diagonal"
                           ).peaks(grid_points=8000)
    for a, b in zip(got, ref, strict=True):
        # both refine a smooth maximum with Brent to xatol 1e-12 in log f: the location is
        # determined to ~sqrt(eps), the height to ~eps
        assert a.is_maximum == b.is_maximum
        assert abs(a.frequency / b.frequency - 1) < 2e-7
        assert abs(a.psd / b.psd - 1) < 1e-9
        assert abs(a.quality_factor / b.quality_factor - 1) < 2e-7


def test_passivity_and_symmetry_with_axial_flow():
    ves = VanEysdenSader()
    g = modal_gamma(BEAM, WATER, ves, F, 11, 64)
    assert np.allclose(g, np.swapaxes(g, 1, 2), rtol=0, atol=1e-15)  # symmetric, not Hermitian
    # Im Gamma_nm = sum_j c c^T Gamma''_j / 2 >= 0, hence Im H = H B H^* >= 0
    assert np.linalg.eigvalsh(g.imag).min() > 0.0
    h = response_matrix(BEAM, WATER, F, g)
    im = 0.5 * (h.imag + np.swapaxes(h.imag, 1, 2))
    assert np.linalg.eigvalsh(im).min() > -1e-12 * np.abs(im).max()
    for x0 in (0.1, 0.25, 0.5, 0.83):
        assert np.all(coupled_spectrum(BEAM, AIR, ves, x0, F, n_harmonics=64).psd > 0.0)
    # modes of opposite symmetry do not couple; same symmetry: weakly (paper's beam in water,
    # 0.1 ... 60 MHz: <= 1.1 %, largest at the lowest frequency)
    s = coupling_strengths(g)
    n = np.arange(11)
    odd = (n[:, None] + n[None, :]) % 2 == 1
    assert s[:, odd].max() < 1e-12
    assert 1e-4 < s[:, ~odd & (n[:, None] != n[None, :])].max() < 2e-2


def test_axial_flow_lowers_gamma_and_raises_peaks():
    # van Eysden & Sader: at the paper's small kappa (<= 0.81) axial escape lowers added mass
    # and damping (not monotonically in kappa: the viscous kappa^2 / Re term takes over later)
    ves = VanEysdenSader()
    d = diagonal_gamma(BEAM, AIR, ves, [5e6, 3e7], 11)
    two_d = ves.gamma(AIR.reynolds(2 * np.pi * np.array([5e6, 3e7]), BEAM.width))
    assert np.all(d.real < two_d.real[:, None]) and np.all(d.imag < two_d.imag[:, None])
    assert np.all(np.diff(d.imag[1]) < 0)  # 30 MHz (Re = 2.6): still decreasing at kappa_11
    out = compare_diagonal(BEAM, AIR, ves, 0.5, n_modes=3, n_harmonics=24)
    assert np.nanmax(np.abs(out["psd_ratio"]["uncoupled"])) < 1e-4
    assert np.nanmax(np.abs(out["psd_ratio"]["diagonal"])) < 1e-2


def test_harmonics_convergence_rule():
    chosen, rows = harmonics_convergence(BEAM, AIR, VanEysdenSader(), 0.5, [3, 6, 12, 24, 96],
                                         n_modes=3, rtol=1e-3)
    changes = [r[1] for r in rows]
    assert changes[-1] == 0.0 and all(np.diff(changes) < 0)  # the reference is the largest J
    assert chosen == next(j for j, ch, _ in rows[:-1] if ch < 1e-3)


@pytest.mark.parametrize("call, name", [
    (lambda: modal_gamma(BEAM, AIR, SaderBlade(), F, 3, 8), "axial_wavenumber"),
    (lambda: coupled_spectrum(BEAM, AIR, SaderBlade(), 0.25, F), "axial_wavenumber"),
    (lambda: diagonal_gamma(BEAM, AIR, SaderBlade(), F, 3), "axial_wavenumber"),
    (lambda: sine_coefficients(BEAM, 11, 10), "n_harmonics"),
    (lambda: coupled_spectrum(BEAM, AIR, VanEysdenSader(), 0.25, F, 11, 5), "n_harmonics"),
    (lambda: modal_gamma(BEAM, AIR, VanEysdenSader(), F, 3, 300), "axial_wavenumber"),
    (lambda: coupled_spectrum(BEAM, AIR, FlatBlade(), 0.25, F, coupling="3d"), "coupling"),
    (lambda: mode_wavenumbers(BEAM, 3, "mean"), "own_wavenumber"),
    (lambda: coupled_spectrum(BEAM, AIR, FlatBlade(), 1.0, F), "x0"),
])
def test_bad_input(call, name):
    with pytest.raises(ValueError, match=name):
        call()


def test_peak_grid_from_the_gamma_spline_is_close_and_gives_the_same_peaks(monkeypatch):
    # CoupledSpectrum.peaks takes H on its 20 000-point grid from a cubic spline of Gamma_nm
    # in ln f (modal._coupled_response_on_grid, 100 nodes per decade); the grid only brackets
    # the maxima, which are then refined with exact evaluations
    import hydrofem.physics.modal as modal

    ves = VanEysdenSader()
    fn = BEAM.natural_frequencies(11)
    grid = np.geomspace(fn[0] / 50, fn[-1] * 4, 20_000)
    exact = modal._coupled_response(BEAM, WATER, ves, grid, 11, 64)
    spline = np.zeros_like(exact)
    for modes, h in modal._coupled_response_on_grid(BEAM, WATER, ves, grid, 11, 64):
        spline[:, modes, modes] = h
    # measured 4.5e-10 of the largest entry (the paper's FEM tables: 2e-10 ... 5e-9); the
    # margin covers the kinks where a table changes from its spline to its asymptotes
    assert np.abs(spline - exact).max() < 1e-8 * np.abs(exact).max()
    got = coupled_spectrum(BEAM, WATER, ves, 0.25, F, n_harmonics=64).peaks()
    monkeypatch.setattr(modal, "_coupled_response_on_grid", lambda *args: (
        (slice(None), modal._coupled_response(*args)),))
    ref = coupled_spectrum(BEAM, WATER, ves, 0.25, F, n_harmonics=64).peaks()
    assert got == ref


@pytest.mark.parametrize("fluid", [AIR, WATER])
def test_default_peak_grid_gives_the_peaks_of_the_fine_grid(fluid):
    # the bracketing grid of CoupledSpectrum.peaks: 2 samples per half-width of the sharpest
    # mode, at least 4000 (water: 4000; air, Q <= ~210: ~7000), against the former 20 000
    # samples; both refine the same maxima with Brent (xatol 1e-12 in ln f), so the peaks agree
    # to the precision of a refined maximum, as in test_peaks_reproduce_spectrum_peaks
    s = coupled_spectrum(BEAM, fluid, VanEysdenSader(), 0.25, F, n_harmonics=64)
    points = s.peak_grid_points()
    assert (points == 4000) if fluid is WATER else (5000 < points < 10_000)
    for a, b in zip(s.peaks(), s.peaks(grid_points=20_000), strict=True):
        assert a.is_maximum == b.is_maximum
        assert abs(a.frequency / b.frequency - 1) < 2e-7
        assert abs(a.psd / b.psd - 1) < 1e-8


@pytest.mark.parametrize("points", [0, 2, 2.5, "x", float("nan")])
def test_peak_grid_points_are_checked(points):
    # an integer, and enough samples for a bracket in every mode's own window
    s = coupled_spectrum(BEAM, AIR, VanEysdenSader(), 0.25, F, n_harmonics=64)
    with pytest.raises(ValueError, match="grid_points"):
        s.peaks(grid_points=points)


def test_parity_blocks_give_the_full_response():
    # H from the two parity blocks against the inverse of the whole (N, N) matrix of eq. M4 with
    # Gamma_nm of eq. M3 (whose cross-parity entries are round-off, ~1e-15 of the diagonal)
    f = np.geomspace(1e5, 6e7, 1500)
    for fluid in (AIR, WATER):
        full = response_matrix(BEAM, fluid, f, modal_gamma(BEAM, fluid, VanEysdenSader(), f,
                                                           11, 64))
        blocks = _coupled_response(BEAM, fluid, VanEysdenSader(), f, 11, 64)
        scale = np.abs(full).max(axis=(1, 2))[:, None, None]
        assert np.max(np.abs(blocks - full) / scale) < 1e-13
        n = np.arange(11)
        cross = (n[:, None] + n[None, :]) % 2 == 1
        assert np.all(blocks[:, cross] == 0.0)  # the parities do not couple


def test_the_old_hydrodynamics_keyword_is_deprecated_and_still_works():
    # coupled_spectrum(hydrodynamics=) took other values than Case.hydrodynamics under the
    # same word: renamed coupling=, the old keyword kept one release
    new = coupled_spectrum(BEAM, AIR, FlatBlade(), 0.25, F[:50], coupling="uncoupled")
    with pytest.warns(DeprecationWarning, match=r"hydrodynamics=.*use coupling="):
        old = coupled_spectrum(BEAM, AIR, FlatBlade(), 0.25, F[:50], hydrodynamics="uncoupled")
    np.testing.assert_array_equal(old.psd, new.psd)
    assert old.coupling == "uncoupled"
    with pytest.warns(DeprecationWarning, match="CoupledSpectrum.coupling"):
        assert old.hydrodynamics == "uncoupled"
    with pytest.raises(ValueError, match="not both"):
        coupled_spectrum(BEAM, AIR, FlatBlade(), 0.25, F[:50], coupling="full",
                         hydrodynamics="full")
    with pytest.raises(TypeError, match="unexpected keyword argument 'coupling_kind'"):
        coupled_spectrum(BEAM, AIR, FlatBlade(), 0.25, F[:50], coupling_kind="full")
