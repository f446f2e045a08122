"""Tabulated hydrodynamic functions Gamma(Re, floor gap) of a beam cross-section in a box.

A FEM solve of the 2D unsteady Stokes problem costs ~0.1-0.3 s per Reynolds number, while a
noise spectrum needs Gamma at thousands of frequencies. :class:`GammaTable` therefore solves
once on a grid of Re (and of floor gaps), caches the result on disk and interpolates.

Fluid independence
------------------
In Sader's (1998) normalisation (see :mod:`hydrofem.hydrodynamics.base`),
Gamma = Gamma' + i Gamma'' depends only on the frequency Reynolds number
Re = rho_f omega b^2 / (4 mu_f) and on the *shape* of the geometry, i.e. the ratios
thickness / width, wall_gap / width and floor_gap / width. A table is therefore valid for any
Newtonian fluid (air, water, ...): the fluid only decides which Re a frequency maps to.

Interpolation (inside the Re grid)
----------------------------------
Not-a-knot cubic splines (:class:`scipy.interpolate.CubicSpline`) of ln Gamma' and ln Gamma''
against ln Re. Both parts are positive in a bounded box (checked; a non-positive value from the
solver raises). In log-log form they are smooth, almost piecewise linear curves (slopes 0 and
-1 at low Re, 0 and -1/2 at high Re), which a cubic spline reproduces to O(h^4); PCHIP would
guarantee monotonicity but is only O(h^3) accurate and flattens the curve near every data point
where the slope changes sign, and the log-log data have no kinks that would make the spline
overshoot (the tests check monotonicity of the interpolant on a monotone synthetic table).

Between floor gaps, ln Gamma' and ln Gamma'' are interpolated node by node in ln(floor gap)
(cubic for >= 4 gaps, quadratic for 3, linear for 2); extrapolation in floor gap is refused.

Extrapolation in Re (outside the grid)
--------------------------------------
Physically motivated and C^1-continuous with the spline at both edges:

* Re -> 0: in a bounded box the unsteady Stokes resolvent is analytic at zero frequency, so
  Gamma' = c0 + c2 Re^2 + ... (added mass of the confined fluid) and
  Gamma'' Re = d0 + d2 Re^2 + ... (finite Stokes drag). The two terms of each are matched to
  value and log-slope of the spline at Re_min.
* Re -> infinity: potential flow plus a Stokes boundary layer,
  Gamma = A + B (1 + i) / sqrt(Re) + C / Re with real A, B and complex C, matched to value and
  log-slope of Gamma' and Gamma'' at Re_max (4 real equations, closed form).

If the grid edge is so far from the asymptotic regime that the matched leading coefficients
(c0, d0, A or B) are not positive, the leading-order form alone is matched to the edge value
(continuous, not C^1) and a warning is issued. Extrapolation is allowed over
``ExtrapolationRange`` (default Re_min * 1e-8 ... Re_max * 1e4), a ValueError beyond.
"""

from __future__ import annotations

import dataclasses
import datetime as _dt
import inspect
import json
import math
import multiprocessing
import os
import queue as _queue
import sys
import warnings
from collections.abc import Callable, Mapping
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.interpolate import CubicSpline, make_interp_spline

from .._validation import require_count, require_positive, require_positive_array
from ..hydrodynamics.base import as_reynolds
from ..io import atomic_write, canonical_json, netcdf_engine
from . import store as _cache

__all__ = [
    "BoxGeometry",
    "ExtrapolationRange",
    "GammaTable",
    "GammaTableModel",
    "HighReAsymptote",
    "LowReAsymptote",
    "SectionInfo",
    "hydrofem_version",
    "reynolds_grid",
    "reynolds_grid_for",
]

#: Relative tolerance for matching a requested floor gap to a tabulated one / the range ends.
_GAP_RTOL = 1e-12
#: Minimum number of Re grid points (a cubic spline with a meaningful end slope).
_MIN_RE_POINTS = 4


# --------------------------------------------------------------------------------------------
# small public helpers
# --------------------------------------------------------------------------------------------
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
    from ..hydrodynamics import SaderBlade
    from ..spectrum import mass_loading

    fn = beam.natural_frequencies(n_modes)
    omega1 = 2.0 * np.pi * fn[0]
    blade = SaderBlade().gamma(fluid.reynolds(omega1, beam.width))
    loading = 1.0 + mass_loading(beam, fluid) * blade.real
    f_lo = require_positive("low", low) * fn[0] / math.sqrt(loading)
    f_hi = require_positive("high", high) * fn[-1]
    re = fluid.reynolds(2.0 * np.pi * np.array([f_lo, f_hi]), beam.width)
    return reynolds_grid(float(re[0]), float(re[1]), n, kind)


