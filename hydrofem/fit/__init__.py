"""Fitting a measured thermal noise spectrum with the multimode model: :func:`fit_spectrum`.

One physical parameter set for all peaks (tension, floor gap, responsivity, backgrounds,
position, intrinsic loss), fitted by maximum likelihood on the Gamma(K) distribution of a
K-averaged periodogram (:mod:`hydrofem.fit.likelihood`), with errors from the observed
information, profile likelihoods for one-sided parameters, spike flagging and a parametric
bootstrap. Modules: :mod:`~hydrofem.fit.data` (files), :mod:`~hydrofem.fit.model` (S(f)),
:mod:`~hydrofem.fit.seed` (Lorentzian start values), :mod:`~hydrofem.fit.core` (the fitter),
:mod:`~hydrofem.fit.result` (:class:`FitResult`).

Finite-segment resolution bias. The expected Welch estimate is S convolved with the window's
spectral kernel; for a peak of quality Q at f_n and a Hann window of duration T (bin width
df = 1/T, kernel variance df^2/3) the relative peak bias is -(4/3) (Q df / f_n)^2 to leading
order. It is not modelled (nor warned about): :func:`resolution_bias` returns this estimate,
to be checked with the fitted f_n and Q_n before a high-Q fit is trusted. Examples: the
paper's beam in air (Q ~ 26, 1.8 MHz) with df = 1 kHz: 3e-4, negligible; an MRFM cantilever
(Q ~ 1e4, 8 kHz) with df = 0.5 Hz: ~0.5, so such tunes need df << f/Q (longer segments)
before fitting.
"""

from __future__ import annotations

import math
import warnings

import numpy as np

from ..errors import FitWarning
from ..utils.deprecation import deprecated_keywords
from ..utils.validation import require_position, require_positive
from .core import Fitter
from .data import MeasuredSpectrum, check_spectrum, read_spectrum
from .likelihood import spike_probability
from .model import PARAMETERS, SpectrumModel
from .options import FIT_OPTION_KEYWORDS, METHODS, FitOptions
from .result import CORRELATION_WARNING, FitResult
from .seed import lorentzian_peaks, seed_frequency_parameter, seed_scale

__all__ = ["METHODS", "PARAMETERS", "FitOptions", "FitResult", "MeasuredSpectrum",
           "fit_spectrum", "read_spectrum", "resolution_bias"]

#: Spike threshold: a bin whose tail probability under the fitted model is below
#: SPIKE_ALPHA / (number of bins) is excluded (Bonferroni: ~1 % false flags per spectrum).
SPIKE_ALPHA = 0.01


def resolution_bias(frequency: float, quality_factor: float, bin_width: float) -> float:
    """Leading-order relative bias of a Hann-window Welch estimate at a peak: -(4/3)(Q df/f)^2."""
    return -4.0 / 3.0 * (quality_factor * bin_width / frequency) ** 2


