"""The missing Gamma tables of several studies, solved in one pool (longest first).

Each study builds its own tables (:func:`hydrofem.tables.build.build_gaps`,
:func:`hydrofem.tables.axial.build_axial_gaps`): one task per floor gap, run on the study's
workers. A report that runs several studies one after the other (``hydrofem reproduce``: two
boxes, each in 2D and with axial flow) then waits at each study for its slowest floor gap while
a core idles, and the axial tasks differ by ~1.5x between the near and the far floor.
:func:`prefetch` takes the table requests of all the studies at once, solves every floor gap
that the disk cache lacks in one parallel run, the longest tasks first (the axial ones, then
the 2D ones), and writes the results to the cache; the studies that follow read them.

It is an optimisation only: the studies still build (or read) their own tables. A task that
fails, or that warns (e.g. a reduced model that fell back to direct solves), is not cached
here, so its study solves it again and reports it as it would have without the prefetch.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..utils import parallel
from ..utils.validation import require_count
from . import axial, build, store
from .table import GammaTable

__all__ = ["TableRequest", "prefetch"]


@dataclass(frozen=True)
class TableRequest:
    """The Gamma table of one study: a 2D table, or an axial one (``axial_wavenumbers``).

    Parameters as :meth:`hydrofem.tables.GammaTable.build_gaps` (lengths in m):
    ``section``, ``wall_gap``, ``floor_gaps``, ``reynolds``, ``discretisation``;
    ``axial_wavenumbers`` (kappa = k b >= 0) for an :class:`~hydrofem.tables.AxialGammaTable`.
    """

    section: object
    wall_gap: float
    floor_gaps: tuple
    reynolds: np.ndarray
    discretisation: dict
    axial_wavenumbers: np.ndarray | None = None


def _solve(task):
    """One task of either kind (module level: picklable)."""
    if isinstance(task, axial._AxialTask):
        return axial._solve_axial_chunk(task)
    return build._solve_chunk(task)


def prefetch(requests, *, workers=None, progress: bool = True, model_factory=None) -> int:
    """Solve the floor gaps of ``requests`` that the disk cache lacks, in one parallel run.

    Parameters
    ----------
    requests : iterable of TableRequest
        The tables the studies that follow will build.
    workers : int, optional
        Local processes (default: the number of cores, capped by the number of tasks).
    progress : bool
        A progress bar.
    model_factory : callable, optional
        As in the table builds (default: the FEM's reduced model).

    Returns
    -------
    int
        The number of cache entries written.

    Raises
    ------
    ValueError
        A request the table builds reject (sizes <= 0, a bad Re grid or kappa < 0, naming
        the parameter), or ``workers`` < 1.
    """
    if workers is not None:
        require_count("workers", workers)  # also when every table is cached already
    twod, ax = {}, {}  # cache path -> (plan, gap index[, kappas])
    for req in requests:
        plan = build._BuildPlan.create(req.section, req.wall_gap, req.floor_gaps, req.reynolds,
                                       model_factory, req.discretisation, GammaTable)
        label = plan.info.label()
        kappas = None if req.axial_wavenumbers is None else \
            axial.check_axial_wavenumbers(req.axial_wavenumbers)
        for i in range(plan.floor_gaps.size):
            path = plan.cache_path(i)
            if (kappas is None or kappas[0] == 0.0) and not path.exists():
                twod.setdefault(path, (plan, i))
            if kappas is not None:
                apath = store.gap_path(axial._payload(plan, i, kappas), label)
                if not apath.exists():
                    ax.setdefault(apath, (plan, i, kappas))
    tasks, owners = [], []
    for key, (plan, i, kappas) in ax.items():
        idx = np.arange(1 if kappas[0] == 0.0 else 0, kappas.size)
        tasks.append(axial._AxialTask(i, idx, kappas[idx], plan.reynolds, plan.factory,
                                      plan.section, plan.box(i), plan.discretisation))
        owners.append(key)
    for key, (plan, i) in twod.items():
        for task in build._make_tasks(plan, [i], workers or 1):
            tasks.append(task)
            owners.append(key)
    if not tasks:
        return 0
    backend = parallel.choose_backend(workers=workers, n_tasks=len(tasks))
    weights = [t.reynolds.size * (t.kappas.size if isinstance(t, axial._AxialTask) else 1)
               for t in tasks]
    outcomes = parallel.run(_solve, tasks, backend, progress=progress,
                            desc="Gamma tables (all studies)", unit="solve", weights=weights)
    solved: dict = {}  # cache path -> [(task, value)]; None once a task of it failed or warned
    for key, task, outcome in zip(owners, tasks, outcomes, strict=True):
        if outcome.error is not None or outcome.warnings or solved.get(key, []) is None:
            solved[key] = None
        else:
            solved.setdefault(key, []).append((task, outcome.value))
    written = 0
    for key, (plan, i) in twod.items():
        if solved.get(key):
            row = np.empty(plan.reynolds.size, dtype=complex)
            for task, value in solved[key]:
                row[task.re_indices] = value
            written += build._checked_row(plan, i, row, True, {}) is not None
    for key, (plan, i, kappas) in ax.items():
        if not solved.get(key):
            continue
        ((task, value),) = solved[key]
        values = np.empty((kappas.size, plan.reynolds.size), dtype=complex)
        values[task.kappa_indices] = value
        if kappas[0] == 0.0:  # the 2D row: just written, or in the cache before
            row = store.read_cached_gap(plan.cache_payload(i), plan.info.label(),
                                        GammaTable.load)
            if row is None:
                continue
            values[0] = row
        try:
            one = axial._table(plan, kappas, [plan.floor_gaps[i]], values[None])
        except Exception:  # noqa: BLE001 - e.g. Gamma'' <= 0: left to the study's own build
            continue
        store.write_cached_gap(axial._payload(plan, i, kappas), plan.info.label(), one)
        written += 1
    return written