def hydrofem_version() -> str:
    """Installed hydrofem version, or ``"0+unknown"`` when running from a source tree."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("hydrofem")
    except PackageNotFoundError:
        return "0+unknown"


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
class SectionInfo:
    """Fluid-independent description of a beam cross-section, as stored in a table.

    Parameters
    ----------
    kind : str
        Lower-case class name of the section (``"rectangle"``, ``"circle"``, ``"polygon"``).
    params : tuple of (name, value)
        The section's constructor arguments in m (polygon points as nested tuples).
    width : float
        Width b in m (defines Re and normalises Gamma).
    height : float
        Extent in the direction of motion (the thickness) in m.
    """

    kind: str
    params: tuple
    width: float
    height: float

    @classmethod
    def from_section(cls, section) -> SectionInfo:
        """Describe a section object (``hydrofem.fem.Rectangle``, ``Circle``, ``Polygon``, ...)."""
        if isinstance(section, SectionInfo):
            return section
        if not dataclasses.is_dataclass(section) or isinstance(section, type):
            raise ValueError(
                f"section must be a section dataclass instance such as "
                f"hydrofem.fem.Rectangle(width, thickness), got {section!r}"
            )
        params = tuple((f.name, _freeze(getattr(section, f.name)))
                       for f in dataclasses.fields(section))
        width = _section_extent(section, params, ("width", "diameter"))
        height = _section_extent(section, params, ("height", "thickness", "diameter"))
        return cls(type(section).__name__.lower(), params, width, height)

    @classmethod
    def from_dict(cls, d: Mapping) -> SectionInfo:
        """Inverse of :meth:`as_dict`."""
        params = tuple((str(k), _freeze(v)) for k, v in d["params"].items())
        return cls(str(d["kind"]), params, float(d["width"]), float(d["height"]))

    def as_dict(self) -> dict:
        """JSON-able dict (kind, params, width, height)."""
        return {"kind": self.kind, "params": dict(self.params), "width": self.width,
                "height": self.height}

    @property
    def thickness_over_width(self) -> float:
        """Aspect ratio height / width (dimensionless)."""
        return self.height / self.width

    def label(self) -> str:
        """Short readable label, e.g. ``rectangle_b900nm_h93nm`` (used in cache file names)."""
        fl = _cache.format_length
        if self.kind == "circle":
            return f"circle_d{fl(self.width)}"
        extra = ""
        points = dict(self.params).get("points")
        if isinstance(points, tuple):
            extra = f"_n{len(points)}"
        return f"{self.kind}_b{fl(self.width)}_h{fl(self.height)}{extra}"


@dataclass(frozen=True)
class BoxGeometry:
    """Stand-in for ``hydrofem.fem.Box`` handed to a custom ``model_factory`` if hydrofem.fem
    is not importable: the same two attributes, wall_gap and floor_gap, in m."""

    wall_gap: float
    floor_gap: float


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


# --------------------------------------------------------------------------------------------
# one floor gap: the hydrodynamic model
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False, repr=False)
class GammaTableModel:
    """Interpolated Gamma(Re) of one geometry (one floor gap); a hydrodynamic model.

    Usually obtained from :meth:`GammaTable.at_floor_gap`. Picklable (only arrays and floats).

    Parameters
    ----------
    floor_gap : float
        Floor gap in m.
    reynolds : array_like
        Strictly increasing Re grid (>= 4 points).
    values : array_like of complex
        Gamma at the grid points (Gamma' > 0, Gamma'' > 0).
    wall_gap : float
        Wall gap in m (informational).
    section : SectionInfo
        Cross-section (informational).
    extrapolation : ExtrapolationRange, optional
        Allowed Re range beyond the grid.
    """

    floor_gap: float
    reynolds: np.ndarray
    values: np.ndarray
    wall_gap: float
    section: SectionInfo
    extrapolation: ExtrapolationRange = ExtrapolationRange()

    def __post_init__(self):
        re = _validated_re_grid(self.reynolds)
        vals = _validated_values(np.reshape(self.values, (1, -1)), re, [self.floor_gap])[0]
        object.__setattr__(self, "reynolds", _readonly(re))
        object.__setattr__(self, "values", _readonly(vals))
        x = np.log(re)
        sr, si = CubicSpline(x, np.log(vals.real)), CubicSpline(x, np.log(vals.imag))
        object.__setattr__(self, "_splines", (sr, si))
        lo_slopes = (float(sr(x[0], 1)), float(si(x[0], 1)))
        hi_slopes = (float(sr(x[-1], 1)), float(si(x[-1], 1)))
        object.__setattr__(self, "_low", _fit_low_re(re[0], vals[0], *lo_slopes))
        object.__setattr__(self, "_high", _fit_high_re(re[-1], vals[-1], *hi_slopes))

    @property
    def low_re_asymptote(self) -> LowReAsymptote:
        """The Re -> 0 extrapolant (``c0`` = lim Gamma', ``d0`` = lim Gamma'' Re)."""
        return self._low

    @property
    def high_re_asymptote(self) -> HighReAsymptote | None:
        """The Re -> infinity extrapolant (``a`` = lim Gamma, ``b``: boundary-layer term)."""
        return self._high

    @property
    def reynolds_range(self) -> tuple[float, float]:
        """Allowed (smallest, largest) Re including the extrapolation range."""
        return self.extrapolation.bounds(self.reynolds[0], self.reynolds[-1])

    def gamma(self, reynolds) -> np.ndarray:
        """Gamma(Re), complex, same shape as ``reynolds`` (Sader's convention).

        Raises
        ------
        ValueError
            If an Re is not finite and > 0 or lies outside :attr:`reynolds_range`.
        """
        re, scalar = as_reynolds(reynolds)
        lo, hi = self.reynolds_range
        if re.min() < lo or re.max() > hi:
            bad = re[(re < lo) | (re > hi)].flat[0]
            raise ValueError(
                f"reynolds must lie in [{lo:.6g}, {hi:.6g}], the table's grid "
                f"[{self.reynolds[0]:.6g}, {self.reynolds[-1]:.6g}] extended by the "
                f"extrapolation safety range (factors {self.extrapolation.low_factor:g}, "
                f"{self.extrapolation.high_factor:g}); got reynolds={bad!r}"
            )
        out = np.empty(re.shape, dtype=complex)
        below, above = re < self.reynolds[0], re > self.reynolds[-1]
        inside = ~(below | above)
        if inside.any():
            x = np.log(re[inside])
            sr, si = self._splines
            out[inside] = np.exp(sr(x)) + 1j * np.exp(si(x))
        if below.any():
            out[below] = self._low(re[below])
        if above.any():
            if self._high is None:
                raise ValueError(
                    f"reynolds={re[above].flat[0]!r} is above the table's grid (max "
                    f"{self.reynolds[-1]:.6g}), whose top end is too far from the boundary-layer "
                    f"regime (Gamma' <= Gamma'') to extrapolate; build with a larger re_max"
                )
            out[above] = self._high(re[above])
        return out[0] if scalar else out

    def __repr__(self) -> str:
        return (
            f"GammaTableModel(floor_gap={self.floor_gap:.6g} m, wall_gap={self.wall_gap:.6g} m, "
            f"section={self.section.label()}, Re grid {self.reynolds[0]:.3g}.."
            f"{self.reynolds[-1]:.3g} x {self.reynolds.size})"
        )


# --------------------------------------------------------------------------------------------
# the table
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False, repr=False)
class GammaTable:
    """Gamma(Re) on a grid of Re and floor gaps, for one section and wall gap.

    Gamma depends only on Re and the geometry ratios (thickness/width, wall_gap/width,
    floor_gap/width), so a table is fluid-independent: the same table serves air and water.
    Build it with :meth:`build` (FEM solves, parallel, disk-cached), evaluate with
    :meth:`gamma` or get a hydrodynamic model for one gap with :meth:`at_floor_gap`; see the
    module docstring for interpolation and extrapolation.

    Parameters
    ----------
    reynolds : array_like
        Strictly increasing Re grid (>= 4 points).
    floor_gaps : array_like
        Strictly increasing floor gaps in m.
    values : array_like of complex, shape (len(floor_gaps), len(reynolds))
        Gamma; real and imaginary parts must be positive.
    wall_gap : float
        Wall gap in m.
    section : SectionInfo or section object
        The cross-section.
    discretisation : mapping, optional
        FEM discretisation keywords the values were computed with.
    model : str, optional
        Import path of the model factory that computed the values.
    hydrofem_version, created : str, optional
        Provenance; default: the running version and the current UTC time (ISO 8601).
    extrapolation : ExtrapolationRange, optional
        Allowed Re range beyond the grid.
    """

    reynolds: np.ndarray
    floor_gaps: np.ndarray
    values: np.ndarray
    wall_gap: float
    section: SectionInfo
    discretisation: dict = field(default_factory=dict)
    model: str = ""
    hydrofem_version: str = field(default_factory=hydrofem_version)
    created: str = field(default_factory=lambda: _now())
    solver_version: int = _cache.SOLVER_VERSION
    extrapolation: ExtrapolationRange = ExtrapolationRange()

    def __post_init__(self):
        re = _validated_re_grid(self.reynolds)
        gaps = _validated_floor_gaps(self.floor_gaps)
        vals = np.asarray(self.values, dtype=complex)
        if vals.shape != (gaps.size, re.size):
            raise ValueError(
                f"values must have shape (len(floor_gaps), len(reynolds)) = "
                f"({gaps.size}, {re.size}), got {vals.shape}"
            )
        vals = _validated_values(vals, re, gaps)
        object.__setattr__(self, "reynolds", _readonly(re))
        object.__setattr__(self, "floor_gaps", _readonly(gaps))
        object.__setattr__(self, "values", _readonly(vals))
        object.__setattr__(self, "wall_gap", require_positive("wall_gap", self.wall_gap, "m"))
        object.__setattr__(self, "section", SectionInfo.from_section(self.section))
        object.__setattr__(self, "discretisation", _json_roundtrip(dict(self.discretisation)))
        if not isinstance(self.extrapolation, ExtrapolationRange):
            raise ValueError(f"extrapolation must be an ExtrapolationRange, "
                             f"got {self.extrapolation!r}")

    # ---- construction ------------------------------------------------------------------
    @classmethod
    def build(cls, section, wall_gap, floor_gaps, reynolds, *, workers=None, cache=True,
              progress=True, model_factory=None, **discretisation) -> GammaTable:
        """Solve Gamma on the grid (in parallel), or load it from the disk cache.

        Parameters
        ----------
        section : hydrofem.fem.Rectangle, Circle or Polygon
            Beam cross-section (lengths in m).
        wall_gap : float
            Gap in m between the section and the side/top walls (> 0).
        floor_gaps : float or array_like
            Floor gap(s) in m (> 0, distinct); sorted ascending in the table.
        reynolds : array_like
            Re grid (> 0, distinct, >= 4 points), e.g. from :func:`reynolds_grid`.
        workers : int, optional
            Number of processes; default ``os.cpu_count()``, capped by the number of tasks.
            The work is split into (floor gap, chunk of Re) tasks so that every worker is busy
            even for one gap; each task assembles its geometry once. ``workers=1`` solves
            in-process without a pool.
        cache : bool, optional
            Read and write the disk cache (:mod:`hydrofem.tables.store`), one file per floor gap, so
            a sweep that adds a gap reuses the others. Unreadable cache files are rebuilt with
            a warning. Default True.
        progress : bool, optional
            Show a tqdm progress bar over the solves (default True).
        model_factory : callable, optional
            ``model_factory(section, box, **discretisation)`` returning an object with
            ``gamma(reynolds)``; default ``hydrofem.fem.FEMModel``. Must be picklable (a
            module-level function or class, or an instance of a module-level class) when
            ``workers > 1``. It is part of the cache key (by import path, plus ``repr`` for
            instances of classes defining ``__repr__``).
        **discretisation
            Passed verbatim to the model factory (e.g. ``order``, mesh sizes) and recorded.

        Returns
        -------
        GammaTable
        """
        plan = _BuildPlan.create(section, wall_gap, floor_gaps, reynolds, model_factory,
                                 discretisation)
        n_gaps = plan.floor_gaps.size
        rows: dict[int, np.ndarray] = {}
        if cache:
            for i in range(n_gaps):
                hit = _read_cached_gap(plan, i)
                if hit is not None:
                    rows[i] = hit
        missing = [i for i in range(n_gaps) if i not in rows]
        if missing:
            solved = _solve(plan, missing, workers=workers, progress=progress)
            for i in missing:
                row_table = plan.table([plan.floor_gaps[i]], solved[i][None, :])
                rows[i] = row_table.values[0]
                if cache:
                    _write_cached_gap(plan, i, row_table)
        return plan.table(plan.floor_gaps, np.stack([rows[i] for i in range(n_gaps)]))

    def with_extrapolation(self, low_factor: float = 1e-8, high_factor: float = 1e4) -> GammaTable:
        """Copy of the table with another :class:`ExtrapolationRange`."""
        return dataclasses.replace(self, extrapolation=ExtrapolationRange(low_factor, high_factor))

    # ---- evaluation ----------------------------------------------------------------------
    def at_floor_gap(self, floor_gap: float) -> GammaTableModel:
        """Hydrodynamic model (``gamma(reynolds)``) for one floor gap in m inside the table."""
        g = require_positive("floor_gap", floor_gap, "m")
        return GammaTableModel(
            floor_gap=g,
            reynolds=self.reynolds,
            values=self._nodal_values(g),
            wall_gap=self.wall_gap,
            section=self.section,
            extrapolation=self.extrapolation,
        )

    def gamma(self, reynolds, floor_gap) -> np.ndarray:
        """Gamma at Re ``reynolds`` and floor gap ``floor_gap`` (m), broadcast together.

        Returns
        -------
        numpy.ndarray of complex
            Shape of ``np.broadcast(reynolds, floor_gap)``; a complex scalar if both are scalars.
        """
        re = np.asarray(reynolds, dtype=float)
        gap = np.asarray(floor_gap, dtype=float)
        try:
            shape = np.broadcast_shapes(re.shape, gap.shape)
        except ValueError:
            raise ValueError(f"reynolds (shape {re.shape}) and floor_gap (shape {gap.shape}) "
                             f"do not broadcast") from None
        re_flat = np.broadcast_to(require_positive_array("reynolds", re).reshape(re.shape),
                                  shape).ravel()
        gap_flat = np.broadcast_to(require_positive_array("floor_gap", gap, "m").reshape(
            gap.shape), shape).ravel()
        unique_gaps = np.unique(gap_flat)
        models = [self.at_floor_gap(g) for g in unique_gaps]  # range checks before any work
        out = np.empty(re_flat.shape, dtype=complex)
        for g, model in zip(unique_gaps, models, strict=True):
            mask = gap_flat == g
            out[mask] = model.gamma(re_flat[mask])
        return out.reshape(shape)[()] if shape == () else out.reshape(shape)

    # ---- geometry ratios and metadata ---------------------------------------------------
    @property
    def wall_gap_over_width(self) -> float:
        """wall_gap / width (dimensionless)."""
        return self.wall_gap / self.section.width

    @property
    def floor_gap_over_width(self) -> np.ndarray:
        """floor_gaps / width (dimensionless)."""
        return self.floor_gaps / self.section.width

    @property
    def thickness_over_width(self) -> float:
        """Section height (thickness) / width (dimensionless)."""
        return self.section.thickness_over_width

    @property
    def metadata(self) -> dict:
        """Everything except the arrays, as a JSON-able dict (what :meth:`save` stores)."""
        return {
            "section": self.section.as_dict(),
            "wall_gap": self.wall_gap,
            "thickness_over_width": self.thickness_over_width,
            "wall_gap_over_width": self.wall_gap_over_width,
            "discretisation": self.discretisation,
            "model": self.model,
            "hydrofem_version": self.hydrofem_version,
            "created": self.created,
            "solver_version": self.solver_version,
            "extrapolation": dataclasses.asdict(self.extrapolation),
        }

    # ---- persistence ---------------------------------------------------------------------
    def save(self, path) -> Path:
        """Write the table to ``path``: netCDF (``.nc``, h5netcdf engine) or ``.npz``.

        All values are stored exactly (float64 real and imaginary parts); :meth:`load` returns
        a bit-identical table.
        """
        path = Path(path)
        fmt = _format_of(path)
        if fmt == "nc":
            _save_netcdf(self, path)
        else:
            _save_npz(self, path)
        return path

    @classmethod
    def load(cls, path) -> GammaTable:
        """Read a table written by :meth:`save` (format from the suffix, ``.nc`` or ``.npz``)."""
        path = Path(path)
        fmt = _format_of(path)
        arrays, meta = _load_netcdf(path) if fmt == "nc" else _load_npz(path)
        return cls._from_parts(arrays, meta)

    @classmethod
    def _from_parts(cls, arrays: Mapping, meta: Mapping) -> GammaTable:
        return cls(
            reynolds=arrays["reynolds"],
            floor_gaps=arrays["floor_gap"],
            values=arrays["gamma_real"] + 1j * arrays["gamma_imag"],
            wall_gap=float(meta["wall_gap"]),
            section=SectionInfo.from_dict(meta["section"]),
            discretisation=dict(meta["discretisation"]),
            model=str(meta["model"]),
            hydrofem_version=str(meta["hydrofem_version"]),
            created=str(meta["created"]),
            solver_version=int(meta["solver_version"]),
            extrapolation=ExtrapolationRange(**meta["extrapolation"]),
        )

    def __repr__(self) -> str:
        gaps = ", ".join(f"{g:.4g}" for g in self.floor_gaps)
        return (
            f"GammaTable({self.section.label()}, wall_gap={self.wall_gap:.6g} m, "
            f"floor_gaps=[{gaps}] m, Re {self.reynolds[0]:.3g}..{self.reynolds[-1]:.3g} "
            f"x {self.reynolds.size}, discretisation={self.discretisation})"
        )

    # ---- internals -----------------------------------------------------------------------
    def _nodal_values(self, g: float) -> np.ndarray:
        """Gamma at the Re grid nodes for floor gap ``g`` (m), interpolated in ln(gap)."""
        gaps = self.floor_gaps
        lo, hi = gaps[0], gaps[-1]
        if g < lo * (1 - _GAP_RTOL) or g > hi * (1 + _GAP_RTOL):
            raise ValueError(
                f"floor_gap={g!r} m lies outside the table's floor-gap range "
                f"[{lo:.6g}, {hi:.6g}] m; GammaTable does not extrapolate in floor gap - "
                f"build the table with a wider range of floor_gaps"
            )
        exact = np.flatnonzero(np.abs(gaps - g) <= _GAP_RTOL * g)
        if exact.size:
            return self.values[exact[0]]
        logs = _gap_interpolant(self)(math.log(g))
        return np.exp(logs[0]) + 1j * np.exp(logs[1])


# --------------------------------------------------------------------------------------------
# extrapolation fits (pure functions)
# --------------------------------------------------------------------------------------------
def _fit_low_re(re0: float, g0: complex, slope_real: float, slope_imag: float) -> LowReAsymptote:
    """Match Gamma' = c0 + c2 (Re/re0)^2 and Gamma'' Re = d0 + d2 (Re/re0)^2 at re0.

    ``slope_*`` are d ln Gamma' / d ln Re and d ln Gamma'' / d ln Re at re0. Value and slope
    matching gives c2 = Gamma' s'/2 and d2 = Gamma'' re0 (1 + s'')/2. Falls back to the
    leading order (c2 = d2 = 0, continuous only) if c0 or d0 would not be positive.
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
        stacklevel=3,
    )
    return LowReAsymptote(float(re0), float(gr), 0.0, float(gi), 0.0)


def _fit_high_re(re_e: float, g_e: complex, slope_real: float,
                 slope_imag: float) -> HighReAsymptote | None:
    """Match Gamma = a + b (1+i) v + c v^2, v = Re^-1/2, to value and log-slope at re_e.

    With u = re_e^-1/2, D = Gamma x slope (d Gamma / d ln Re) the 4 real equations give
    b = 2 (Gamma'' + D'') / u, Im c = -(Gamma'' + 2 D'') / u^2,
    Re c = -(D' + Gamma'' + D'') / u^2, a = Gamma' - Gamma'' + D' - D''.
    Falls back to a = Gamma' - Gamma'', b = Gamma'' / u, c = 0 if a or b is not positive;
    a, b > 0 guarantee Gamma', Gamma'' > 0 for all Re > re_e. Returns None (no
    extrapolation possible) if even then a <= 0, i.e. Gamma' <= Gamma'' at the edge.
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
        stacklevel=3,
    )
    if a <= 0:  # Gamma' <= Gamma'' at the edge: no sensible extrapolation; refused on use
        return None
    return HighReAsymptote(float(re_e), float(a), float(b), 0j)