def fit_spectrum(frequencies, psd, beam, fluid, model, x0, *, n_averages,
                 options: FitOptions | None = None, n_modes: int = 11,
                 temperature: float = 298.0, **deprecated) -> FitResult:
    """Fit the multimode noise spectrum to a measured PSD.

    Parameters
    ----------
    frequencies, psd : array_like
        f in Hz (strictly increasing; a DC bin is dropped) and the one-sided PSD per Hz
        (m^2/Hz or detector units^2/Hz, >= 0).
    beam, fluid : Beam, Fluid
        The fixed beam and fluid; their tension and E are the defaults.
    model : hydrodynamic model or GammaTable
        Only a :class:`~hydrofem.tables.GammaTable` makes "floor_gap" a free name.
    x0 : float
        Measurement position in (0, 1) ((0, 1] for a cantilever).
    n_averages : float
        K >= 1, the number of averaged segments.
    options : FitOptions, optional
        What to fit (free parameters, start values, bounds), on which bins (frequency range,
        spike flagging), the estimator and the error analysis (profiles, bootstrap); default
        ``FitOptions()``: tension, scale and background by Gamma(K) maximum likelihood.
    n_modes : int
        Modes in the model spectrum (default 11).
    temperature : float
        T in K (default 298).
    **deprecated
        The fields of :class:`FitOptions` (``free``, ``start``, ``bounds``,
        ``frequency_range``, ``method``, ``block``, ``flag_spikes``, ``profile``,
        ``bootstrap``, ``seed_from_peaks``, ``rng``), one release longer as keywords
        (DeprecationWarning).

    Returns
    -------
    FitResult
    """
    if options is not None and not isinstance(options, FitOptions):
        raise ValueError(f"options must be a hydrofem.FitOptions, got {options!r}")
    old = deprecated_keywords(
        "fit_spectrum", deprecated, FIT_OPTION_KEYWORDS,
        f"options=hydrofem.FitOptions({', '.join(f'{k}=...' for k in deprecated)})",
        options is not None)
    options = FitOptions(**old) if old else (options or FitOptions())
    k = require_positive("n_averages", n_averages)
    if k < 1:
        raise ValueError(f"n_averages must be >= 1 (the number of averaged segments), got {k!r}")
    f, p, _dropped = check_spectrum(frequencies, psd, source="psd")
    if options.frequency_range is not None:
        lo, hi = options.frequency_range
        keep = (f >= lo) & (f <= hi)
        if keep.sum() < 8:
            raise ValueError(f"frequency_range must be (lo, hi) with lo < hi holding >= 8 bins, "
                             f"got {options.frequency_range!r} ({int(keep.sum())} bins)")
        f, p = f[keep], p[keep]
    if k > 1 and np.any(p == 0):
        raise ValueError("psd must be > 0 for n_averages > 1 (a K-averaged PSD of a Gaussian "
                         "process is never exactly 0)")
    x0 = require_position("x0", x0, allow_tip=beam.is_cantilever)
    sm = SpectrumModel(beam, fluid, model, f, n_modes, temperature)
    free = options.free
    legal = sm.legal_names()
    for name in free:
        if name not in legal:
            why = ("needs a GammaTable over several floor gaps as the model"
                   if name == "floor_gap" else "a clamped-free beam has no tension")
            raise ValueError(f"free: {name!r} is not identifiable here ({why}); "
                             f"allowed: {', '.join(legal)}")
    start = dict(options.start)
    values = _defaults(sm, beam, x0, free, start)
    bounds = _bounds(sm, free, options.bounds)
    if options.seed_from_peaks:
        _seed(sm, values, free, start, f, p)
    fitter = Fitter(sm, p, k, values, free, bounds, method=options.method, block=options.block)
    if "floor_gap" in free and "floor_gap" not in start:
        _scan_floor_gap(fitter)  # the likelihood can have several maxima in the gap
    fitter.fit()
    spikes = np.zeros(0)
    if options.flag_spikes:
        for _ in range(3):
            prob = spike_probability(p, fitter.expected(fitter.values), k)
            bad = (prob < SPIKE_ALPHA / p.size) & fitter.mask
            if not bad.any():
                break
            fitter.mask &= ~bad
            fitter.fit()
        spikes = f[~fitter.mask]
    return _result(fitter, sm, f, p, k, free, options.profiled(), options.bootstrap,
                   options.rng, spikes)


def _defaults(sm, beam, x0, free, start) -> dict:
    v = {"tension": beam.tension, "youngs_modulus": beam.youngs_modulus, "x0": x0,
         "scale": 1.0, "background": 0.0, "flicker": 0.0,
         "intrinsic_quality_factor": math.inf, "floor_gap": None}
    if sm.is_table:
        lo, hi = sm.floor_gap_range()
        v["floor_gap"] = math.sqrt(lo * hi)
    v.update(start)
    return v


def _bounds(sm, free, user) -> dict:
    out = {}
    for n in free:
        if n == "floor_gap":
            b = sm.floor_gap_range()
        elif n == "x0":
            b = (1e-6, 1.0 if sm.beam.is_cantilever else 1 - 1e-6)
        elif n in ("tension", "background", "flicker"):
            b = (0.0, np.inf)
        else:
            b = (0.0, np.inf)
        out[n] = user.get(n, b)  # FitOptions checked the user's bounds
    return out


def _seed(sm, values, free, start, f, p) -> None:
    peaks = lorentzian_peaks(f, p)
    low = float(np.percentile(p, 2))
    if "intrinsic_quality_factor" in free and "intrinsic_quality_factor" not in start:
        values["intrinsic_quality_factor"] = (float(np.median([q for _, q, _ in peaks]))
                                              if peaks else 1e3)
    for name in ("tension", "youngs_modulus"):
        if name in free and name not in start and peaks:
            values[name] = seed_frequency_parameter(sm, values, peaks, name)
    if "scale" in free and "scale" not in start and peaks:
        values["scale"] = seed_scale(sm, values, peaks)
    if "background" in free and "background" not in start:
        values["background"] = max(low * 0.5, 1e-300)
    if "flicker" in free and "flicker" not in start:
        values["flicker"] = max(low * 0.05 * f[0], 1e-300)
    if "tension" in free and values["tension"] <= 0:
        values["tension"] = 1e-3 * (2 * sm.beam.youngs_modulus * sm.beam.second_moment
                                    / sm.beam.length**2)


