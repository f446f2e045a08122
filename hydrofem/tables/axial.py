"""Gamma tables over (floor gap, axial wavenumber kappa, Re): the axial-flow counterpart of
:class:`~hydrofem.tables.GammaTable`.

:class:`AxialGammaTable` holds Gamma(Re, kappa) of one section and wall gap at every floor gap,
``values[gap, kappa, Re]``, solved with the 2.5D FEM (``model.gamma(re, axial_wavenumber)``, or
one ``model.gamma_table(re, kappas)`` call per floor gap when the model has it: a reduced model
serves all kappa at once). :meth:`AxialGammaTable.at_floor_gap` gives an
:class:`AxialGammaTableModel`, a hydrodynamic model with ``axial_flow = True``.

Interpolation
-------------
In Re, at every kappa node, exactly as the 2D table (:class:`GammaTableModel`: cubic splines
of ln Gamma', ln Gamma'' against ln Re, physical asymptotes outside the grid); in floor gap,
node by node in ln(gap), as the 2D table. In kappa, Gamma is even (the section problem is
symmetric under x -> -x), so it is a smooth function of kappa^2; we interpolate ln Gamma' and
ln Gamma'' with a not-a-knot quintic spline in the mapped variable

    u = ln(1 + (kappa / KAPPA_SCALE)^2),                                             (A1)

which is ~ (kappa/KAPPA_SCALE)^2 near 0 (even, so no spurious kink at kappa = 0) and
~ 2 ln kappa for large kappa, where Gamma varies like a power of kappa (the viscous term
grows like kappa^2). The nodes (:func:`hydrofem.tables.grid.axial_wavenumber_grid`) are
uniform in u. The interpolation is linear in the nodal logarithms, so a query at many
(Re, kappa) costs one spline evaluation per kappa node plus one small matrix product.
kappa outside the tabulated range is a ``ValueError`` naming ``axial_wavenumber`` (never a
2D fallback).

Cache: one file per floor gap, holding every kappa node, keyed (SHA-256) by everything the
values depend on: the 2D key (:func:`hydrofem.tables.store.gap_payload`) plus the kappa nodes
and its own schema name, so 2D cache keys and names are unchanged.
"""

from __future__ import annotations

import inspect
import json
from dataclasses import dataclass

import numpy as np
from scipy.interpolate import CubicSpline, make_interp_spline

from ..hydrodynamics.base import as_axial_wavenumber
from ..utils import parallel
from ..utils.io import NETCDF_ENGINE, canonical_json, load_dataset
from ..utils.validation import require_positive, require_positive_array
from . import build, store
from .asymptotes import ExtrapolationRange
from .grid import KAPPA_SCALE, check_axial_wavenumbers
from .store import SectionInfo
from .table import GammaTable, GammaTableModel

__all__ = ["AxialGammaTable", "AxialGammaTableModel", "kappa_map"]

_KAPPA_RTOL = 1e-12
#: Degree of the spline in u (quintic: measured 10-40x more accurate than cubic on the
#: 2.5D FEM data of hydrofem.tables.grid.axial_wavenumber_grid, see there).
_KAPPA_DEGREE = 5


def kappa_map(kappa) -> np.ndarray:
    """The interpolation variable u = ln(1 + (kappa / KAPPA_SCALE)^2) of eq. (A1)."""
    return np.log1p((np.asarray(kappa, dtype=float) / KAPPA_SCALE) ** 2)


def _kappa_weights(nodes: np.ndarray, kappa: np.ndarray) -> np.ndarray:
    """Weights W (len(kappa), len(nodes)) of the spline in u: f(kappa) = W @ f(nodes)."""
    u = kappa_map(nodes)
    if nodes.size == 1:
        return np.ones((kappa.size, 1))
    k = min(_KAPPA_DEGREE, nodes.size - 1)
    basis = make_interp_spline(u, np.eye(nodes.size), k=k, axis=0)
    return np.asarray(basis(kappa_map(kappa)))