# --------------------------------------------------------------------------------------------
# validation helpers (pure)
# --------------------------------------------------------------------------------------------
def _validated_re_grid(reynolds) -> np.ndarray:
    re = require_positive_array("reynolds", reynolds)
    if re.ndim != 1:
        raise ValueError(f"reynolds grid must be 1-D, got shape {re.shape}")
    if re.size < _MIN_RE_POINTS:
        raise ValueError(f"reynolds grid needs at least {_MIN_RE_POINTS} points, got {re.size}")
    if np.any(np.diff(re) <= 0):
        raise ValueError("reynolds grid must be strictly increasing (no duplicates)")
    return re


def _validated_floor_gaps(floor_gaps) -> np.ndarray:
    gaps = require_positive_array("floor_gaps", floor_gaps, "m")
    if gaps.ndim != 1:
        raise ValueError(f"floor_gaps must be a scalar or 1-D, got shape {gaps.shape}")
    if np.any(np.diff(gaps) <= 0):
        raise ValueError("floor_gaps must be strictly increasing (no duplicates)")
    return gaps


def _validated_values(values: np.ndarray, reynolds: np.ndarray, floor_gaps) -> np.ndarray:
    """Check Gamma is finite with positive real and imaginary parts (bounded box)."""
    vals = np.asarray(values, dtype=complex)
    if vals.shape[-1] != reynolds.size:
        raise ValueError(f"need one Gamma per Re grid point ({reynolds.size}), "
                         f"got {vals.shape[-1]}")
    for name, part, bad in (
        ("Gamma (not finite)", vals, ~np.isfinite(vals)),
        ("Gamma'", vals.real, ~(vals.real > 0)),
        ("Gamma''", vals.imag, ~(vals.imag > 0)),
    ):
        if bad.any():
            i, j = np.argwhere(bad)[0]
            raise ValueError(
                f"the solver returned a non-positive or non-finite {name} = {part[i, j]!r} at "
                f"reynolds={reynolds[j]:.6g}, floor_gap={floor_gaps[i]:.6g} m; in a bounded box "
                f"Gamma' and Gamma'' must both be > 0 - check the model / discretisation"
            )
    return vals