def _result(fitter, sm, f, p, k, free, profile, bootstrap, rng, spikes,
            restarts: int = 2) -> FitResult:
    cov, kind = fitter.covariance()
    err = np.sqrt(np.maximum(np.diag(cov), 0.0))
    with np.errstate(invalid="ignore", divide="ignore"):
        corr = cov / np.outer(err, err)
    errors = dict(zip(free, err.tolist(), strict=True))
    values = dict(fitter.values)
    s = sm(values)[fitter.mask]
    pm = p[fitter.mask]
    dev = float(2 * k * np.sum(pm / s - 1 - np.log(pm / s)))
    loglik = fitter.log_likelihood(values)
    bounds, profiles = {}, {}
    for name in profile:
        grid, delta = profile_likelihood(fitter, name, loglik)
        if delta.min() < -0.1 and restarts:  # the profile found a better optimum: restart
            fitter.values = dict(values, **{name: float(grid[np.argmin(delta)])})
            fitter.fit()
            return _result(fitter, sm, f, p, k, free, profile, bootstrap, rng, spikes,
                           restarts - 1)
        delta = np.maximum(delta, 0.0)
        profiles[name] = (grid, delta)
        side = _one_sided(grid, delta, values[name])
        if side is not None:
            bounds[name] = side
            errors[name] = math.nan
    fitter.values = values
    boot = _bootstrap(fitter, sm, bootstrap, rng) if bootstrap else None
    fitter.values = values
    result = FitResult(values=values, free=free, errors=errors, covariance=cov,
                       correlation=corr, log_likelihood=loglik, deviance=dev,
                       degrees_of_freedom=int(fitter.mask.sum()) - len(free), n_averages=k,
                       frequencies=f, psd=p, mask=fitter.mask.copy(), model=sm,
                       information=kind, bounds=bounds, profiles=profiles, spikes=spikes,
                       bootstrap=boot, method=fitter.method, message=fitter.message)
    for a, b, rho in result.correlated_pairs(CORRELATION_WARNING):
        warnings.warn(f"fit_spectrum: {a} and {b} are correlated (rho = {rho:+.3f} beyond "
                      f"+-{CORRELATION_WARNING}): their errors are not separately meaningful",
                      FitWarning, stacklevel=2)
    return result


def profile_likelihood(fitter, name: str, loglik_max: float, n: int = 13):
    """(grid, Delta(-2 ln L)) over ``name`` with the other free parameters refitted."""
    if name not in fitter.free:
        raise ValueError(f"profile: {name!r} is not a free parameter")
    best = dict(fitter.values)
    lo, hi = fitter.bounds[name]
    if name == "floor_gap" or (lo > 0 and np.isfinite(hi)):
        grid = np.geomspace(lo, hi, n) if lo > 0 else np.linspace(lo, hi, n)
    else:
        v = best[name]
        grid = v * np.geomspace(0.5, 2.0, n)
    others = tuple(x for x in fitter.free if x != name)
    delta = []
    for g in grid:
        sub = Fitter(fitter.model, fitter.psd, fitter.k, dict(best, **{name: float(g)}),
                     others, {x: fitter.bounds[x] for x in others}, fitter.method, fitter.block)
        sub.mask = fitter.mask
        if others:
            sub.fit()
        delta.append(2.0 * (loglik_max - sub.log_likelihood(sub.values)))
    fitter.values = best
    return grid, np.array(delta)


def _scan_floor_gap(fitter, n: int = 9) -> None:
    """Start the floor gap at the best of ``n`` log-spaced gaps (others refitted at each)."""
    lo, hi = fitter.bounds["floor_gap"]
    others = tuple(x for x in fitter.free if x != "floor_gap")
    best, best_ll = None, -np.inf
    for g in np.geomspace(lo, hi, n):
        sub = Fitter(fitter.model, fitter.psd, fitter.k, dict(fitter.values, floor_gap=float(g)),
                     others, {x: fitter.bounds[x] for x in others}, fitter.method, fitter.block)
        if others:
            sub.fit()
        ll = sub.log_likelihood(sub.values)
        if ll > best_ll:
            best, best_ll = sub.values, ll
    fitter.values = dict(best)


def _one_sided(grid, delta, value):
    """("lower", bound) if Delta stays < 1 up to the grid's top, ("upper", ...) mirrored."""
    above, below = grid >= value, grid <= value
    if delta[above].max(initial=0) < 1.0 and delta[below].max(initial=0) >= 1.0:
        g, d = grid[below][::-1], delta[below][::-1]
        j = int(np.argmax(d >= 1.0))
        return ("lower", float(np.interp(1.0, [d[j - 1], d[j]], [g[j - 1], g[j]])))
    if delta[below].max(initial=0) < 1.0 and delta[above].max(initial=0) >= 1.0:
        g, d = grid[above], delta[above]
        j = int(np.argmax(d >= 1.0))
        return ("upper", float(np.interp(1.0, [d[j - 1], d[j]], [g[j - 1], g[j]])))
    return None


def _bootstrap(fitter, sm, n: int, rng) -> dict:
    """Refit ``n`` spectra drawn as S_fit Gamma(K, 1/K); name -> estimates."""
    rng = np.random.default_rng(rng)
    best = dict(fitter.values)
    s = sm(best)
    out = {name: [] for name in fitter.free}
    for _ in range(int(n)):
        draw = s * rng.gamma(fitter.k, 1.0 / fitter.k, size=s.size)
        sub = Fitter(sm, draw, fitter.k, dict(best), fitter.free, fitter.bounds, fitter.method,
                     fitter.block)
        sub.mask = fitter.mask
        v = sub.fit()
        for name in fitter.free:
            out[name].append(v[name])
    return {k: np.array(v) for k, v in out.items()}
