"""Building Gamma tables: FEM solves planned as parallel tasks, cached per floor gap.

:func:`build_gaps` (behind :meth:`GammaTable.build <hydrofem.tables.GammaTable.build>` and
:meth:`GammaTable.build_gaps <hydrofem.tables.GammaTable.build_gaps>`, which hand it the table
class, so that this module does not import :mod:`hydrofem.tables.table`)

1. validates the inputs into a plan (:class:`_BuildPlan`): the section, the sorted floor gaps
   (m) and Re grid, the model factory and its discretisation keywords;
2. reads every floor gap's row from the disk cache (:mod:`hydrofem.tables.store`; one file per
   gap, so a sweep that adds a gap reuses the others);
3. splits the missing gaps into (floor gap, chunk of Re) tasks, so that every worker is busy
   even for a single gap, while each task assembles its geometry (the expensive part of a
   FEM model) only once; the number of chunks per gap minimises the makespan
   (:func:`_chunks_per_gap`);
4. runs the tasks with :func:`hydrofem.utils.parallel.run` on any backend (in-process, local
   processes, dask), one progress-bar unit per solve;
5. checks each solved gap (Gamma' > 0 and Gamma'' > 0 in a bounded box) and writes it to the
   cache.

Task failures do not stop the build: they are collected per floor gap in the
:class:`BuildResult`, together with the warnings the solver issued in the tasks.
"""

from __future__ import annotations

import inspect
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass

import numpy as np

from ..utils import parallel
from ..utils.validation import require_positive, require_positive_array
from . import store
from .grid import check_reynolds_grid
from .store import SectionInfo

__all__ = ["BuildResult", "build_gaps"]


@dataclass(frozen=True)
class BuildResult:
    """What :func:`build_gaps` produced.

    Parameters
    ----------
    table : hydrofem.tables.GammaTable or None
        The floor gaps that succeeded (cached or solved); None if none did.
    failures : mapping of float to str
        Floor gap (m) -> ``"TypeName: message"`` of its first failed task.
    exceptions : mapping of float to BaseException
        Floor gap (m) -> the original exception, where it could be kept.
    warnings : tuple of (category, message)
        Warnings issued inside all tasks, repeats included.
    seconds, cpu_seconds : mapping of float to float
        Floor gap (m) -> wall / CPU seconds of its tasks (sum; 0 for a cached gap).
    """

    table: object
    failures: Mapping[float, str]
    exceptions: Mapping[float, BaseException]
    warnings: tuple
    seconds: Mapping[float, float]
    cpu_seconds: Mapping[float, float]


def build_gaps(table_type, section, wall_gap, floor_gaps, reynolds, *, backend=None,
               workers=None, cache=True, progress=True, model_factory=None,
               discretisation=None) -> BuildResult:
    """Gamma at every floor gap and Re of the grid: from the cache, or solved in parallel.

    Parameters
    ----------
    table_type : type
        :class:`hydrofem.tables.GammaTable` (constructs, loads and saves the tables).
    section, wall_gap, floor_gaps, reynolds, cache, progress, model_factory
        As for :meth:`GammaTable.build`.
    backend : hydrofem.utils.parallel.Backend, optional
        Where to solve; default ``hydrofem.utils.parallel.choose_backend(workers=workers, ...)``.
    workers : int, optional
        Local processes (>= 1; default ``os.cpu_count()``, capped by the number of solves);
        not together with ``backend``.
    discretisation : mapping, optional
        Keywords of the model factory (recorded and part of the cache key).

    Returns
    -------
    BuildResult
        Task failures are in it, not raised.

    Raises
    ------
    ValueError
        Bad input (names the parameter).
    """
    plan = _BuildPlan.create(section, wall_gap, floor_gaps, reynolds, model_factory,
                             discretisation or {}, table_type)
    if backend is not None and workers is not None:
        raise ValueError("give at most one of workers, backend; got both")
    if backend is not None and not isinstance(backend, parallel.Backend):
        raise ValueError(f"backend must be a hydrofem.utils.parallel.Backend, got {backend!r}")
    n_gaps = plan.floor_gaps.size
    rows: dict[int, np.ndarray] = {}
    if cache:
        for i in range(n_gaps):
            hit = store.read_cached_gap(plan.cache_payload(i), plan.info.label(),
                                       table_type.load)
            if hit is not None:
                rows[i] = hit
    missing = [i for i in range(n_gaps) if i not in rows]
    failures: dict[int, parallel.Outcome] = {}
    recorded: list = []
    seconds, cpu_seconds = dict.fromkeys(range(n_gaps), 0.0), dict.fromkeys(range(n_gaps), 0.0)
    if missing:
        if backend is None:
            backend = parallel.choose_backend(workers=workers,
                                              n_tasks=len(missing) * plan.reynolds.size)
        tasks = _make_tasks(plan, missing, backend.workers)
        outcomes = parallel.run(_solve_chunk, tasks, backend, progress=progress,
                                desc=f"Gamma {plan.info.label()}", unit="solve",
                                weights=[t.reynolds.size for t in tasks])
        solved = {i: np.empty(plan.reynolds.size, dtype=complex) for i in missing}
        for task, outcome in zip(tasks, outcomes, strict=True):
            i = task.gap_index
            recorded.extend(outcome.warnings)
            seconds[i] += outcome.seconds
            cpu_seconds[i] += outcome.cpu_seconds
            if outcome.error is not None:
                failures.setdefault(i, outcome)
            else:
                solved[i][task.re_indices] = outcome.value
        for i in missing:
            row = None if i in failures else _checked_row(plan, i, solved[i], cache, failures)
            if row is not None:
                rows[i] = row
    ok = sorted(rows)
    table = plan.table(plan.floor_gaps[ok], np.stack([rows[i] for i in ok])) if ok else None
    gap = {i: float(g) for i, g in enumerate(plan.floor_gaps)}
    return BuildResult(
        table=table,
        failures={gap[i]: failures[i].error for i in sorted(failures)},
        exceptions={gap[i]: failures[i].exception for i in sorted(failures)
                    if failures[i].exception is not None},
        warnings=tuple(recorded),
        seconds={gap[i]: s for i, s in seconds.items()},
        cpu_seconds={gap[i]: s for i, s in cpu_seconds.items()},
    )