def _readonly(a: np.ndarray) -> np.ndarray:
    a = np.array(a, copy=True)
    a.setflags(write=False)
    return a


def _freeze(value):
    """Hashable, JSON-able form of a section parameter (floats, nested tuples)."""
    if isinstance(value, (list, tuple, np.ndarray)):
        return tuple(_freeze(v) for v in (value.tolist() if isinstance(value, np.ndarray)
                                          else value))
    if isinstance(value, (bool, str)) or value is None:
        return value
    if isinstance(value, (int, np.integer)):
        return int(value)
    return float(value)


def _section_extent(section, params, names) -> float:
    for name in names:
        v = getattr(section, name, None)
        if v is not None and not callable(v):
            return require_positive(f"section.{name}", v, "m")
    points = dict(params).get("points")
    if points is not None:
        p = np.asarray(points, dtype=float)
        axis = 0 if names[0] == "width" else 1
        return require_positive("section extent", np.ptp(p[:, axis]), "m")
    raise ValueError(f"cannot determine {names[0]} of section {section!r}")


def _json_roundtrip(d: dict) -> dict:
    """The dict as it will come back from a file (tuples -> lists), checked JSON-able."""
    try:
        return json.loads(canonical_json(d))
    except (TypeError, ValueError) as exc:
        raise ValueError(f"discretisation must be JSON-able (numbers, strings, lists): {exc}"
                         ) from None


