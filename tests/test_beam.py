"""Tensioned clamped-clamped beam: paper Table tab:fn-kn, limits, normalisation, stability."""

import mpmath as mp
import numpy as np
import pytest

from hydrofem import Beam
from hydrofem.report.paper import (
    NATURAL_FREQUENCIES_MHZ,
    PAPER_TENSION_PARAMETER,
    SPRING_CONSTANTS_MID,
    SPRING_CONSTANTS_QUARTER,
)


def _decimals(printed):
    """Number of decimals the paper prints: it keeps four significant digits."""
    return max(0, 3 - int(np.floor(np.log10(printed))))


def test_tension_parameter(paper_beam):
    # The paper prints U = 375.7 (Table tab:beam).
    assert round(paper_beam.tension_parameter, 1) == PAPER_TENSION_PARAMETER


def test_table_fn_kn_to_printed_digits(paper_beam, printed_digits):
    # Table tab:fn-kn: all 11 f_n and both k_n columns, to the digits printed.
    f = paper_beam.natural_frequencies(11) / 1e6
    for value, printed in zip(f, NATURAL_FREQUENCIES_MHZ, strict=False):
        printed_digits(value, printed, _decimals(printed))
    for x0, column in ((0.5, SPRING_CONSTANTS_MID), (0.25, SPRING_CONSTANTS_QUARTER)):
        k = paper_beam.spring_constants(x0, 11)
        for value, printed in zip(k, column, strict=False):
            if np.isinf(printed):
                assert np.isinf(value)  # node: exactly inf, not a huge number
            else:
                printed_digits(value, printed, _decimals(printed))


def test_untensioned_limit_is_cosh_cos_equation():
    # U = 0: cosh(l) cos(l) = 1; l_1 = 4.7300407449 (Euler-Bernoulli clamped-clamped).
    beam = Beam(1.0, 0.01, 0.001, 1000.0, 1e9)
    alpha, beta = beam.wavenumbers(6)
    np.testing.assert_allclose(alpha, beta, rtol=1e-14)
    assert beta[0] == pytest.approx(4.7300407449, abs=1e-10)
    # relative to the size of the terms, cosh(l) cos(l) - 1 vanishes to rounding
    assert np.all(np.abs(np.cos(beta) * np.cosh(beta) - 1.0) < 1e-12 * np.cosh(beta))


def test_high_tension_tends_to_string():
    # U -> inf: f_n -> (n / 2L) sqrt(F_T / (rho A)), with a bending correction ~ 1/sqrt(U).
    beam = Beam(1e-3, 1e-6, 1e-8, 1000.0, 1e9, tension=1e-1)
    assert beam.tension_parameter > 1e6
    n = np.arange(1, 6)
    linear_density = beam.density * beam.cross_section_area
    string = n / (2 * beam.length) * np.sqrt(beam.tension / linear_density)
    rtol = 2.0 / np.sqrt(beam.tension_parameter)
    np.testing.assert_allclose(beam.natural_frequencies(5), string, rtol=rtol)


@pytest.mark.parametrize("tension_parameter", [0.0, 1e-3, 1.0, 12.0, 375.7, 1e4, 1e6])
def test_no_mode_skipped_or_duplicated(tension_parameter):
    # Roots bracketed in (n pi, (n+1) pi): strictly increasing, each a sign change of the
    # frequency equation, and bounded by the untensioned and the string limits.
    beam = Beam(1.0, 0.01, 0.001, 1000.0, 1e9)
    tension = tension_parameter * 2 * beam.youngs_modulus * beam.second_moment / beam.length**2
    beam = Beam(1.0, 0.01, 0.001, 1000.0, 1e9, tension=tension)
    alpha, beta = beam.wavenumbers(30)
    n = np.arange(1, 31)
    assert np.all(np.diff(beta) > 0)
    assert np.all((beta > n * np.pi) & (beta < (n + 1) * np.pi))
    # mode n has n - 1 interior nodes
    x = (np.arange(20000) + 0.5) / 20000  # avoids the exact midpoint node of even modes
    phi = beam.mode_shapes(x, 30)
    crossings = np.sum(np.diff(np.sign(phi), axis=1) != 0, axis=1)
    np.testing.assert_array_equal(crossings, n - 1)


