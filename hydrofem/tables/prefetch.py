"""The missing Gamma tables of several studies, solved in one pool (longest first).

Each study builds its own tables (:func:`hydrofem.tables.build.build_gaps`,
:func:`hydrofem.tables.axial.build_axial_gaps`): one task per floor gap, run on the study's
workers. A report that runs several studies one after the other (``hydrofem reproduce``: two
boxes, each in 2D and with axial flow) then waits at each study for its slowest floor gap while
a core idles, and the axial tasks differ by ~1.5x between the near and the far floor.
:func:`prefetch` takes the table requests of all the studies at once, solves every floor gap
that the disk cache lacks in one parallel run, the longest tasks first (the axial ones, then
the 2D ones), and writes the results to the cache; the studies that follow read them. The
tasks, the run and the checks are the builds' own (:func:`hydrofem.tables.build.solve_gaps`,
:func:`hydrofem.tables.build.checked_gap`).

It is an optimisation only: the studies still build (or read) their own tables. A task that
fails, or that warns (e.g. a reduced model that fell back to direct solves), is not cached
here, so its study solves it again and reports it as it would have without the prefetch.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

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
    twod, ax = {}, {}  # cache path -> GapJob (one per cache file)
    for req in requests:
        plan = build.GapPlan.create(req.section, req.wall_gap, req.floor_gaps, req.reynolds,
                                    model_factory, req.discretisation, GammaTable)
        axial_plan = None if req.axial_wavenumbers is None else \
            axial.AxialPlan(plan, req.axial_wavenumbers)
        for i in range(plan.floor_gaps.size):
            path = plan.cache_path(i)
            if (axial_plan is None or axial_plan.has_two_d_row) and not path.exists():
                twod.setdefault(path, build.GapJob(plan, i, plan.chunks(1, workers or 1)))
            if axial_plan is not None:
                apath = axial_plan.cache_path(i)
                if not apath.exists():
                    ax.setdefault(apath, build.GapJob(axial_plan, i, 1))
    jobs = [*ax.values(), *twod.values()]  # the longest tasks first
    solves = dict(zip(jobs, build.solve_gaps(jobs, workers=workers, progress=progress,
                                             desc="Gamma tables (all studies)"), strict=True))

    def usable(job):  # a failed or warned gap is left to its study, to report it
        return solves[job].failure is None and not solves[job].warnings

    written = 0
    for job in twod.values():  # first: the axial tables read their kappa = 0 row from the cache
        if usable(job):
            written += build.checked_gap(job.plan, job.index, solves[job].values, True)[1] is None
    for job in ax.values():
        if not usable(job):
            continue
        values = solves[job].values
        if job.plan.has_two_d_row:  # the 2D row: just written, or in the cache before
            two_d = job.plan.plan
            row = store.read_cached_gap(two_d.payload(job.index), two_d.label, two_d.load)
            if row is None:
                continue
            values[0] = row
        written += build.checked_gap(job.plan, job.index, values, True)[1] is None
    return written
