"""Start values: per-peak Lorentzian (harmonic-oscillator) fits that seed tension and scale.

Each peak of the data is fitted on its own with S_n(f) = A f_n^3/Q / ((f_n^2 - f^2)^2 +
f^2 f_n^2/Q^2) + c (the single-mode form of the model), as AFM thermal tunes do. The peak
frequencies then fix the tension (or, for a cantilever, E) by matching the model's loaded
resonances f_n / sqrt(1 + T0 Gamma'), and the peak areas fix the scale, area = scale k_B T / k_n.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import curve_fit, minimize_scalar

from ..physics.constants import BOLTZMANN


def lorentzian_peaks(f, psd, max_peaks: int = 12):
    """[(f_peak Hz, Q, area)] of the most prominent peaks, by frequency (failed fits dropped)."""
    from scipy.signal import find_peaks  # scipy.signal loads only when a fit is seeded

    logp = np.log(np.maximum(psd, np.min(psd[psd > 0])))
    width = max(3, len(f) // 2000)
    smooth = np.convolve(logp, np.ones(width) / width, mode="same")
    idx, props = find_peaks(smooth, prominence=1.0)
    order = np.argsort(props["prominences"])[::-1][:max_peaks]
    out = []
    for i in sorted(idx[order]):
        fp = f[i]
        lo, hi = np.searchsorted(f, [fp / 1.5, fp * 1.5])
        ff, pp = f[lo:hi], psd[lo:hi]
        if ff.size < 5:
            continue
        base = float(np.percentile(pp, 5))
        half = pp > base + 0.5 * (psd[i] - base)
        q0 = fp / max(ff[half][-1] - ff[half][0], f[1] - f[0]) if half.sum() > 1 else 10.0

        def sho(x, a, f0, q, c):
            return a * f0**3 / q / ((f0**2 - x**2) ** 2 + x**2 * f0**2 / q**2) + c

        a0 = (psd[i] - base) * fp / q0
        try:
            popt, _ = curve_fit(sho, ff, pp, p0=[a0, fp, q0, base], sigma=np.maximum(pp, 1e-300),
                                maxfev=2000)
        except (RuntimeError, ValueError):
            continue
        a, f0, q, _c = popt
        if a > 0 and q > 0 and ff[0] < f0 < ff[-1]:
            out.append((float(f0), float(q), float(a * np.pi / 2.0)))  # area = pi A / 2
    return out


def seed_frequency_parameter(model, values, peaks, name: str):
    """Tension (N) or Young's modulus (Pa) whose loaded resonances best match the peaks."""
    fp = np.array([p[0] for p in peaks])
    if fp.size == 0:
        return values[name]
    loading = 1.0 + model.mass_loading * np.interp(fp, model.frequencies,
                                                   model.gamma(values.get("floor_gap")).real)
    f_vac = fp * np.sqrt(loading)

    def cost(log_value):
        v = dict(values, **{name: float(np.exp(log_value))})
        fn = model.beam_with(v["tension"], v["youngs_modulus"]).natural_frequencies(
            model.n_modes)
        return float(np.sum(np.min(np.log(f_vac[:, None] / fn[None, :]) ** 2, axis=1)))

    beam = model.beam
    ref = (2.0 * beam.youngs_modulus * beam.second_moment / beam.length**2
           if name == "tension" else beam.youngs_modulus)
    grid = np.log(ref) + np.linspace(np.log(1e-4), np.log(1e6), 61)
    j = int(np.argmin([cost(g) for g in grid]))
    res = minimize_scalar(cost, bounds=(grid[max(j - 1, 0)], grid[min(j + 1, grid.size - 1)]),
                          method="bounded")
    return float(np.exp(res.x))


def seed_scale(model, values, peaks) -> float:
    """Median over peaks of area / (k_B T / k_n) of the nearest mode."""
    omega_n, k_n, _ = model.modes(values["tension"], values["youngs_modulus"], values["x0"])
    fn = omega_n / (2 * np.pi)
    ratios = []
    for fp, _q, area in peaks:
        n = int(np.argmin(np.abs(np.log(fp / fn))))
        if np.isfinite(k_n[n]):
            ratios.append(area / (BOLTZMANN * model.temperature / k_n[n]))
    return float(np.median(ratios)) if ratios else values["scale"]