def _now() -> str:
    return _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")


def _gap_interpolant(table: GammaTable):
    """Spline in ln(floor gap) of (ln Gamma', ln Gamma'') at every Re node (cached)."""
    spline = table.__dict__.get("_gap_spline")
    if spline is None:
        logs = np.stack([np.log(table.values.real), np.log(table.values.imag)], axis=1)
        k = min(3, table.floor_gaps.size - 1)
        spline = make_interp_spline(np.log(table.floor_gaps), logs, k=k, axis=0)
        object.__setattr__(table, "_gap_spline", spline)
    return spline


# --------------------------------------------------------------------------------------------
# building: plan, tasks, parallel solve
# --------------------------------------------------------------------------------------------
def _fem_model_factory(section, box, **discretisation):
    """Default model factory: ``hydrofem.fem.FEMModel(section, box, **discretisation)``."""
    from ..fem import FEMModel

    return FEMModel(section, box, **discretisation)


def _factory_identity(factory) -> str:
    """Stable import-path identity of a model factory (part of the cache key)."""
    if factory is None or factory is _fem_model_factory:
        return "hydrofem.fem.FEMModel"
    if inspect.isfunction(factory) or inspect.isclass(factory):
        return f"{factory.__module__}.{factory.__qualname__}"
    cls = type(factory)
    ident = f"{cls.__module__}.{cls.__qualname__}"
    if cls.__repr__ is not object.__repr__:
        ident += f":{factory!r}"
    return ident