def _as_axial_arguments(reynolds, axial_wavenumber):
    """Validated Re and kappa arrays (not broadcast: an outer product stays cheap) and the
    broadcast shape; ValueError naming the parameter."""
    re = np.asarray(require_positive_array("reynolds", reynolds)).reshape(np.shape(reynolds))
    kappa = as_axial_wavenumber(axial_wavenumber)
    try:
        shape = np.broadcast_shapes(re.shape, kappa.shape)
    except ValueError:
        raise ValueError(f"reynolds (shape {re.shape}) and axial_wavenumber (shape "
                         f"{kappa.shape}) do not broadcast") from None
    return re, kappa, shape


# --------------------------------------------------------------------------------------------
# one floor gap: the hydrodynamic model
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False, repr=False)
class AxialGammaTableModel:
    """Interpolated Gamma(Re, kappa) of one geometry (one floor gap); ``axial_flow = True``.

    Parameters
    ----------
    floor_gap, wall_gap : float
        Gaps in m.
    reynolds : array_like
        Strictly increasing Re grid (>= 4 points).
    axial_wavenumbers : array_like
        Strictly increasing kappa = k b nodes (>= 0, dimensionless).
    values : array_like of complex, shape (len(axial_wavenumbers), len(reynolds))
        Gamma at the nodes (Gamma', Gamma'' > 0).
    section : SectionInfo
    extrapolation : ExtrapolationRange, optional
        Allowed Re range beyond the grid (as the 2D table; not in kappa).
    """

    floor_gap: float
    reynolds: np.ndarray
    axial_wavenumbers: np.ndarray
    values: np.ndarray
    wall_gap: float
    section: SectionInfo
    extrapolation: ExtrapolationRange = ExtrapolationRange()
    #: the model contract's capability (hydrofem.hydrodynamics.base)
    axial_flow = True

    def __post_init__(self):
        kappas = check_axial_wavenumbers(self.axial_wavenumbers)
        vals = np.asarray(self.values, dtype=complex)
        if vals.shape != (kappas.size, np.size(self.reynolds)):
            raise ValueError(f"values must have shape (len(axial_wavenumbers), len(reynolds)) "
                             f"= ({kappas.size}, {np.size(self.reynolds)}), got {vals.shape}")
        slices = tuple(GammaTableModel(self.floor_gap, self.reynolds, v, self.wall_gap,
                                       self.section, self.extrapolation) for v in vals)
        object.__setattr__(self, "axial_wavenumbers", kappas)
        object.__setattr__(self, "reynolds", slices[0].reynolds)
        object.__setattr__(self, "values", slices[0].values[None, :] if kappas.size == 1 else
                           np.array([s.values for s in slices]))
        object.__setattr__(self, "_slices", slices)

    @property
    def width(self) -> float:
        """Width b in m that defines Re and kappa = k b."""
        return self.section.width

    @property
    def reynolds_range(self) -> tuple[float, float]:
        """Allowed (smallest, largest) Re, as the 2D table."""
        return self._slices[0].reynolds_range

    @property
    def axial_wavenumber_range(self) -> tuple[float, float]:
        """Tabulated (smallest, largest) kappa."""
        return float(self.axial_wavenumbers[0]), float(self.axial_wavenumbers[-1])

    def at_wavenumber(self, kappa: float) -> GammaTableModel:
        """The 2D model (``gamma(reynolds)``) of a tabulated kappa node (e.g. 0)."""
        hit = np.flatnonzero(np.isclose(self.axial_wavenumbers, kappa, rtol=_KAPPA_RTOL,
                                        atol=0.0))
        if hit.size == 0:
            raise ValueError(f"axial_wavenumber={kappa!r} is not a node of the table "
                             f"({self.axial_wavenumbers.tolist()})")
        return self._slices[int(hit[0])]

    def gamma(self, reynolds, axial_wavenumber=0.0):
        """Gamma(Re, kappa), complex, of the broadcast shape of the two arguments.

        Raises
        ------
        ValueError
            Re outside :attr:`reynolds_range` (naming ``reynolds``), kappa outside
            :attr:`axial_wavenumber_range` (naming ``axial_wavenumber`` and the range).
        """
        re, kappa, shape = _as_axial_arguments(reynolds, axial_wavenumber)
        lo, hi = self.axial_wavenumber_range
        out_of_range = (kappa < lo * (1 - _KAPPA_RTOL)) | (kappa > hi * (1 + _KAPPA_RTOL))
        if out_of_range.any():
            raise ValueError(f"axial_wavenumber must lie in the table's range [{lo:.6g}, "
                             f"{hi:.6g}] (kappa = k b); got {kappa[out_of_range].flat[0]!r} - "
                             f"build the table with a larger kappa_max (more harmonics)")
        size = int(np.prod(shape))
        ur, ir = np.unique(re.ravel(), return_inverse=True)
        uk, ik = np.unique(kappa.ravel(), return_inverse=True)
        logs = self._node_logs(ur)                                   # (2, n_nodes, n_re)
        w = self._weights(uk)                                        # (n_kappa, n_nodes)
        if ur.size * uk.size <= 4 * size:  # an outer product (the modal sums): on the grid
            grid = np.exp(np.einsum("qn,pnr->pqr", w, logs, optimize=True))
            if (re.shape == (ur.size, 1) and kappa.shape in ((uk.size,), (1, uk.size))
                    and np.array_equal(ur, re[:, 0]) and np.array_equal(uk, kappa.ravel())):
                return (grid[0] + 1j * grid[1]).T  # sorted Re[:, None] x kappa[None, :]
            i_re = np.broadcast_to(ir.reshape(re.shape), shape)
            i_k = np.broadcast_to(ik.reshape(kappa.shape), shape)
            out = grid[0, i_k, i_re] + 1j * grid[1, i_k, i_re]
        else:
            i_re = np.broadcast_to(ir.reshape(re.shape), shape).ravel()
            i_k = np.broadcast_to(ik.reshape(kappa.shape), shape).ravel()
            parts = np.exp(np.einsum("in,pni->pi", w[i_k], logs[:, :, i_re], optimize=True))
            out = (parts[0] + 1j * parts[1]).reshape(shape)
        return out[()] if shape == () else out

    def _weights(self, kappa: np.ndarray) -> np.ndarray:
        """Spline weights of the kappa nodes at ``kappa`` (cached per query set)."""
        memo = self.__dict__.setdefault("_weight_memo", {})
        key = kappa.tobytes()
        if key not in memo:
            if len(memo) > 64:
                memo.clear()
            memo[key] = _kappa_weights(self.axial_wavenumbers, kappa)
        return memo[key]

    def _node_logs(self, re: np.ndarray) -> np.ndarray:
        """(ln Gamma', ln Gamma'') at every kappa node and Re, shape (2, n_nodes, len(re)).

        Inside the Re grid one stacked cubic spline in ln Re (the same not-a-knot splines as
        every node's :class:`GammaTableModel`, evaluated at once); outside it, each node's own
        asymptotes."""
        out = np.empty((2, len(self._slices), re.size))
        grid = self.reynolds
        inside = (re >= grid[0]) & (re <= grid[-1])
        if inside.any():
            out[:, :, inside] = np.moveaxis(self._stacked_spline()(np.log(re[inside])), 0, -1)
        if not inside.all():
            g = np.array([s.gamma(re[~inside]) for s in self._slices])
            out[0][:, ~inside], out[1][:, ~inside] = np.log(g.real), np.log(g.imag)
        return out

    def _stacked_spline(self):
        spline = self.__dict__.get("_spline")
        if spline is None:
            logs = np.stack([np.log(self.values.real), np.log(self.values.imag)])  # (2, n, re)
            spline = CubicSpline(np.log(self.reynolds), np.moveaxis(logs, -1, 0), axis=0)
            object.__setattr__(self, "_spline", spline)
        return spline

    def __repr__(self) -> str:
        lo, hi = self.axial_wavenumber_range
        return (f"AxialGammaTableModel(floor_gap={self.floor_gap:.6g} m, wall_gap="
                f"{self.wall_gap:.6g} m, section={self.section.label()}, Re "
                f"{self.reynolds[0]:.3g}..{self.reynolds[-1]:.3g} x {self.reynolds.size}, "
                f"kappa {lo:.3g}..{hi:.3g} x {self.axial_wavenumbers.size})")