def table_or_raise(result: BuildResult, section):
    """The table of a :class:`BuildResult`, or the first failure (of the smallest failed gap)
    raised with its original type; the solver warnings once per category for the table."""
    label = SectionInfo.from_section(section).label()
    for gap, error in result.failures.items():
        exc = result.exceptions.get(gap)
        if exc is not None:
            raise exc
        raise RuntimeError(f"building the Gamma table {label} failed at "
                           f"floor_gap={gap!r} m: {error}")
    parallel.reissue_warnings(result.warnings, f"table {label}")
    return result.table


def _checked_row(plan: _BuildPlan, i: int, row: np.ndarray, cache: bool, failures: dict):
    """The solved row of gap ``i`` as validated by a one-gap table (cached), or None with the
    validation error put into ``failures``."""
    try:
        row_table = plan.table([plan.floor_gaps[i]], row[None, :])
    except Exception as exc:  # noqa: BLE001 - e.g. Gamma'' <= 0: a failure of this gap
        failures[i] = parallel.Outcome(error=parallel.format_error(exc), exception=exc)
        return None
    if cache:
        store.write_cached_gap(plan.cache_payload(i), plan.info.label(), row_table)
    return row_table.values[0]


# --------------------------------------------------------------------------------------------
# the plan
# --------------------------------------------------------------------------------------------
def _fem_model_factory(section, box, **discretisation):
    """Default model factory: ``hydrofem.fem.ReducedTableFEMModel(section, box,
    **discretisation)``, the FEM with its tables from the reduced model (one task per gap);
    pass ``model_factory=hydrofem.fem.FEMModel`` for one direct solve per Re."""
    from ..fem import ReducedTableFEMModel

    return ReducedTableFEMModel(section, box, **discretisation)


_fem_model_factory.tabulate = True  # one reduced model per floor gap (see _make_tasks)


def tabulation(factory) -> str:
    """How a factory's 2D values are computed (part of the cache key): the default factory's
    field-split reduced model (:mod:`hydrofem.fem.reduced_joint`, with its Taylor terms and
    tolerance) or the model's own ``gamma``/``gamma_table``."""
    if factory_identity(factory) == factory_identity(_fem_model_factory):
        from ..fem.reduced import DEFAULT_TOL
        from ..fem.reduced_joint import JointReducedModel

        return (f"field-split reduced model with supremizers, "
                f"{JointReducedModel.moments_2d} Taylor terms per factorisation, tol "
                f"{DEFAULT_TOL:g}")
    return "the model's own gamma (or gamma_table)"


def factory_identity(factory) -> str:
    """Stable import-path identity of a model factory (part of the cache key)."""
    if factory is None or factory is _fem_model_factory:
        return "hydrofem.fem.model.ReducedTableFEMModel"
    if inspect.isfunction(factory) or inspect.isclass(factory):
        return f"{factory.__module__}.{factory.__qualname__}"
    cls = type(factory)
    ident = f"{cls.__module__}.{cls.__qualname__}"
    if cls.__repr__ is not object.__repr__:
        ident += f":{factory!r}"
    return ident