def test_mode_shapes_normalised_and_clamped(paper_beam):
    x = np.linspace(0.0, 1.0, 200001)
    phi = paper_beam.mode_shapes(x, 11)
    norms = np.trapezoid(phi**2, x, axis=1)
    np.testing.assert_allclose(norms, 1.0, rtol=1e-6)  # trapezoid error at 2e5 points
    np.testing.assert_allclose(phi[:, 0], 0.0, atol=1e-12)
    np.testing.assert_allclose(phi[:, -1], 0.0, atol=1e-9)
    assert np.all(phi[:, 10] > 0)  # sign convention: positive next to x = 0


def _mpmath_mode_value(beam, n, x0, dps=60):
    """Textbook mode shape at high precision (no cancellation at 60 digits), normalised."""
    mp.mp.dps = dps
    u = mp.mpf(beam.tension_parameter)

    def equation(b):
        a = mp.sqrt(b**2 + 2 * u)
        return 2 * a * b * (1 - mp.cosh(a) * mp.cos(b)) + (a**2 - b**2) * mp.sinh(a) * mp.sin(b)

    _, beta_guess = beam.wavenumbers(n)
    b = mp.findroot(equation, mp.mpf(beta_guess[-1]))
    a = mp.sqrt(b**2 + 2 * u)
    r = (mp.cosh(a) - mp.cos(b)) / (mp.sinh(a) - a / b * mp.sin(b))

    def phi(x):
        return mp.cosh(a * x) - mp.cos(b * x) - r * (mp.sinh(a * x) - a / b * mp.sin(b * x))

    norm = mp.quad(lambda x: phi(x) ** 2, mp.linspace(0, 1, 4 * n + 8))
    return phi(mp.mpf(x0)) ** 2 / norm, a * b


def test_mode_11_spring_constant_against_mpmath(paper_beam):
    # k_11(1/4) = m omega_11^2 / phi_11(1/4)^2 to 1e-6 against a 60-digit evaluation of the
    # textbook formula (which in double precision is off by ~10 % for this mode).
    phi2, omega_nd = _mpmath_mode_value(paper_beam, 11, 0.25)
    k_ref = paper_beam.mass * (float(omega_nd) * paper_beam.frequency_scale) ** 2 / float(phi2)
    assert paper_beam.spring_constants(0.25, 11)[10] == pytest.approx(k_ref, rel=1e-6)


def test_textbook_formula_really_cancels(paper_beam):
    # Guard for the claim above: the double-precision textbook form is badly wrong for n = 11.
    alpha, beta = paper_beam.wavenumbers(11)
    a, b = alpha[10], beta[10]
    r = (np.cosh(a) - np.cos(b)) / (np.sinh(a) - a / b * np.sin(b))
    x = np.linspace(0, 1, 400001)
    phi = np.cosh(a * x) - np.cos(b * x) - r * (np.sinh(a * x) - a / b * np.sin(b * x))
    stable = paper_beam.mode_shapes(x, 11)[10]
    scale = np.sqrt(np.trapezoid(phi**2, x))
    assert np.max(np.abs(phi / scale - stable)) > 1e-3


def test_nodes_are_infinite_stiffness(paper_beam):
    k = paper_beam.spring_constants(0.5, 11)
    assert np.all(np.isinf(k[1::2])) and np.all(np.isfinite(k[::2]))
    m = paper_beam.effective_masses(0.25, 3)
    np.testing.assert_allclose(m, paper_beam.spring_constants(0.25, 3)
                               / paper_beam.angular_frequencies(3) ** 2)


@pytest.mark.parametrize(
    "kwargs, name",
    [
        ({"length": -1.0}, "length"),
        ({"width": 0.0}, "width"),
        ({"thickness": float("nan")}, "thickness"),
        ({"density": -2960.0}, "density"),
        ({"youngs_modulus": 0.0}, "youngs_modulus"),
        ({"tension": -1e-6}, "tension"),
    ],
)
def test_bad_beam_input(kwargs, name):
    params = dict(length=40e-6, width=0.9e-6, thickness=93e-9, density=2960.0,
                  youngs_modulus=300e9, tension=8.5e-6)
    params.update(kwargs)
    with pytest.raises(ValueError, match=name):
        Beam(**params)


@pytest.mark.parametrize("x0", [0.0, 1.0, -0.1, 1.5, float("nan")])
def test_bad_position(paper_beam, x0):
    with pytest.raises(ValueError, match="x0"):
        paper_beam.spring_constants(x0, 3)


@pytest.mark.parametrize("n_modes", [0, -1, 2.5])
def test_bad_mode_count(paper_beam, n_modes):
    with pytest.raises(ValueError, match="n_modes"):
        paper_beam.natural_frequencies(n_modes)