# --------------------------------------------------------------------------------------------
# the table
# --------------------------------------------------------------------------------------------
#: What every kappa node's 2D table shares (read from the first one).
_SHARED = ("reynolds", "floor_gaps", "wall_gap", "section", "discretisation", "model",
           "hydrofem_version", "created", "solver_version", "extrapolation")


class AxialGammaTable:
    """Gamma on a grid of floor gaps, kappa and Re, ``values[gap, kappa, Re]``.

    Parameters
    ----------
    axial_wavenumbers : array_like
        kappa nodes (strictly increasing, >= 0, dimensionless).
    values : array_like of complex, shape (len(floor_gaps), len(axial_wavenumbers),
        len(reynolds))
    **table
        The other parameters of :class:`GammaTable` (``reynolds``, ``floor_gaps``,
        ``wall_gap``, ``section``, ``discretisation``, ``model``, provenance): one 2D
        ``GammaTable`` per kappa node (:attr:`slices`) holds and checks them.

    Build it with :meth:`AxialGammaTable.build` (the arguments of
    :meth:`hydrofem.tables.GammaTable.build` plus the kappa nodes).
    """

    def __init__(self, axial_wavenumbers, values, **table):
        kappas = check_axial_wavenumbers(axial_wavenumbers)
        vals = np.asarray(values, dtype=complex)
        if vals.ndim != 3 or vals.shape[1] != kappas.size:
            raise ValueError(f"values must have shape (len(floor_gaps), len(axial_wavenumbers) "
                             f"= {kappas.size}, len(reynolds)), got {vals.shape}")
        table.setdefault("created", GammaTable(values=vals[:, 0], **table).created)
        self.axial_wavenumbers = kappas
        self.slices = tuple(GammaTable(values=vals[:, k], **table) for k in range(kappas.size))
        self.values = np.stack([t.values for t in self.slices], axis=1)
        self.values.setflags(write=False)

    def __getattr__(self, name):
        if name in _SHARED:
            return getattr(self.__dict__["slices"][0], name)
        raise AttributeError(name)

    def at_floor_gap(self, floor_gap: float) -> AxialGammaTableModel:
        """Hydrodynamic model with ``axial_flow`` for one floor gap in m inside the table."""
        g = require_positive("floor_gap", floor_gap, "m")
        return AxialGammaTableModel(g, self.reynolds, self.axial_wavenumbers,
                                    np.array([s.nodal_values(g) for s in self.slices]),
                                    self.wall_gap, self.section, self.extrapolation)

    def at_wavenumber(self, kappa: float) -> GammaTable:
        """The 2D :class:`GammaTable` of one tabulated kappa node (e.g. 0)."""
        hit = np.flatnonzero(np.isclose(self.axial_wavenumbers, kappa, rtol=_KAPPA_RTOL,
                                        atol=0.0))
        if hit.size == 0:
            raise ValueError(f"axial_wavenumber={kappa!r} is not a node of the table")
        return self.slices[int(hit[0])]

    @property
    def metadata(self) -> dict:
        """Everything except the arrays (JSON-able)."""
        return self.slices[0].metadata

    def save(self, path):
        """Write the table (netCDF ``.nc`` or ``.npz``); :meth:`load` reads it back exactly."""
        return _save(self, path)

    @classmethod
    def build(cls, section, wall_gap, floor_gaps, reynolds, axial_wavenumbers, *, workers=None,
              backend=None, cache=True, progress=True, model_factory=None,
              **discretisation) -> AxialGammaTable:
        """Gamma(Re, kappa) on the grid (in parallel), or from the disk cache.

        As :meth:`hydrofem.tables.GammaTable.build`, plus ``axial_wavenumbers``: the kappa = k b
        nodes (>= 0, increasing; :func:`~hydrofem.tables.grid.axial_wavenumber_grid`). The
        model factory's models must have ``axial_flow`` (ValueError naming
        ``axial_wavenumber`` otherwise); with ``gamma_table`` (the FEM's reduced model) one
        call per task, else one ``gamma(re, kappa)`` per point. One cache file per floor gap.
        """
        result = cls.build_gaps(section, wall_gap, floor_gaps, reynolds, axial_wavenumbers,
                                workers=workers, backend=backend, cache=cache,
                                progress=progress, model_factory=model_factory,
                                discretisation=discretisation)
        return build.table_or_raise(result, section)

    @classmethod
    def build_gaps(cls, section, wall_gap, floor_gaps, reynolds, axial_wavenumbers, *,
                   workers=None, backend=None, cache=True, progress=True, model_factory=None,
                   discretisation=None) -> build.BuildResult:
        """As :meth:`build`, but failed floor gaps are recorded instead of raised."""
        return build_axial_gaps(section, wall_gap, floor_gaps, reynolds, axial_wavenumbers,
                                backend=backend, workers=workers, cache=cache,
                                progress=progress, model_factory=model_factory,
                                discretisation=discretisation)

    @classmethod
    def load(cls, path) -> AxialGammaTable:
        """Read a table written by :meth:`save`."""
        arrays, meta = _load(path)
        return cls(reynolds=arrays["reynolds"], axial_wavenumbers=arrays["axial_wavenumber"],
                   floor_gaps=arrays["floor_gap"],
                   values=arrays["gamma_real"] + 1j * arrays["gamma_imag"],
                   wall_gap=float(meta["wall_gap"]), section=SectionInfo.from_dict(
                       meta["section"]), discretisation=dict(meta["discretisation"]),
                   model=str(meta["model"]), hydrofem_version=str(meta["hydrofem_version"]),
                   created=str(meta["created"]), solver_version=int(meta["solver_version"]),
                   extrapolation=ExtrapolationRange(**meta["extrapolation"]))

    def __repr__(self) -> str:
        gaps = ", ".join(f"{g:.4g}" for g in self.floor_gaps)
        return (f"AxialGammaTable({self.section.label()}, wall_gap={self.wall_gap:.6g} m, "
                f"floor_gaps=[{gaps}] m, kappa {self.axial_wavenumbers[0]:.3g}.."
                f"{self.axial_wavenumbers[-1]:.3g} x {self.axial_wavenumbers.size}, Re "
                f"{self.reynolds[0]:.3g}..{self.reynolds[-1]:.3g} x {self.reynolds.size})")