def _make_box(wall_gap: float, floor_gap: float, required: bool):
    try:
        from ..fem import Box
    except ImportError as exc:
        if required:
            raise ImportError(f"GammaTable.build needs hydrofem.fem (FEMModel, Box) unless a "
                              f"model_factory is given: {exc}") from exc
        return BoxGeometry(wall_gap, floor_gap)
    return Box(wall_gap, floor_gap)


@dataclass(frozen=True, eq=False)
class _BuildPlan:
    """Validated inputs of :meth:`GammaTable.build`."""

    section: object
    info: SectionInfo
    wall_gap: float
    floor_gaps: np.ndarray
    reynolds: np.ndarray
    factory: Callable
    model: str
    discretisation: dict

    @classmethod
    def create(cls, section, wall_gap, floor_gaps, reynolds, model_factory, discretisation):
        wall = require_positive("wall_gap", wall_gap, "m")
        gaps = require_positive_array("floor_gaps", floor_gaps, "m").ravel()
        re = require_positive_array("reynolds", reynolds).ravel()
        if np.unique(gaps).size != gaps.size:
            raise ValueError(f"floor_gaps must be distinct, got {gaps.tolist()}")
        if np.unique(re).size != re.size:
            raise ValueError("reynolds must be distinct")
        if model_factory is not None and not callable(model_factory):
            raise ValueError(f"model_factory must be callable, got {model_factory!r}")
        re = _validated_re_grid(np.sort(re))
        return cls(
            section=section,
            info=SectionInfo.from_section(section),
            wall_gap=wall,
            floor_gaps=np.sort(gaps),
            reynolds=re,
            factory=model_factory or _fem_model_factory,
            model=_factory_identity(model_factory),
            discretisation=dict(discretisation),
        )

    def box(self, i: int):
        return _make_box(self.wall_gap, float(self.floor_gaps[i]),
                         required=self.factory is _fem_model_factory)

    def table(self, floor_gaps, values) -> GammaTable:
        return GammaTable(
            reynolds=self.reynolds, floor_gaps=np.asarray(floor_gaps, dtype=float),
            values=values, wall_gap=self.wall_gap, section=self.info,
            discretisation=self.discretisation, model=self.model,
        )

    def cache_payload(self, i: int) -> dict:
        """Everything Gamma at floor gap ``i`` depends on."""
        return {
            "schema": "hydrofem.GammaTable/gap",
            "solver_version": _cache.SOLVER_VERSION,
            "hydrofem_version": hydrofem_version(),
            "model": self.model,
            "section": self.info.as_dict(),
            "wall_gap": self.wall_gap,
            "floor_gap": float(self.floor_gaps[i]),
            "reynolds": self.reynolds,
            "discretisation": self.discretisation,
        }

    def cache_path(self, i: int) -> Path:
        key = _cache.cache_key(self.cache_payload(i))
        fn = _cache.format_number
        parts = [
            "gamma",
            self.info.label(),
            f"wall{_cache.format_length(self.wall_gap)}",
            f"floor{_cache.format_length(float(self.floor_gaps[i]))}",
            f"re{fn(self.reynolds[0])}-{fn(self.reynolds[-1])}x{self.reynolds.size}",
            _discretisation_label(self.discretisation),
        ]
        return _cache.cache_dir() / _cache.cache_filename(parts, key, ".nc")


