"""Reynolds-number grids for :class:`~hydrofem.tables.GammaTable`.

A table is solved on a grid of the frequency Reynolds number Re = rho_f omega b^2 / (4 mu_f)
(Sader 1998) and interpolated in ln Re between the nodes; :func:`reynolds_grid` makes the
grid, :func:`reynolds_grid_for` chooses its range from a beam's spectrum.
"""

from __future__ import annotations

import math

import numpy as np

from ..utils.validation import require_count, require_positive, require_positive_array

__all__ = ["KAPPA_SCALE", "axial_wavenumber_grid", "check_axial_wavenumbers", "check_floor_gaps",
           "check_reynolds_grid", "reynolds_grid", "reynolds_grid_for"]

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
    from ..physics.spectrum import loaded_first_frequency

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


#: kappa scale of the interpolation variable u = ln(1 + (kappa / KAPPA_SCALE)^2)
#: (:mod:`hydrofem.tables.axial`, eq. A1).
KAPPA_SCALE = 0.1
#: Node spacing in u of :func:`axial_wavenumber_grid` (see its docstring for the measurement):
#: 0.5, 20 nodes for the paper's beam with J = 128 (interpolation error <= 5e-5, half the cost
#: of 0.25, which gives 2e-7 with 38 nodes; the axial tables cost one reduced model per node).
KAPPA_SPACING = 0.5


def axial_wavenumber_grid(beam, n_harmonics: int = 0, n_modes: int = 11,
                          spacing: float = KAPPA_SPACING) -> np.ndarray:
    """kappa nodes of an axial-flow Gamma table for ``beam``: 0 ... kappa_max, uniform in u.

    kappa_max covers the axial harmonics kappa_j = j pi b / L, j <= J = ``n_harmonics``
    (the full modal matrix, :mod:`hydrofem.physics.modal` eq. M2) and the modes' own wavenumbers
    kappa_n = beta_n b / L, n <= ``n_modes`` (the diagonal approximation, eq. M6). The nodes
    are uniform in u = ln(1 + (kappa / KAPPA_SCALE)^2) (eq. A1 of
    :mod:`hydrofem.tables.axial`) with at most ``spacing`` between them, and include kappa = 0
    (the 2D Gamma) and kappa_max.

    Accuracy (the quintic spline of :mod:`hydrofem.tables.axial`, against direct 2.5D solves
    at the mid-nodes; paper section in the air box, l_f = 2 um, P3 coarse mesh, J = 128, 38
    nodes): max relative error in Gamma' or Gamma'' <= 2e-7 for kappa >= pi b / L (every
    kappa_j and kappa_n the modes use) at Re = 1e-3, 0.1, 10, 100; 1.5e-6 in the first
    interval 0 < kappa < 0.05, which no mode queries. Spacing 0.5 (20 nodes): up to 1e-5;
    a cubic spline at spacing 0.25: 3e-6. The error decays like spacing^6.

    Parameters
    ----------
    beam : Beam
    n_harmonics : int
        J (0: no harmonic sum, only the modes' own wavenumbers).
    n_modes : int
        N (>= 1).
    spacing : float
        Largest node spacing in u (> 0).

    Returns
    -------
    numpy.ndarray
        Strictly increasing kappa >= 0 (dimensionless).
    """
    from ..physics.modal import harmonic_wavenumbers, mode_wavenumbers

    n_modes = require_count("n_modes", n_modes)
    spacing = require_positive("spacing", spacing)
    top = float(mode_wavenumbers(beam, n_modes).max())
    if n_harmonics:
        top = max(top, float(harmonic_wavenumbers(beam, n_harmonics)[-1]))
    u_max = math.log1p((top / KAPPA_SCALE) ** 2)
    u = np.linspace(0.0, u_max, max(int(math.ceil(u_max / spacing)), 3) + 1)
    kappa = KAPPA_SCALE * np.sqrt(np.expm1(u))
    kappa[0], kappa[-1] = 0.0, top
    return kappa


def check_axial_wavenumbers(axial_wavenumbers) -> np.ndarray:
    """kappa nodes as a float array if 1-D, finite, >= 0, strictly increasing, else
    ``ValueError`` naming ``axial_wavenumbers``."""
    k = np.atleast_1d(np.asarray(axial_wavenumbers, dtype=float))
    if k.ndim != 1 or k.size == 0 or not np.all(np.isfinite(k)) or np.any(k < 0):
        raise ValueError(f"axial_wavenumbers must be a non-empty 1-D array of finite kappa >= 0 "
                         f"(dimensionless), got {np.asarray(axial_wavenumbers).tolist()!r}")
    if np.any(np.diff(k) <= 0):
        raise ValueError("axial_wavenumbers must be strictly increasing (no duplicates)")
    return k