_ARRAYS = ("reynolds", "axial_wavenumber", "floor_gap", "gamma_real", "gamma_imag")


def _save(table: AxialGammaTable, path):
    from pathlib import Path

    path = Path(path)
    meta = canonical_json(table.metadata)
    arrays = {"reynolds": table.reynolds, "axial_wavenumber": table.axial_wavenumbers,
              "floor_gap": table.floor_gaps, "gamma_real": table.values.real,
              "gamma_imag": table.values.imag}
    if store.format_of(path) == "npz":
        with open(path, "wb") as fh:
            np.savez(fh, metadata_json=np.array(meta), **arrays)
        return path
    import xarray as xr

    dims = ("floor_gap", "axial_wavenumber", "reynolds")
    ds = xr.Dataset({"gamma_real": (dims, arrays["gamma_real"]),
                     "gamma_imag": (dims, arrays["gamma_imag"])},
                    coords={d: (d, arrays[d]) for d in dims},
                    attrs={"title": "hydrofem Gamma table with axial flow",
                           "description": "Gamma(Re, kappa = k b) of a 2.5D cross-section "
                                          "solve (Sader's convention)", "metadata_json": meta})
    ds.to_netcdf(path, engine=NETCDF_ENGINE)
    return path


def _load(path):
    from pathlib import Path

    path = Path(path)
    if store.format_of(path) == "npz":
        with np.load(path, allow_pickle=False) as data:
            return ({n: np.array(data[n], dtype=float) for n in _ARRAYS},
                    json.loads(str(data["metadata_json"])))
    ds = load_dataset(path)
    return ({n: np.array(ds[n].values, dtype=float) for n in _ARRAYS},
            json.loads(ds.attrs["metadata_json"]))