def _discretisation_label(disc: Mapping) -> str:
    """E.g. ``{"order": 3, "far_h": 0.5}`` -> ``"p3_far_h0.5"`` (for file names)."""
    items = sorted(disc.items(), key=lambda kv: (kv[0] != "order", kv[0]))
    out = []
    for k, v in items:
        name = "p" if k == "order" else k
        val = _cache.format_number(float(v)) if isinstance(v, (int, float)) and not \
            isinstance(v, bool) else str(v)
        out.append(f"{name}{val}")
    return "_".join(out)


def _read_cached_gap(plan: _BuildPlan, i: int) -> np.ndarray | None:
    """Gamma row of gap ``i`` from the cache, or None on a miss (warning if unreadable)."""
    try:
        path = plan.cache_path(i)
    except OSError as exc:
        warnings.warn(f"hydrofem cache directory unusable ({exc}); not caching", stacklevel=3)
        return None
    if not path.exists():
        return None
    try:
        table = GammaTable.load(path)
        expected = plan.cache_payload(i)
        found = {**expected, "hydrofem_version": table.hydrofem_version,
                 "model": table.model, "section": table.section.as_dict(),
                 "wall_gap": table.wall_gap, "floor_gap": float(table.floor_gaps[0]),
                 "reynolds": table.reynolds, "discretisation": table.discretisation,
                 "solver_version": table.solver_version}
        if table.floor_gaps.size != 1 or canonical_json(found) != \
                canonical_json(expected):
            raise ValueError("contents do not match the cache key")
        return np.array(table.values[0])
    except Exception as exc:  # noqa: BLE001 - any unreadable cache file is rebuilt
        warnings.warn(f"ignoring unreadable hydrofem cache file {path} "
                      f"({type(exc).__name__}: {exc}); rebuilding it", stacklevel=3)
        return None


def _write_cached_gap(plan: _BuildPlan, i: int, table: GammaTable) -> None:
    try:
        atomic_write(plan.cache_path(i), table.save)
    except OSError as exc:
        warnings.warn(f"could not write the hydrofem cache ({exc}); continuing without",
                      stacklevel=3)


@dataclass(frozen=True)
class _Task:
    """Solve Gamma for one floor gap at a chunk of Re (one model assembly)."""

    gap_index: int
    re_indices: np.ndarray
    reynolds: np.ndarray
    factory: Callable
    section: object
    box: object
    discretisation: dict


def _run_task(task: _Task, report: Callable[[int], None]):
    """Solve one chunk; return (gap index, Re indices, Gamma, [(category, message), ...]).

    Warnings are recorded, not shown, so that :func:`_solve` can report them once per table
    (they would otherwise be lost in worker processes, or repeated for every model).
    """
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        model = task.factory(task.section, task.box, **task.discretisation)
        out = np.empty(task.reynolds.size, dtype=complex)
        for j, re in enumerate(task.reynolds):
            g = np.asarray(model.gamma(np.array([re])), dtype=complex).ravel()
            if g.size != 1:
                raise ValueError(f"model.gamma returned {g.size} values for one Reynolds number")
            out[j] = g[0]
            report(1)
    return task.gap_index, task.re_indices, out, [(w.category, str(w.message)) for w in caught]


def _warn_once_per_table(recorded: list, label: str) -> None:
    """One warning per category for the whole table build, counting the repeats."""
    by_category: dict = {}
    for category, message in recorded:
        by_category.setdefault(category, []).append(message)
    for category, messages in by_category.items():
        more = len(messages) - 1
        suffix = f" [table {label}: {more} similar warning(s) not shown]" if more else ""
        warnings.warn(messages[0] + suffix, category, stacklevel=4)


_PROGRESS_QUEUE = None


def _init_worker(progress_queue) -> None:
    global _PROGRESS_QUEUE
    _PROGRESS_QUEUE = progress_queue


def _report_to_queue(n: int) -> None:
    if _PROGRESS_QUEUE is not None:
        _PROGRESS_QUEUE.put(n)


def _run_task_in_worker(task: _Task):
    return _run_task(task, _report_to_queue)


def _chunks_per_gap(n_gaps: int, workers: int, n_re: int) -> int:
    """Smallest number of Re chunks per gap minimising the makespan ceil(g c / w) / c."""
    best, best_cost = 1, math.inf
    for c in range(1, min(workers, n_re) + 1):
        cost = math.ceil(n_gaps * c / workers) / c
        if cost < best_cost - 1e-12:
            best, best_cost = c, cost
    return best


def _make_tasks(plan: _BuildPlan, gap_indices: list[int], workers: int) -> list[_Task]:
    n_re = plan.reynolds.size
    chunks = _chunks_per_gap(len(gap_indices), workers, n_re)
    tasks = []
    for i in gap_indices:
        box = plan.box(i)
        for idx in np.array_split(np.arange(n_re), chunks):
            tasks.append(_Task(i, idx, plan.reynolds[idx], plan.factory, plan.section, box,
                               plan.discretisation))
    return tasks


