"""The batched peak search and the Filon rule's small-t form, each against an independent
reference (scipy's scalar bounded Brent search; the panel integrals in extended precision)."""

import mpmath
import numpy as np
import pytest
from scipy.optimize import minimize_scalar

from hydrofem.physics.spectrum import PEAK_XATOL, _refine_maxima
from hydrofem.physics.timedomain import RICHARDSON, _filon, _filon_splits, _sines

#: One Filon rule on all samples (no Richardson step).
ONE_RULE = ((1, 1.0),)


def lorentzian(f, f0, width):
    return 1.0 / ((f - f0) ** 2 + width**2)


def test_batched_peak_search_is_scipys_bounded_brent_step_for_step():
    # one lockstep search of 40 Lorentzians (maximum at f0) against one scipy search each: the
    # same algorithm fed the same values gives the same iterates, so the results are equal
    # bit for bit, and within the search tolerance of the known maximum
    rng = np.random.default_rng(7)
    f0 = rng.uniform(1e5, 1e7, 40)
    width = f0 * 10.0 ** rng.uniform(-3.0, -0.5, 40)
    brackets = [(a * rng.uniform(0.7, 0.999), a * rng.uniform(1.001, 1.4)) for a in f0]
    calls = []

    def batch(f, active):
        calls.append(f.size)
        return lorentzian(f, f0[active], width[active])

    got = _refine_maxima(batch, brackets)
    for k, (lo, hi) in enumerate(brackets):
        res = minimize_scalar(lambda s, k=k: -lorentzian(np.exp(s), f0[k], width[k]),
                              bounds=(np.log(lo), np.log(hi)), method="bounded",
                              options={"xatol": PEAK_XATOL})
        assert got[k] == float(np.exp(res.x))
    # and within Brent's tolerance in ln f, 2 (sqrt(eps) |ln f| + xatol / 3), of the maximum
    assert np.all(np.abs(np.log(got / f0)) < 2.0 * (1.5e-8 * np.log(f0) + PEAK_XATOL / 3.0))
    assert len(calls) < 60 and max(calls) == 40  # one call per step, not per step and peak


def test_batched_peak_search_without_brackets():
    assert _refine_maxima(lambda f, active: f, []).size == 0


def exact_filon(f, g, t):
    """int_0^f_N of the piecewise-linear g (constant on [0, f_0]) times cos(2 pi f t), panel
    by panel in 40-digit arithmetic."""
    with mpmath.workdps(40):
        w = 2 * mpmath.pi * mpmath.mpf(t)
        fs = [mpmath.mpf(float(x)) for x in f]
        gs = [mpmath.mpf(float(x)) for x in g]
        if w == 0:
            total = gs[0] * fs[0] + sum((gs[j] + gs[j + 1]) / 2 * (fs[j + 1] - fs[j])
                                        for j in range(len(fs) - 1))
            return float(total)
        total = gs[0] * mpmath.sin(w * fs[0]) / w
        for j in range(len(fs) - 1):
            s = (gs[j + 1] - gs[j]) / (fs[j + 1] - fs[j])
            total += (gs[j + 1] * mpmath.sin(w * fs[j + 1]) - gs[j] * mpmath.sin(w * fs[j])) / w
            total += s * (mpmath.cos(w * fs[j + 1]) - mpmath.cos(w * fs[j])) / w**2
        return float(total)


def test_filon_small_t_form_is_exact_for_a_sharp_peak():
    # a Q ~ 50 Lorentzian on a graded grid from 1e-6 to 100 (f_0 = 1): at small t the
    # telescoped cosine sum cancels and the product form is used; both must give the exact
    # integral of the piecewise-linear interpolant. Tolerance 1e-13 of C(0): the product form's
    # round-off is ~eps sum_j |g_{j+1} - g_j| f_j ~ 3 Q eps ~ 3e-14 of C(0)
    f = np.unique(np.concatenate([np.geomspace(1e-6, 100.0, 400), np.linspace(0.9, 1.1, 300)]))
    g = lorentzian(f, 1.0, 0.01)
    t = np.linspace(0.0, 3.0, 31)  # uniform: the factored sines
    got = _filon(f, g, t, ONE_RULE)
    exact = np.array([exact_filon(f, g, x) for x in t[::3]])
    assert np.max(np.abs(got[::3] - exact)) < 1e-13 * exact[0]
    irregular = t[::3] * (1.0 + 1e-3 * np.arange(11))  # not uniform: the direct sines
    got = _filon(f, g, irregular, ONE_RULE)
    exact = np.array([exact_filon(f, g, x) for x in irregular])
    assert np.max(np.abs(got - exact)) < 1e-13 * exact[0]


def test_filon_splits_are_exact_on_a_steep_low_frequency_flank():
    # like the Sader blade's spectrum in water: G falls steeply from the lowest samples, whose
    # slopes dominate the telescoped sum's coefficients, so at small t it starts at a split m > 0
    # (the panels below m in the product form). The Richardson combination of both rules, as
    # cosine_transform uses it, against the exact integrals of each rule; tolerance as above
    # (measured ~7e-15 of C(0))
    f = np.unique(np.concatenate([np.geomspace(1e-6, 100.0, 600), np.linspace(0.9, 1.1, 300)]))
    f = f[: f.size - 1 + f.size % 2]  # odd: the coarse rule keeps the last sample
    g = lorentzian(f, 1.0, 0.01) + 3e2 / np.sqrt(1.0 + f / 1e-5)
    t = np.concatenate([[0.0], np.geomspace(1e-4, 30.0, 40)])
    split, _ = _filon_splits(f, g, 2 * np.pi * t, RICHARDSON)
    assert split[0] == f.size - 1 and split[-1] == 0 and np.unique(split).size >= 5
    got = _filon(f, g, t, RICHARDSON)
    exact = np.array([(4 * exact_filon(f, g, x) - exact_filon(f[::2], g[::2], x)) / 3
                      for x in t])
    assert np.max(np.abs(got - exact)) < 1e-13 * exact[0]


@pytest.mark.parametrize("x", [np.geomspace(1e-9, 1e3, 200), np.linspace(0.0, 50.0, 101)])
def test_factored_sines_equal_the_direct_sines(x):
    # relative accuracy where w x < pi / 2 (both products positive), absolute eps elsewhere
    w = np.linspace(0.0, 0.3, 57)
    got, direct = _sines(w, x), np.sin(w[:, None] * x)
    small = w[:, None] * x < 1.5
    assert np.max(np.abs(got - direct)[~small]) < 1e-13
    assert np.max(np.abs(got - direct)[small] / np.maximum(np.abs(direct[small]), 1e-300)) < 1e-14
