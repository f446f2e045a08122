"""Reynolds-number grids for :class:`~hydrofem.tables.GammaTable`.

A table is solved on a grid of the frequency Reynolds number Re = rho_f omega b^2 / (4 mu_f)
(Sader 1998) and interpolated in ln Re between the nodes; :func:`reynolds_grid` makes the
grid, :func:`reynolds_grid_for` chooses its range from a beam's spectrum.
"""

from __future__ import annotations

import math

import numpy as np

from .._validation import require_count, require_positive, require_positive_array

__all__ = ["check_floor_gaps", "check_reynolds_grid", "reynolds_grid", "reynolds_grid_for"]

#: Minimum number of Re grid points (a cubic spline with a meaningful end slope).
_MIN_RE_POINTS = 4


def reynolds_grid(re_min: float, re_max: float, n: int, kind: str = "log") -> np.ndarray:
    """Grid of Reynolds numbers for a :class:`GammaTable`.

    Parameters
    ----------
    re_min, re_max : float
        Smallest and largest Re (0 < re_min < re_max); both are grid points.
    n : int
        Number of points (>= 2).
    kind : {"log", "chebyshev"}, optional
        ``"log"`` (default): uniform in log Re, the best choice for the cubic-spline
        interpolant (measured on a bounded-box test function, 40 points over 1e-3..1e3: max
        relative error 6e-5 inside the grid, 3e-4 with Chebyshev nodes). ``"chebyshev"``:
        Chebyshev-Lobatto nodes in log Re, clustered towards both ends; the interior is
        coarser, but the end slopes that fix the extrapolation are ~10-100x more accurate
        (extrapolated limits to ~1e-6 instead of ~2e-5).

    Returns
    -------
    numpy.ndarray
        ``n`` strictly increasing Reynolds numbers, exactly ``re_min`` and ``re_max`` at the ends.
    """
    lo = require_positive("re_min", re_min)
    hi = require_positive("re_max", re_max)
    n = require_count("n", n, minimum=2)
    if not lo < hi:
        raise ValueError(f"re_min must be < re_max, got re_min={lo!r}, re_max={hi!r}")
    a, b = math.log(lo), math.log(hi)
    if kind == "chebyshev":
        t = -np.cos(np.pi * np.arange(n) / (n - 1))  # -1 ... 1
        t[0], t[-1] = -1.0, 1.0
        grid = np.exp(0.5 * (a + b) + 0.5 * (b - a) * t)
    elif kind == "log":
        grid = np.exp(np.linspace(a, b, n))
    else:
        raise ValueError(f"kind must be 'chebyshev' or 'log', got {kind!r}")
    grid[0], grid[-1] = lo, hi
    return grid


def reynolds_grid_for(beam, fluid, n_modes: int = 11, n: int = 40, kind: str = "log",
                      low: float = 0.3, high: float = 2.0) -> np.ndarray:
    """Re grid that covers the noise spectrum of ``beam`` in ``fluid`` (its first n_modes peaks).

    From the Re of ``low`` times the estimated fluid-loaded first peak
    f_1 / sqrt(1 + T0 Gamma'_blade(f_1)) (f_1 in air, ~f_1 / 4.5 in water) to the Re of
    ``high`` f_N, N = n_modes; the table's physical extrapolation covers the rest.

    Parameters
    ----------
    beam : Beam
    fluid : Fluid
    n_modes : int
        Modes of the spectrum.
    n : int
        Grid points.
    kind : {"log", "chebyshev"}
        See :func:`reynolds_grid`.
    low, high : float
        Factors on the lowest peak and the highest natural frequency.
    """
    from ..spectrum import loaded_first_frequency

    f_lo = require_positive("low", low) * loaded_first_frequency(beam, fluid)
    f_hi = require_positive("high", high) * float(beam.natural_frequencies(n_modes)[-1])
    re = fluid.reynolds(2.0 * np.pi * np.array([f_lo, f_hi]), beam.width)
    return reynolds_grid(float(re[0]), float(re[1]), n, kind)


def check_reynolds_grid(reynolds) -> np.ndarray:
    """``reynolds`` as a float array if it is a valid table grid (1-D, > 0, finite, strictly
    increasing, >= 4 points), else ValueError."""
    re = require_positive_array("reynolds", reynolds)
    if re.ndim != 1:
        raise ValueError(f"reynolds grid must be 1-D, got shape {re.shape}")
    if re.size < _MIN_RE_POINTS:
        raise ValueError(f"reynolds grid needs at least {_MIN_RE_POINTS} points, got {re.size}")
    if np.any(np.diff(re) <= 0):
        raise ValueError("reynolds grid must be strictly increasing (no duplicates)")
    return re


def check_floor_gaps(floor_gaps) -> np.ndarray:
    """``floor_gaps`` (m) as a float array if scalar or 1-D, > 0, finite, strictly increasing,
    else ValueError."""
    gaps = require_positive_array("floor_gaps", floor_gaps, "m")
    if gaps.ndim != 1:
        raise ValueError(f"floor_gaps must be a scalar or 1-D, got shape {gaps.shape}")
    if np.any(np.diff(gaps) <= 0):
        raise ValueError("floor_gaps must be strictly increasing (no duplicates)")
    return gaps