# --------------------------------------------------------------------------------------------
# building and caching
# --------------------------------------------------------------------------------------------
#: Greedy tolerance of the FEM's reduced model (:mod:`hydrofem.fem.reduced`) for axial tables:
#: 1e-6 on Gamma' and Gamma'' separately, below the interpolation error in kappa (<= 5e-5 at
#: the default node spacing) and the P4 discretisation error (~1e-5). The 2D default, 1e-8,
#: stalled at the round-off floor (estimate 1.3e-7 after 60 snapshots) at one kappa node of
#: the paper's section in the water box, and costs more snapshots everywhere.
AXIAL_TABLE_TOL = 1e-6


def axial_tabulation(factory) -> str:
    """How a factory's axial values are computed (part of the cache key): the FEM's joint
    reduced model (:mod:`hydrofem.fem.reduced_joint`, with its tolerance) or one solve per
    point; and how the kappa = 0 row is (:func:`hydrofem.tables.build.tabulation`)."""
    from ..fem.reduced import MOMENTS
    from ..fem.reduced_joint import JointReducedModel

    two_d = f"kappa = 0: the 2D table ({build.tabulation(factory)})"
    if factory is build.fem_model_factory or callable(getattr(factory, "gamma_table", None)):
        return (f"joint (Re, kappa) field-split reduced model with supremizers, "
                f"{JointReducedModel.moments or MOMENTS[True]} Taylor terms per factorisation, tol "
                f"{AXIAL_TABLE_TOL:g}; {two_d}")
    return f"one solve per point; {two_d}"