def _solve(plan: _BuildPlan, gap_indices: list[int], *, workers, progress) -> dict:
    """Gamma rows {gap index: complex array over the Re grid} for the requested gaps."""
    from tqdm.auto import tqdm

    n_solves = len(gap_indices) * plan.reynolds.size
    if workers is None:
        workers = os.cpu_count() or 1
    workers = require_count("workers", workers)
    workers = min(workers, n_solves)
    tasks = _make_tasks(plan, gap_indices, workers)
    workers = min(workers, len(tasks))
    rows = {i: np.empty(plan.reynolds.size, dtype=complex) for i in gap_indices}
    with tqdm(total=n_solves, disable=not progress, unit="solve",
              desc=f"Gamma {plan.info.label()}") as bar:
        if workers == 1:
            results = (_run_task(t, bar.update) for t in tasks)
        else:
            results = _run_pool(tasks, workers, bar)
        recorded = []
        for i, idx, vals, caught in results:
            rows[i][idx] = vals
            recorded.extend(caught)
        bar.update(bar.total - bar.n)
    _warn_once_per_table(recorded, plan.info.label())
    return rows


def pool_context():
    """Multiprocessing context for the solver pools.

    ``fork`` on Linux as long as NGSolve has not been imported in this process: the workers
    start in milliseconds and user scripts need no ``if __name__ == "__main__":`` guard. Once
    NGSolve is loaded the parent may hold its (OpenMP/TaskManager) threads, and forking a
    multi-threaded process can deadlock, so ``spawn`` is used then (and on other platforms).
    """
    if sys.platform.startswith("linux") and "ngsolve" not in sys.modules:
        return multiprocessing.get_context("fork")
    return multiprocessing.get_context("spawn")


def _run_pool(tasks: list[_Task], workers: int, bar) -> list:
    """Run tasks in a process pool (see :func:`pool_context`), forwarding progress to ``bar``."""
    ctx = pool_context()
    progress_queue = ctx.Queue()
    results = []
    with ProcessPoolExecutor(workers, mp_context=ctx, initializer=_init_worker,
                             initargs=(progress_queue,)) as pool:
        pending = {pool.submit(_run_task_in_worker, t) for t in tasks}
        try:
            while pending:
                done, pending = wait(pending, timeout=0.1, return_when=FIRST_COMPLETED)
                _drain(progress_queue, bar)
                results.extend(f.result() for f in done)
        except BaseException:
            for f in pending:
                f.cancel()
            raise
    _drain(progress_queue, bar)
    progress_queue.close()
    return results


def _drain(progress_queue, bar) -> None:
    while True:
        try:
            n = progress_queue.get_nowait()
        except (_queue.Empty, OSError, ValueError):
            return
        bar.update(min(n, bar.total - bar.n))


# --------------------------------------------------------------------------------------------
# file formats
# --------------------------------------------------------------------------------------------
def _format_of(path: Path) -> str:
    suffix = path.suffix.lower()
    if suffix == ".nc":
        return "nc"
    if suffix == ".npz":
        return "npz"
    raise ValueError(f"path must end in .nc (netCDF) or .npz, got {str(path)!r}")


_DESCRIPTION = (
    "Sader's hydrodynamic function Gamma(Re) = Gamma' + i Gamma'' (e^{-i omega t}, "
    "Re = rho omega b^2 / (4 mu), Gamma'' > 0 damping) of a beam cross-section in a "
    "rectangular box; depends only on Re and the geometry ratios, i.e. fluid-independent."
)


def _save_netcdf(table: GammaTable, path: Path) -> None:
    import xarray as xr

    meta = table.metadata
    attrs = {
        "title": "hydrofem Gamma table",
        "description": _DESCRIPTION,
        "metadata_json": canonical_json(meta),
        "section_type": table.section.kind,
        "section_width_m": table.section.width,
        "section_height_m": table.section.height,
        "section_params_json": canonical_json(dict(table.section.params)),
        "wall_gap_m": table.wall_gap,
        "thickness_over_width": table.thickness_over_width,
        "wall_gap_over_width": table.wall_gap_over_width,
        "discretisation_json": canonical_json(table.discretisation),
        "model": table.model,
        "hydrofem_version": table.hydrofem_version,
        "created": table.created,
        "solver_version": table.solver_version,
    }
    dims = ("floor_gap", "reynolds")
    ds = xr.Dataset(
        data_vars={
            "gamma_real": (dims, table.values.real, {"long_name": "Gamma' (added mass)"}),
            "gamma_imag": (dims, table.values.imag, {"long_name": "Gamma'' (damping)"}),
        },
        coords={
            "reynolds": ("reynolds", table.reynolds,
                         {"long_name": "frequency Reynolds number rho omega b^2 / (4 mu)"}),
            "floor_gap": ("floor_gap", table.floor_gaps, {"units": "m"}),
            "floor_gap_over_width": ("floor_gap", table.floor_gap_over_width,
                                     {"units": "1"}),
        },
        attrs=attrs,
    )
    ds.to_netcdf(path, engine=netcdf_engine())


def _load_netcdf(path: Path) -> tuple[dict, dict]:
    import xarray as xr

    with xr.open_dataset(path, engine=netcdf_engine()) as ds:
        arrays = {name: np.array(ds[name].values, dtype=float)
                  for name in ("reynolds", "floor_gap", "gamma_real", "gamma_imag")}
        meta = json.loads(ds.attrs["metadata_json"])
    return arrays, meta


def _save_npz(table: GammaTable, path: Path) -> None:
    with open(path, "wb") as fh:  # a file object: np.savez must not append ".npz"
        np.savez(
            fh,
            reynolds=table.reynolds,
            floor_gap=table.floor_gaps,
            gamma_real=table.values.real,
            gamma_imag=table.values.imag,
            metadata_json=np.array(canonical_json(table.metadata)),
            description=np.array(_DESCRIPTION),
        )


def _load_npz(path: Path) -> tuple[dict, dict]:
    with np.load(path, allow_pickle=False) as data:
        arrays = {name: np.array(data[name], dtype=float)
                  for name in ("reynolds", "floor_gap", "gamma_real", "gamma_imag")}
        meta = json.loads(str(data["metadata_json"]))
    return arrays, meta
