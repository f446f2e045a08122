"""Floor-gap sweeps: what ``hydrofem sweep`` computes, a thin wrapper over
:func:`hydrofem.study.pipeline.solve` that returns the study Dataset itself (the ``peaks``
outputs of every mode over many floor gaps)."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping

from ..utils.parallel import Execution, execution_from
from .case import Case
from .pipeline import solve

__all__ = ["sweep_floor_gaps"]


def sweep_floor_gaps(problem, floor_gaps=None, *, x0=None, reynolds=None, discretisation=None,
                     execution: Execution | None = None, model_factory=None, cache=True,
                     **deprecated):
    """Peak frequencies, peak PSDs and quality factors of every mode against the floor gap.

    Parameters
    ----------
    problem : Case, str or path
        What to compute: a :class:`~hydrofem.study.case.Case` (e.g. from
        :meth:`Case.from_parameters`), a case file or a built-in case name.
    floor_gaps : array_like, optional
        Floor gaps l_f in m (> 0, distinct; sorted in the result). Default: the case's.
    x0 : float or sequence of float, optional
        Measurement positions in (0, 1), overriding the case's.
    reynolds : array_like or mapping, optional
        Re grid of the Gamma tables (an array, or ``{"re_min", "re_max", "n", "kind"}``).
    discretisation : mapping, optional
        FEM options overriding the case's ``[fem]`` (e.g. ``{"order": 3}``).
    execution, model_factory, cache
        As for :func:`hydrofem.study.pipeline.solve`.
    **deprecated
        ``workers``, ``scheduler``, ``dask_local``, ``progress``, ``backend``: the fields of
        ``execution``, one release longer as keywords (DeprecationWarning).

    Returns
    -------
    xarray.Dataset
        The study schema with the ``peaks`` outputs: dims ``(floor_gap, x0, mode)``. A floor
        gap whose task failed is NaN (and ``failed`` True), its error in
        ``attrs["failures"]``, and one :class:`hydrofem.errors.SweepWarning` lists them all.
    """
    from .case import as_case

    execution = execution_from(execution, deprecated, "sweep_floor_gaps")
    case = as_case(problem)
    changes = {}
    if reynolds is not None:
        changes["reynolds"] = reynolds
    if discretisation is not None:
        changes["fem"] = discretisation
    if changes:
        case = _with_grid_and_fem(case, **changes)
    return solve(case, floor_gaps=floor_gaps, x0=x0, outputs=("peaks",), execution=execution,
                 cache=cache, model_factory=model_factory)


def _with_grid_and_fem(case: Case, reynolds=None, fem=None) -> Case:
    """The case with another Re grid (array or mapping) and/or FEM options."""
    changes = {}
    if fem is not None:
        if not isinstance(fem, Mapping):
            raise ValueError(f"discretisation must be a mapping, got {type(fem).__name__}")
        changes["fem"] = dict(fem)
    if reynolds is not None:
        changes["reynolds"] = reynolds  # an array or a mapping, validated by Case
    return dataclasses.replace(case, **changes)
