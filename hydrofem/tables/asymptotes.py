"""Extrapolation of a Gamma table in Re beyond its grid: the physical asymptotes.

Outside its Re grid a table (:class:`~hydrofem.tables.GammaTableModel`) extrapolates with
physically motivated forms that are C^1-continuous with the interpolating spline at both
edges (value and log-slope matched):

* Re -> 0 (:class:`LowReAsymptote`, :func:`fit_low_re`): in a bounded box the unsteady Stokes
  resolvent is analytic at zero frequency, so Gamma' = c0 + c2 Re^2 + ... (added mass of the
  confined fluid) and Gamma'' Re = d0 + d2 Re^2 + ... (finite Stokes drag). The two terms of
  each are matched to value and log-slope of the spline at Re_min.
* Re -> infinity (:class:`HighReAsymptote`, :func:`fit_high_re`): potential flow plus a
  Stokes boundary layer, Gamma = A + B (1 + i) / sqrt(Re) + C / Re with real A, B and complex
  C, matched to value and log-slope of Gamma' and Gamma'' at Re_max (4 real equations, closed
  form).

If the grid edge is so far from the asymptotic regime that the matched leading coefficients
(c0, d0, A or B) are not positive, the leading-order form alone is matched to the edge value
(continuous, not C^1) and a warning is issued. Extrapolation is allowed over
:class:`ExtrapolationRange` (default Re_min * 1e-8 ... Re_max * 1e4), a ValueError beyond.

Gamma is Sader's (1998) normalised hydrodynamic function (dimensionless), Re the frequency
Reynolds number rho_f omega b^2 / (4 mu_f) (dimensionless).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from ..errors import ExtrapolationWarning
from ..utils.validation import require_positive

__all__ = ["ExtrapolationRange", "HighReAsymptote", "LowReAsymptote", "fit_high_re",
           "fit_low_re"]


@dataclass(frozen=True)
class ExtrapolationRange:
    """How far beyond its Re grid a table may extrapolate.

    Parameters
    ----------
    low_factor : float
        Smallest allowed Re is ``Re_min * low_factor`` (0 < low_factor <= 1; default 1e-8).
    high_factor : float
        Largest allowed Re is ``Re_max * high_factor`` (>= 1; default 1e4).
    """

    low_factor: float = 1e-8
    high_factor: float = 1e4

    def __post_init__(self):
        lo = require_positive("low_factor", self.low_factor)
        hi = require_positive("high_factor", self.high_factor)
        if lo > 1.0:
            raise ValueError(f"low_factor must be <= 1, got {lo!r}")
        if hi < 1.0:
            raise ValueError(f"high_factor must be >= 1, got {hi!r}")
        object.__setattr__(self, "low_factor", lo)
        object.__setattr__(self, "high_factor", hi)

    def bounds(self, re_min: float, re_max: float) -> tuple[float, float]:
        """Allowed (smallest, largest) Re for a grid spanning [re_min, re_max]."""
        return re_min * self.low_factor, re_max * self.high_factor


@dataclass(frozen=True)
class LowReAsymptote:
    """Re -> 0 form Gamma' = c0 + c2 (Re/re0)^2, Gamma'' Re = d0 + d2 (Re/re0)^2.

    ``c0`` is the confined added-mass factor and ``d0`` the Stokes-drag constant
    (Gamma'' ~ d0 / Re); ``re0`` is the grid's smallest Re where the form is matched.
    """

    re0: float
    c0: float
    c2: float
    d0: float
    d2: float

    def __call__(self, reynolds: np.ndarray) -> np.ndarray:
        t = (reynolds / self.re0) ** 2
        return (self.c0 + self.c2 * t) + 1j * (self.d0 + self.d2 * t) / reynolds


@dataclass(frozen=True)
class HighReAsymptote:
    """Re -> infinity form Gamma = a + b (1 + i) / sqrt(Re) + c / Re (a, b real, c complex).

    ``a`` is the potential-flow added-mass factor, ``b`` the boundary-layer coefficient;
    ``re_edge`` is the grid's largest Re where the form is matched.
    """

    re_edge: float
    a: float
    b: float
    c: complex

    def __call__(self, reynolds: np.ndarray) -> np.ndarray:
        v = reynolds ** -0.5
        return self.a + self.b * (1 + 1j) * v + self.c * v**2


def fit_low_re(re0: float, g0: complex, slope_real: float, slope_imag: float) -> LowReAsymptote:
    """Match Gamma' = c0 + c2 (Re/re0)^2 and Gamma'' Re = d0 + d2 (Re/re0)^2 at re0.

    ``slope_*`` are d ln Gamma' / d ln Re and d ln Gamma'' / d ln Re at re0. Value and slope
    matching gives c2 = Gamma' s'/2 and d2 = Gamma'' re0 (1 + s'')/2. Falls back to the
    leading order (c2 = d2 = 0, continuous only) if c0 or d0 would not be positive.

    Parameters
    ----------
    re0 : float
        Smallest Re of the grid (> 0).
    g0 : complex
        Gamma at ``re0``.
    slope_real, slope_imag : float
        Log-slopes of Gamma' and Gamma'' at ``re0`` (of the interpolating spline).

    Returns
    -------
    LowReAsymptote

    Warns
    -----
    hydrofem.errors.ExtrapolationWarning
        (A UserWarning) when falling back to the leading order.
    """
    gr, gi = g0.real * 1.0, g0.imag * re0
    c2 = 0.5 * gr * slope_real
    d2 = 0.5 * gi * (1.0 + slope_imag)
    c0, d0 = gr - c2, gi - d2
    if c0 > 0 and d0 > 0:
        return LowReAsymptote(float(re0), float(c0), float(c2), float(d0), float(d2))
    warnings.warn(
        f"the low-Re end of the grid (Re={re0:.3g}, slopes {slope_real:.3g}, {slope_imag:.3g} "
        f"of ln Gamma', ln Gamma'' vs ln Re; expected ~0 and ~-1) is not in the Stokes regime; "
        f"extrapolating to lower Re at leading order only - extend the grid to lower Re",
        ExtrapolationWarning, stacklevel=3,
    )
    return LowReAsymptote(float(re0), float(gr), 0.0, float(gi), 0.0)


def fit_high_re(re_e: float, g_e: complex, slope_real: float,
                slope_imag: float) -> HighReAsymptote | None:
    """Match Gamma = a + b (1+i) v + c v^2, v = Re^-1/2, to value and log-slope at re_e.

    With u = re_e^-1/2, D = Gamma x slope (d Gamma / d ln Re) the 4 real equations give
    b = 2 (Gamma'' + D'') / u, Im c = -(Gamma'' + 2 D'') / u^2,
    Re c = -(D' + Gamma'' + D'') / u^2, a = Gamma' - Gamma'' + D' - D''.
    Falls back to a = Gamma' - Gamma'', b = Gamma'' / u, c = 0 if a or b is not positive;
    a, b > 0 guarantee Gamma', Gamma'' > 0 for all Re > re_e. Returns None (no
    extrapolation possible) if even then a <= 0, i.e. Gamma' <= Gamma'' at the edge.

    The parameters are those of :func:`fit_low_re`, at the largest Re of the grid ``re_e``
    (Gamma ``g_e``). Returns a :class:`HighReAsymptote`, or None; warns
    (:class:`~hydrofem.errors.ExtrapolationWarning`) when falling back to the leading order.
    """
    gr, gi = float(g_e.real), float(g_e.imag)
    dr, di = gr * slope_real, gi * slope_imag
    u = re_e ** -0.5
    a = gr - gi + dr - di
    b = 2.0 * (gi + di) / u
    c = complex(-(dr + gi + di), -(gi + 2.0 * di)) / u**2
    if a > 0 and b > 0:
        return HighReAsymptote(float(re_e), float(a), float(b), c)
    a, b = gr - gi, gi / u
    warnings.warn(
        f"the high-Re end of the grid (Re={re_e:.3g}, slopes {slope_real:.3g}, "
        f"{slope_imag:.3g} of ln Gamma', ln Gamma'' vs ln Re; expected ~0 and ~-1/2) is not in "
        f"the boundary-layer regime; extrapolating at leading order only - extend the grid to "
        f"higher Re",
        ExtrapolationWarning, stacklevel=3,
    )
    if a <= 0:  # Gamma' <= Gamma'' at the edge: no sensible extrapolation; refused on use
        return None
    return HighReAsymptote(float(re_e), float(a), float(b), 0j)