@dataclass(frozen=True, eq=False)
class AxialPlan:
    """An axial table to build: a 2D plan (:class:`hydrofem.tables.build.GapPlan`) and the
    kappa = k b nodes, with the methods :func:`hydrofem.tables.build.build_plan` uses.

    Parameters
    ----------
    plan : hydrofem.tables.build.GapPlan
        Section, gaps (m), Re grid, model factory (its ``table_type`` the 2D table).
    kappas : array_like
        The kappa nodes (>= 0, increasing; validated).
    """

    plan: build.GapPlan
    kappas: np.ndarray

    def __post_init__(self):
        object.__setattr__(self, "kappas", check_axial_wavenumbers(self.kappas))

    @property
    def floor_gaps(self) -> np.ndarray:
        """The sorted floor gaps in m."""
        return self.plan.floor_gaps

    @property
    def label(self) -> str:
        """The section's label (cache file names)."""
        return self.plan.label

    @property
    def description(self) -> str:
        """The progress bar's label."""
        return f"Gamma(kappa) {self.label}"

    @property
    def values_shape(self) -> tuple[int, int]:
        """Shape of one floor gap's values: (len(kappas), len(reynolds))."""
        return (self.kappas.size, self.plan.reynolds.size)

    @property
    def solves_per_gap(self) -> int:
        """Solves of one floor gap (one per (kappa, Re))."""
        return self.kappas.size * self.plan.reynolds.size

    @property
    def has_two_d_row(self) -> bool:
        """True if kappa = 0 is a node: that row is the 2D table itself (its cache, its
        solves)."""
        return bool(self.kappas[0] == 0.0)

    def payload(self, i: int) -> dict:
        """The 2D cache key of floor gap ``i`` plus the kappa nodes and the axial schema."""
        return {**self.plan.payload(i), "schema": "hydrofem.GammaTable/gap-axial",
                "axial_wavenumbers": self.kappas, "tabulation": axial_tabulation(
                    self.plan.factory)}

    def cache_path(self, i: int):
        """Cache file of floor gap ``i`` (a :class:`pathlib.Path`)."""
        return store.gap_path(self.payload(i), self.label)

    def load(self, path) -> AxialGammaTable:
        """Read a cached one-gap table."""
        return AxialGammaTable.load(path)

    def table(self, floor_gaps, values) -> AxialGammaTable:
        """An axial table of the plan's section, wall gap and grids."""
        plan = self.plan
        return AxialGammaTable(reynolds=plan.reynolds, axial_wavenumbers=self.kappas,
                               floor_gaps=np.asarray(floor_gaps, dtype=float), values=values,
                               wall_gap=plan.wall_gap, section=plan.info,
                               discretisation=plan.discretisation, model=plan.model)

    def prefill(self, missing, backend, *, cache, progress):
        """The kappa = 0 row of the ``missing`` floor gaps (indices), if kappa = 0 is a node:
        the 2D table, built with :func:`hydrofem.tables.build.build_gaps` (its cache, its
        solves, its failures). Returns ({gap index: GapSolve}, the 2D build's warnings)."""
        if not self.has_two_d_row:
            return {}, ()
        plan = self.plan
        two_d = build.build_gaps(plan.table_type, plan.section, plan.wall_gap,
                                 plan.floor_gaps[missing], plan.reynolds, backend=backend,
                                 cache=cache, progress=progress, model_factory=plan.factory,
                                 discretisation=plan.discretisation)
        solves = {}
        for i in missing:
            g = float(plan.floor_gaps[i])
            values = np.empty(self.values_shape, dtype=complex)
            failure = None
            if g in two_d.failures:
                failure = parallel.Outcome(error=two_d.failures[g],
                                           exception=two_d.exceptions.get(g))
            else:
                values[0] = two_d.table.values[int(np.flatnonzero(two_d.table.floor_gaps
                                                                  == g)[0])]
            solves[i] = build.GapSolve(values, failure, (), two_d.seconds.get(g, 0.0),
                                       two_d.cpu_seconds.get(g, 0.0))
        return solves, two_d.warnings

    def chunks(self, n_gaps: int, workers: int) -> int:
        """Tasks per floor gap (chunks of the kappa nodes after the 2D row):
        :func:`hydrofem.tables.build.chunks_per_gap`."""
        return build.chunks_per_gap(n_gaps, workers, self.kappas.size - self.has_two_d_row)

    def tasks(self, i: int, chunks: int) -> list[_AxialTask]:
        """The tasks of floor gap ``i``: its kappa nodes (but kappa = 0) in ``chunks`` parts,
        every Re of the grid each."""
        plan, box = self.plan, self.plan.box(i)
        first = int(self.has_two_d_row)
        return [_AxialTask(idx, self.kappas[idx], plan.reynolds, plan.factory, plan.section,
                           box, plan.discretisation)
                for idx in np.array_split(np.arange(first, self.kappas.size), chunks)
                if idx.size]


