"""The fitter: parameter transforms, the Gamma(K) MLE, the observed information, profiles,
spike flagging and the parametric bootstrap (used by :func:`hydrofem.fit_spectrum`)."""

from __future__ import annotations

import math
import warnings

import numpy as np
from scipy.optimize import least_squares

from ..errors import FitWarning
from .likelihood import block_average, deviance_residuals, gamma_log_likelihood
from .model import SpectrumModel

#: Parameters fitted in ln(value) (positive, scale-free); the others linearly with bounds.
LOG_PARAMETERS = ("scale", "floor_gap", "intrinsic_quality_factor", "youngs_modulus")


class Fitter:
    """Maximum-likelihood fit of ``free`` parameters of a :class:`SpectrumModel`.

    ``values`` holds every parameter (fixed ones and start values of free ones); ``bounds``
    maps a free name to (lo, hi) in its own units.
    """

    def __init__(self, model: SpectrumModel, psd, n_averages: float, values: dict, free,
                 bounds: dict, method: str = "mle", block: int = 1):
        self.model, self.free = model, tuple(free)
        self.psd, self.k = np.asarray(psd, dtype=float), float(n_averages)
        self.values = dict(values)
        self.method, self.block = method, int(block)
        self.mask = np.ones(self.psd.size, dtype=bool)
        self.bounds = bounds
        self.refs = {n: (1.0 if n in LOG_PARAMETERS else max(abs(self.values[n]), 1e-300))
                     for n in self.free}

    # ---------------------------------------------------------------- transforms
    def to_u(self, values: dict) -> np.ndarray:
        return np.array([math.log(values[n]) if n in LOG_PARAMETERS else values[n] / self.refs[n]
                         for n in self.free])

    def from_u(self, u) -> dict:
        v = dict(self.values)
        for n, x in zip(self.free, u, strict=True):
            value = float(math.exp(x)) if n in LOG_PARAMETERS else float(x * self.refs[n])
            lo, hi = self.bounds[n]
            v[n] = min(max(value, lo), hi)  # exp(ln(hi)) may round just above hi
        return v

    def dtheta_du(self, values: dict) -> np.ndarray:
        return np.array([values[n] if n in LOG_PARAMETERS else self.refs[n] for n in self.free])

    def u_bounds(self):
        lo, hi = [], []
        for n in self.free:
            a, b = self.bounds[n]
            if n in LOG_PARAMETERS:
                lo.append(math.log(a) if a > 0 else -np.inf)
                hi.append(math.log(b) if np.isfinite(b) else np.inf)
            else:
                lo.append(a / self.refs[n])
                hi.append(b / self.refs[n])
        return np.array(lo), np.array(hi)

    # ---------------------------------------------------------------- objective
    def expected(self, values: dict) -> np.ndarray:
        return self.model(values)

    def residuals(self, u) -> np.ndarray:
        s = self.expected(self.from_u(u))
        if np.any(~np.isfinite(s)) or np.any(s <= 0):
            return np.full(int(self._n_resid()), 1e150)
        return self._resid_from_s(s)

    def _n_resid(self):
        return self.mask.sum() if self.method == "mle" else self.mask.sum() // self.block

    def _resid_from_s(self, s):
        p, s = self.psd[self.mask], s[self.mask]
        if self.method == "mle":
            return deviance_residuals(p, s, self.k)
        f = self.model.frequencies[self.mask]
        _, pb = block_average(f, p, self.block)
        _, sb = block_average(f, s, self.block)
        return math.sqrt(self.k * self.block) * (pb - sb) / pb

    def log_likelihood(self, values: dict) -> float:
        s = self.expected(values)
        return gamma_log_likelihood(self.psd[self.mask], s[self.mask], self.k)

    # ---------------------------------------------------------------- fit
    def fit(self, start: dict | None = None) -> dict:
        """Maximise the likelihood from ``start`` (default: the current values)."""
        if start is not None:
            self.values.update(start)
        lo, hi = self.u_bounds()
        margin = lambda b: np.where(np.isfinite(b), 1e-9 * np.maximum(1, abs(b)), 0.0)  # noqa
        u0 = np.clip(self.to_u(self.values), lo + margin(lo), hi - margin(hi))
        res = least_squares(self.residuals, u0, bounds=(lo, hi), method="trf", x_scale="jac",
                            xtol=1e-10, ftol=1e-12, gtol=1e-10, max_nfev=400)
        self.values = self.from_u(res.x)
        self.success = bool(res.success)
        self.message = str(res.message)
        return self.values

    # ---------------------------------------------------------------- curvature
    def information(self) -> np.ndarray:
        """Observed information -d^2 ln L / d u^2 at the current values (Gamma(K) likelihood):

        H = sum_i K [(2 P/S - 1) / S^2 dS dS^T - (P/S - 1) / S d^2 S]

        with dS, d^2 S by central differences of the deterministic model (steps ~1e-4 in u).
        """
        u0 = self.to_u(self.values)
        n = u0.size
        lo, hi = self.u_bounds()
        # steps 1e-4 in u, shrunk next to a bound (a parameter on its bound gets a tiny step:
        # its Gaussian error is then meaningless, see the profile likelihood)
        h = np.maximum(np.minimum(1e-4, 0.5 * np.minimum(hi - u0, u0 - lo)), 1e-9)
        s0 = self.expected(self.values)
        mask = self.mask
        p, s0m = self.psd[mask], s0[mask]
        ds = np.empty((n, mask.sum()))
        plus, minus = [], []
        for j in range(n):
            e = np.zeros(n)
            e[j] = h[j]
            sp = self.expected(self.from_u(u0 + e))[mask]
            sm = self.expected(self.from_u(u0 - e))[mask]
            plus.append(sp)
            minus.append(sm)
            ds[j] = (sp - sm) / (2 * h[j])
        d2 = np.empty((n, n, mask.sum()))
        for j in range(n):
            d2[j, j] = (plus[j] - 2 * s0m + minus[j]) / h[j] ** 2
            for i in range(j):
                e = np.zeros(n)
                e[i], e[j] = h[i], h[j]
                spp = self.expected(self.from_u(u0 + e))[mask]
                smm = self.expected(self.from_u(u0 - e))[mask]
                # d2S/du_i du_j from the diagonal second differences (one pair of evaluations)
                d2[i, j] = d2[j, i] = ((spp - 2 * s0m + smm) / (h[i] * h[j])
                                       - d2[i, i] * h[i] / h[j] - d2[j, j] * h[j] / h[i]) / 2
        r = p / s0m
        w1 = self.k * (2 * r - 1) / s0m**2
        w2 = self.k * (r - 1) / s0m
        return (ds * w1) @ ds.T - np.einsum("ijb,b->ij", d2, w2)

    def fisher(self) -> np.ndarray:
        """Expected information sum K / S^2 dS dS^T (used if the observed one is not PD)."""
        u0 = self.to_u(self.values)
        s0 = self.expected(self.values)[self.mask]
        rows = []
        for j in range(u0.size):
            e = np.zeros(u0.size)
            e[j] = 1e-5 if u0[j] + 1e-5 <= self.u_bounds()[1][j] else -1e-5
            rows.append((self.expected(self.from_u(u0 + e))[self.mask] - s0) / e[j])
        ds = np.array(rows)
        return (ds * (self.k / s0**2)) @ ds.T

    def covariance(self) -> tuple[np.ndarray, str]:
        """Covariance of the free parameters in their own units, and which information."""
        kind = "observed"
        h = self.information()
        try:
            np.linalg.cholesky(h)
        except np.linalg.LinAlgError:
            warnings.warn("the observed information is not positive definite at the optimum "
                          "(a parameter at a bound, or not identifiable); using the expected "
                          "(Fisher) information", FitWarning, stacklevel=3)
            h, kind = self.fisher(), "expected"
        cov_u = np.linalg.pinv(h)
        d = self.dtheta_du(self.values)
        return cov_u * np.outer(d, d), kind