@dataclass(frozen=True, eq=False)
class _BuildPlan:
    """Validated inputs of :func:`build_gaps` (lengths in m)."""

    table_type: type
    section: object
    info: SectionInfo
    wall_gap: float
    floor_gaps: np.ndarray
    reynolds: np.ndarray
    factory: Callable
    model: str
    discretisation: dict

    @classmethod
    def create(cls, section, wall_gap, floor_gaps, reynolds, model_factory, discretisation,
               table_type=None):
        wall = require_positive("wall_gap", wall_gap, "m")
        gaps = require_positive_array("floor_gaps", floor_gaps, "m").ravel()
        re = require_positive_array("reynolds", reynolds).ravel()
        if np.unique(gaps).size != gaps.size:
            raise ValueError(f"floor_gaps must be distinct, got {gaps.tolist()}")
        if np.unique(re).size != re.size:
            raise ValueError("reynolds must be distinct")
        if model_factory is not None and not callable(model_factory):
            raise ValueError(f"model_factory must be callable, got {model_factory!r}")
        re = check_reynolds_grid(np.sort(re))
        return cls(
            table_type=table_type,
            section=section,
            info=SectionInfo.from_section(section),
            wall_gap=wall,
            floor_gaps=np.sort(gaps),
            reynolds=re,
            factory=model_factory or _fem_model_factory,
            model=factory_identity(model_factory),
            discretisation=dict(discretisation),
        )

    def box(self, i: int):
        """The ``hydrofem.fem.Box`` of floor gap ``i``."""
        from ..fem import Box

        return Box(self.wall_gap, float(self.floor_gaps[i]))

    def table(self, floor_gaps, values):
        """A table of the plan's section, wall gap and grid (``table_type``)."""
        return self.table_type(
            reynolds=self.reynolds, floor_gaps=np.asarray(floor_gaps, dtype=float),
            values=values, wall_gap=self.wall_gap, section=self.info,
            discretisation=self.discretisation, model=self.model,
        )

    def cache_payload(self, i: int) -> dict:
        """Everything Gamma at floor gap ``i`` depends on (:func:`store.gap_payload`)."""
        payload = store.gap_payload(model=self.model, section=self.info.as_dict(),
                                    wall_gap=self.wall_gap, floor_gap=float(self.floor_gaps[i]),
                                    reynolds=self.reynolds, discretisation=self.discretisation)
        return {**payload, "tabulation": tabulation(self.factory)}

    def cache_path(self, i: int):
        """Cache file of floor gap ``i`` (a :class:`pathlib.Path`)."""
        return store.gap_path(self.cache_payload(i), self.info.label())


# --------------------------------------------------------------------------------------------
# tasks
# --------------------------------------------------------------------------------------------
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


def _solve_chunk(task: _Task) -> np.ndarray:
    """Gamma at the task's Re (complex array); one progress unit per solve.

    A model that asks for it (``tabulate = True`` and a ``gamma_table`` method, e.g.
    :class:`hydrofem.fem.ReducedTableFEMModel`) tabulates the whole chunk from one
    reduced model (:mod:`hydrofem.fem.reduced`) instead of one factorisation per Re.
    """
    model = task.factory(task.section, task.box, **task.discretisation)
    if getattr(model, "tabulate", False) and callable(getattr(model, "gamma_table", None)):
        out = np.asarray(model.gamma_table(task.reynolds), dtype=complex).ravel()
        if out.size != task.reynolds.size:
            raise ValueError(f"model.gamma_table returned {out.size} values for "
                             f"{task.reynolds.size} Reynolds numbers")
        parallel.report_progress(task.reynolds.size)
        return out
    out = np.empty(task.reynolds.size, dtype=complex)
    for j, re in enumerate(task.reynolds):
        g = np.asarray(model.gamma(np.array([re])), dtype=complex).ravel()
        if g.size != 1:
            raise ValueError(f"model.gamma returned {g.size} values for one Reynolds number")
        out[j] = g[0]
        parallel.report_progress(1)
    return out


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
    # a model that tabulates a whole gap from one reduced model: one task per gap
    chunks = 1 if getattr(plan.factory, "tabulate", False) else _chunks_per_gap(
        len(gap_indices), workers, n_re)
    tasks = []
    for i in gap_indices:
        box = plan.box(i)
        for idx in np.array_split(np.arange(n_re), chunks):
            tasks.append(_Task(i, idx, plan.reynolds[idx], plan.factory, plan.section, box,
                               plan.discretisation))
    return tasks