@dataclass(frozen=True)
class _AxialTask:
    """Gamma of one floor gap at every Re of the grid and a chunk of kappa nodes."""

    kappa_indices: np.ndarray
    kappas: np.ndarray
    reynolds: np.ndarray
    factory: object
    section: object
    box: object
    discretisation: dict

    @property
    def size(self) -> int:
        """Solves (progress units) of the task."""
        return self.kappas.size * self.reynolds.size

    def place(self, values: np.ndarray, value: np.ndarray) -> None:
        """Put the task's result into its gap's values (len(kappas), len(reynolds))."""
        values[self.kappa_indices] = value

    def run(self) -> np.ndarray:
        """Gamma (len(kappas), len(reynolds)): one ``gamma_table`` call (Contract 1) if the
        model has it, else one ``gamma(re, kappa)`` solve per point; one progress unit per
        point."""
        from ..hydrodynamics.base import supports_axial_flow

        model = self.factory(self.section, self.box, **self.discretisation)
        if not supports_axial_flow(model):
            raise ValueError(f"axial_wavenumber: the model {type(model).__name__} of the model "
                             f"factory has no axial flow (axial_flow = True is needed for "
                             f"hydrodynamics 'diagonal' or 'full')")
        shape = (self.kappas.size, self.reynolds.size)
        if callable(getattr(model, "gamma_table", None)):
            extra = {"tol": AXIAL_TABLE_TOL} if "tol" in inspect.signature(
                model.gamma_table).parameters else {}
            out = np.asarray(model.gamma_table(self.reynolds, self.kappas, **extra),
                             dtype=complex)
            if out.shape != shape:
                raise ValueError(f"model.gamma_table returned shape {out.shape}, expected "
                                 f"{shape}")
            parallel.report_progress(out.size)
            return out
        out = np.empty(shape, dtype=complex)
        for a, kappa in enumerate(self.kappas):
            for j, re in enumerate(self.reynolds):
                out[a, j] = np.asarray(model.gamma(np.array([re]), axial_wavenumber=kappa)
                                       ).ravel()[0]
                parallel.report_progress(1)
        return out


def build_axial_gaps(section, wall_gap, floor_gaps, reynolds, axial_wavenumbers, *,
                     backend=None, workers=None, cache=True, progress=True, model_factory=None,
                     discretisation=None) -> build.BuildResult:
    """As :func:`hydrofem.tables.build.build_gaps`, over (floor gap, kappa, Re).

    The result's table is an :class:`AxialGammaTable`; failures, warnings and timings are per
    floor gap, as in 2D.
    """
    plan = build.GapPlan.create(section, wall_gap, floor_gaps, reynolds, model_factory,
                                discretisation or {}, GammaTable)
    return build.build_plan(AxialPlan(plan, axial_wavenumbers), backend=backend,
                            workers=workers, cache=cache, progress=progress)
