"""Clamped-free beams (cantilevers) and the intrinsic-loss term of the modal response."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import quad

import hydrofem
from hydrofem.hydrodynamics import SaderBlade
from hydrofem.physics.spectrum import modal_psd
from hydrofem.study.case import FrequencyGrid

#: Classical roots of 1 + cos(l) cosh(l) = 0 (e.g. Rao 2007, Table 11.1), to the 4 printed
#: decimals.
CLASSICAL_ROOTS = (1.8751, 4.6941, 7.8548)


def _cantilever(**kw):
    return hydrofem.Beam(length=200e-6, width=4e-6, thickness=0.34e-6, density=2330.0,
                         youngs_modulus=169e9, ends="clamped-free", **kw)


def test_roots_match_the_classical_values():
    alpha, beta = _cantilever().wavenumbers(3)
    np.testing.assert_allclose(beta, CLASSICAL_ROOTS, atol=5e-5)  # half a unit of the 4th digit
    np.testing.assert_array_equal(alpha, beta)


def test_tip_spring_constant_is_the_modal_stiffness():
    beam = _cantilever()
    ei_l3 = beam.youngs_modulus * beam.second_moment / beam.length**3
    k1 = beam.spring_constants(1.0, 3)[0]
    # k_1(1) = lambda_1^4 E I / (4 L^3) = 3.0906 E I / L^3, with lambda_1 from the classical
    # value (relative precision 5e-5 / 1.8751 -> 1e-4 in lambda^4)
    assert k1 / ei_l3 == pytest.approx(1.8751**4 / 4.0, rel=1.2e-4)
    assert k1 / ei_l3 == pytest.approx(3.09, abs=0.005)
    assert k1 / (3.0 * ei_l3) == pytest.approx(1.03, abs=0.002)  # 3 % above the static 3EI/L^3


def test_mode_shapes_are_normalised_and_satisfy_the_free_end():
    beam = _cantilever()
    for n in range(6):
        norm = quad(lambda x, n=n: beam.mode_shapes([x], 6)[n, 0] ** 2, 0, 1, limit=200)[0]
        assert norm == pytest.approx(1.0, abs=1e-9)
    # free end: phi'' = phi''' = 0 at x = 1 (finite differences of the exact shape)
    h = 1e-3
    x = 1.0 - h * np.arange(5)
    phi = beam.mode_shapes(x, 3)
    second = (phi[:, 0] - 2 * phi[:, 1] + phi[:, 2]) / h**2
    lam = beam.wavenumbers(3)[1]
    assert np.all(np.abs(second) < 2e-2 * lam**2 * 2)  # O(h) one-sided residual vs lam^2 |phi|
    np.testing.assert_allclose(np.abs(beam.mode_shapes([1.0], 11)[:, 0]), 2.0, rtol=1e-12)


def test_cantilever_rejects_tension_and_tip_only_for_cantilevers():
    with pytest.raises(ValueError, match="tension must be 0"):
        _cantilever(tension=1e-6)
    with pytest.raises(ValueError, match="ends must be one of"):
        hydrofem.Beam(1e-5, 1e-6, 1e-7, 2000.0, 1e11, ends="free-free")
    cc = hydrofem.Beam(1e-5, 1e-6, 1e-7, 2000.0, 1e11)
    with pytest.raises(ValueError, match="open interval"):
        cc.spring_constants(1.0, 3)
    f = np.geomspace(1e3, 1e6, 50)
    s = hydrofem.noise_spectrum(_cantilever(), hydrofem.AIR, SaderBlade(), 1.0, f, n_modes=3)
    assert np.all(s.psd > 0)
    case = hydrofem.Case.from_parameters(_cantilever(), hydrofem.AIR, wall_gap=10e-6, x0=1.0,
                                         frequencies=FrequencyGrid(1e3, 1e6))
    assert case.x0 == (1.0,)
    with pytest.raises(ValueError, match="open interval"):
        hydrofem.Case.from_parameters(cc, hydrofem.AIR, wall_gap=10e-6, x0=1.0,
                                         frequencies=FrequencyGrid(1e3, 1e6))
    with pytest.raises(ValueError, match="half-open"):
        _cantilever().spring_constants(1.2, 3)


def test_intrinsic_loss_keeps_equipartition_and_adds_inverse_q():
    """Each term still integrates to k_B T / k_n, and 1/Q adds at a vacuum peak."""
    omega_n, k_n, q = np.array([2 * np.pi * 1e4]), np.array([1e-2]), 50.0
    w = np.geomspace(1e-4, 1e4, 400001) * omega_n[0]
    g = np.zeros(w.size, dtype=complex) + 1.0  # Gamma'' = 0: no fluid damping
    term = modal_psd(w, g, omega_n, k_n, 0.0, 300.0, intrinsic_quality_factor=q)[0]
    area = np.trapezoid(term * w, np.log(w)) / (2 * np.pi)  # int G df, f = w / 2 pi
    assert area == pytest.approx(hydrofem.BOLTZMANN * 300.0 / k_n[0], rel=2e-3)
    # vacuum SHO: G(omega_n) = 4 k_B T Q / (k_n omega_n)
    at = modal_psd(omega_n, g[:1], omega_n, k_n, 0.0, 300.0, intrinsic_quality_factor=q)[0, 0]
    assert at == pytest.approx(4 * hydrofem.BOLTZMANN * 300.0 * q / (k_n[0] * omega_n[0]))
    default = modal_psd(w[:10], g[:10], omega_n, k_n, 0.1, 300.0)
    assert np.array_equal(default, modal_psd(w[:10], g[:10], omega_n, k_n, 0.1, 300.0,
                                             intrinsic_quality_factor=None))
    with pytest.raises(ValueError, match="intrinsic_quality_factor"):
        modal_psd(w[:10], g[:10], omega_n, k_n, 0.1, 300.0, intrinsic_quality_factor=-1.0)
