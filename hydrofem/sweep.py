"""Floor-gap sweeps: how the peaks of the noise spectrum move as the beam approaches the floor.

For every floor gap l_f (one independent task) a :class:`~hydrofem.tables.GammaTable` of that
single gap is built (or loaded from the disk cache), the multimode noise spectrum
G_W(x0, f) (paper eq. ``eq:gx``) is computed at every measurement position x0, and for every
mode n its peak frequency f_p,n, peak value G_W,p,n and quality factor Q_n are recorded,
together with their relative shift from the unbounded-fluid reference (Sader's blade,
:class:`~hydrofem.hydrodynamics.SaderBlade`). The result is an :class:`xarray.Dataset` with
dims ``(floor_gap, x0, mode)``.

Execution backends (one task per floor gap; the results do not depend on the backend: bit for
bit with a deterministic model, to the FEM's own reproducibility, ~1e-14 relative, with
NGSolve, whose results differ in the last bits between fresh processes):

* local processes (default): :class:`concurrent.futures.ProcessPoolExecutor` with ``workers``
  processes (default ``os.cpu_count()``); ``workers=1`` runs in-process;
* ``dask_local=N``: a temporary :class:`dask.distributed.LocalCluster` of N single-threaded
  worker processes;
* ``scheduler="tcp://HOST:PORT"``: an existing dask cluster.

dask is optional (``pip install hydrofem[dask]``) and imported only when asked for. The
backends are :mod:`hydrofem.parallel`'s.

A task that raises does not end the sweep: its gap is NaN in the data, its error message is in
``ds.attrs["failures"]`` (JSON) and one :class:`SweepWarning` lists all failed gaps.

Layout of the module: public API; tasks; dataset assembly; command line; figure
(:func:`sweep_figure`, to move to :mod:`hydrofem.plotting`); synthetic model for tests and
benchmarks.
"""

from __future__ import annotations

import dataclasses
import datetime as _dt
import inspect
import json
import math
import os
import platform
import re
import time
import warnings
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ._validation import require_count, require_position, require_positive, require_positive_array
from .beam import Beam
from .fluid import Fluid
from .hydrodynamics import SaderBlade
from .parallel import SCHEDULER_TIMEOUT, WORKER_ENVIRONMENT, SchedulerConnectionError
from .parallel import choose_backend as _choose_backend
from .parallel import run as _run_tasks
from .spectrum import noise_spectrum

__all__ = [
    "SCHEDULER_TIMEOUT",
    "WORKER_ENVIRONMENT",
    "SchedulerConnectionError",
    "SweepProblem",
    "SweepWarning",
    "SyntheticSqueezeFilmFactory",
    "SyntheticSqueezeFilmModel",
    "add_subcommand",
    "floor_gap_grid",
    "load_sweep",
    "run_sweep_command",
    "save_sweep",
    "sweep_floor_gaps",
    "sweep_summary",
]

#: Re grid used when neither the case nor the caller gives one: Chebyshev nodes over the Re
#: of the case's frequency range, this many points.
DEFAULT_RE_POINTS = 41
#: Name of the netCDF file written by ``hydrofem sweep``.
SWEEP_FILENAME = "sweep.nc"
#: Name of the figure written by ``hydrofem sweep``.
FIGURE_FILENAME = "sweep.png"

_PEAK_FIELDS = ("peak_frequency", "peak_psd", "quality_factor")


class SweepWarning(UserWarning):
    """Some floor gaps of a sweep failed (NaN in the result) or their tasks issued warnings."""


# ============================================================================================
# public API
# ============================================================================================
def floor_gap_grid(spec: str, log: bool = False) -> np.ndarray:
    """Parse the command-line floor-gap syntax ``"START:STOP:N"`` (metres) into a grid.

    Parameters
    ----------
    spec : str
        ``START:STOP:N`` with START, STOP > 0 in m (START < STOP if N > 1) and N >= 1 an
        integer, e.g. ``"1e-6:1e-5:10"``. N = 1 gives ``[START]`` (and needs STOP = START).
    log : bool, optional
        Log-spaced (``numpy.geomspace``) instead of linear (``numpy.linspace``) spacing.

    Returns
    -------
    numpy.ndarray
        N strictly increasing floor gaps in m, exactly START and STOP at the ends.

    Raises
    ------
    ValueError
        For any other syntax or value.
    """
    usage = "floor gaps must be given as START:STOP:N in metres, e.g. 1e-6:1e-5:10"
    if not isinstance(spec, str):
        raise ValueError(f"{usage}; got {spec!r}")
    parts = [p.strip() for p in spec.split(":")]
    if len(parts) != 3 or not all(parts):
        raise ValueError(f"{usage}; got {spec!r}")
    try:
        start, stop = float(parts[0]), float(parts[1])
    except ValueError:
        raise ValueError(f"{usage}; START and STOP must be numbers, got {spec!r}") from None
    if not re.fullmatch(r"[+]?\d+", parts[2]):
        raise ValueError(f"{usage}; N must be an integer >= 1, got {parts[2]!r}")
    n = int(parts[2])
    start = require_positive("floor-gap START", start, "m")
    stop = require_positive("floor-gap STOP", stop, "m")
    if n < 1:
        raise ValueError(f"{usage}; N must be an integer >= 1, got {n}")
    if n == 1:
        if stop != start:
            raise ValueError(f"{usage}; with N = 1 START and STOP must be equal, got {spec!r}")
        return np.array([start])
    if not start < stop:
        raise ValueError(f"{usage}; START must be < STOP, got {spec!r}")
    grid = np.geomspace(start, stop, n) if log else np.linspace(start, stop, n)
    grid[0], grid[-1] = start, stop
    return grid


@dataclass(frozen=True, eq=False)
class SweepProblem:
    """Everything a floor-gap sweep needs except the floor gaps and the backend.

    Build it from a case with :meth:`from_case`, or directly from plain parameters.

    Parameters
    ----------
    beam : Beam
        The beam (SI units).
    fluid : Fluid
        The fluid.
    wall_gap : float
        Distance from the beam to the side and top walls, m (> 0).
    x0 : sequence of float
        Normalised measurement positions in (0, 1), distinct.
    frequencies : array_like
        Frequency grid f of the spectra, Hz (> 0). The peaks are located on the continuous
        spectrum, so this grid only sets the sampled ``Spectrum.psd``.
    n_modes : int, optional
        Number of modes (default 11).
    temperature : float, optional
        T in K (default 298).
    section : object, optional
        FEM cross-section, default ``hydrofem.fem.Rectangle(beam.width, beam.thickness)``.
    reynolds : array_like or mapping, optional
        Re grid of the Gamma tables: an array, or ``{"re_min", "re_max", "n", "kind"}`` for
        :func:`hydrofem.tables.reynolds_grid`. Default: :data:`DEFAULT_RE_POINTS` Chebyshev
        nodes over the Re of the frequency range.
    discretisation : mapping, optional
        Keywords for the model factory (``hydrofem.fem.FEMModel``: ``order``, ...).
    name : str, optional
        Label used in the provenance attributes.
    source : str, optional
        Where the problem came from (a case file, ``built-in:<name>``).
    """

    beam: Beam
    fluid: Fluid
    wall_gap: float
    x0: tuple
    frequencies: np.ndarray = field(repr=False)
    n_modes: int = 11
    temperature: float = 298.0
    section: object = None
    reynolds: object = None
    discretisation: Mapping = field(default_factory=dict)
    name: str = "custom"
    source: str = ""

    def __post_init__(self):
        if not isinstance(self.beam, Beam):
            raise ValueError(f"beam must be a hydrofem.Beam, got {type(self.beam).__name__}")
        if not isinstance(self.fluid, Fluid):
            raise ValueError(f"fluid must be a hydrofem.Fluid, got {type(self.fluid).__name__}")
        object.__setattr__(self, "wall_gap", require_positive("wall_gap", self.wall_gap, "m"))
        object.__setattr__(self, "x0", _validated_x0(self.x0))
        f = require_positive_array("frequencies", self.frequencies, "Hz").ravel()
        object.__setattr__(self, "frequencies", f)
        object.__setattr__(self, "n_modes", require_count("n_modes", self.n_modes))
        object.__setattr__(self, "temperature",
                           require_positive("temperature", self.temperature, "K"))
        if self.section is None:
            object.__setattr__(self, "section", _default_section(self.beam))
        object.__setattr__(self, "reynolds", self._reynolds_grid(self.reynolds))
        if not isinstance(self.discretisation, Mapping):
            raise ValueError(f"discretisation must be a mapping, "
                             f"got {type(self.discretisation).__name__}")
        object.__setattr__(self, "discretisation", dict(self.discretisation))

    @classmethod
    def from_case(cls, case, **overrides) -> SweepProblem:
        """Problem of a :class:`hydrofem.case.Case` (or a case file / built-in case name).

        ``overrides`` replace fields (e.g. ``x0=(0.5,)``, ``reynolds=...``).
        """
        if isinstance(case, (str, os.PathLike)):
            from .case import load_case

            case = load_case(case)
        fields = {
            "beam": case.beam, "fluid": case.fluid, "wall_gap": case.wall_gap,
            "x0": case.x0, "frequencies": case.frequencies(), "n_modes": case.n_modes,
            "temperature": case.temperature, "section": case.fem_section(),
            "reynolds": dict(case.table) or None, "discretisation": dict(case.fem),
            "name": case.name, "source": case.source,
        }
        unknown = set(overrides) - set(fields)
        if unknown:
            raise ValueError(f"unknown SweepProblem field(s): {', '.join(sorted(unknown))}")
        fields.update({k: v for k, v in overrides.items() if v is not None})
        return cls(**fields)

    def _reynolds_grid(self, spec) -> np.ndarray:
        from .tables import reynolds_grid, reynolds_grid_for

        if spec is None:
            return reynolds_grid_for(self.beam, self.fluid, self.n_modes, DEFAULT_RE_POINTS)
        if isinstance(spec, Mapping):
            unknown = set(spec) - {"re_min", "re_max", "n", "kind"}
            if unknown or not {"re_min", "re_max", "n"} <= set(spec):
                raise ValueError(f"reynolds mapping needs re_min, re_max, n (and optional "
                                 f"kind), got keys {sorted(spec)}")
            return reynolds_grid(spec["re_min"], spec["re_max"], spec["n"],
                                 spec.get("kind", "log"))
        re_grid = np.sort(require_positive_array("reynolds", spec).ravel())
        if np.unique(re_grid).size != re_grid.size:
            raise ValueError("reynolds must be distinct")
        return re_grid

    def as_dict(self) -> dict:
        """JSON-able description (SI units) for the provenance attributes."""
        return {
            "name": self.name,
            "source": self.source,
            "beam": dataclasses.asdict(self.beam),
            "fluid": dataclasses.asdict(self.fluid),
            "wall_gap": self.wall_gap,
            "section": _section_description(self.section),
            "x0": list(self.x0),
            "n_modes": self.n_modes,
            "temperature": self.temperature,
            "frequencies": {"f_min": float(self.frequencies.min()),
                            "f_max": float(self.frequencies.max()),
                            "n": int(self.frequencies.size)},
        }


def sweep_floor_gaps(problem, floor_gaps=None, *, x0=None, reynolds=None, discretisation=None,
                     workers=None, scheduler=None, dask_local=None, progress=True,
                     model_factory=None, cache=True):
    """Peak frequencies, peak PSDs and quality factors of every mode against the floor gap.

    Parameters
    ----------
    problem : SweepProblem, hydrofem.case.Case, str or path
        What to compute; a case (or case file / built-in case name) is turned into a
        :class:`SweepProblem` with :meth:`SweepProblem.from_case`.
    floor_gaps : array_like, optional
        Floor gaps l_f in m (> 0, distinct; sorted in the result). Default: the case's.
    x0 : float or sequence of float, optional
        Measurement positions in (0, 1), overriding the problem's.
    reynolds : array_like or mapping, optional
        Re grid of the Gamma tables, overriding the problem's (see :class:`SweepProblem`).
    discretisation : mapping, optional
        Model-factory keywords, overriding the problem's (e.g. ``{"order": 3}``).
    workers : int, optional
        Number of local processes (default ``os.cpu_count()``; 1: in-process, no pool).
    scheduler : str, optional
        Address ``tcp://HOST:PORT`` of a running dask scheduler to submit the tasks to. An
        unreachable scheduler raises :class:`SchedulerConnectionError` after
        :data:`SCHEDULER_TIMEOUT` s.
    dask_local : int, optional
        Start a ``dask.distributed.LocalCluster`` of this many single-threaded worker
        processes for the duration of the sweep.
    progress : bool, optional
        tqdm progress bar over completed floor gaps (default True).
    model_factory : callable, optional
        ``model_factory(section, box, **discretisation)`` returning an object with
        ``gamma(reynolds)``; default ``hydrofem.fem.FEMModel``. Must be picklable for the
        parallel backends (a module-level function or class, or an instance of one).
    cache : bool, optional
        Use the Gamma-table disk cache (:mod:`hydrofem.tables.store`; default True).

    Returns
    -------
    xarray.Dataset
        Dims ``(floor_gap, x0, mode)``; see :func:`_assemble_dataset` for the variables. A
        floor gap whose task failed is NaN (and ``failed`` True) and its error is in
        ``attrs["failures"]``.

    Raises
    ------
    ValueError
        Bad input, or more than one of ``workers``, ``scheduler``, ``dask_local`` given.
    SchedulerConnectionError
        ``scheduler`` cannot be reached.
    ImportError
        dask is needed (``scheduler`` / ``dask_local``) but not installed.
    """
    if isinstance(problem, (str, os.PathLike)):
        from .case import load_case

        problem = load_case(problem)
    if floor_gaps is None:
        floor_gaps = getattr(problem, "floor_gaps", None)  # a Case has them
    gaps = _validated_floor_gaps(floor_gaps)
    problem = _as_problem(problem, x0=x0, reynolds=reynolds, discretisation=discretisation)
    backend = _choose_backend(workers=workers, scheduler=scheduler, dask_local=dask_local,
                              n_tasks=gaps.size)
    if model_factory is not None and not callable(model_factory):
        raise ValueError(f"model_factory must be callable, got {model_factory!r}")
    reference = _unbounded_reference(problem)
    tasks = [_GapTask(float(g), problem, model_factory, bool(cache)) for g in gaps]
    t0 = time.perf_counter()
    outcomes = _run_tasks(_gap_peaks, tasks, backend, progress=progress,
                          desc="floor-gap sweep", unit="gap")
    results = [_gap_result(t, o) for t, o in zip(tasks, outcomes, strict=True)]
    elapsed = time.perf_counter() - t0
    ds = _assemble_dataset(problem, gaps, results, reference, backend, model_factory, elapsed)
    _warn_about(ds)
    return ds


def save_sweep(ds, path) -> Path:
    """Write a sweep dataset to netCDF-4 (h5netcdf engine), atomically.

    Parameters
    ----------
    ds : xarray.Dataset
        From :func:`sweep_floor_gaps`.
    path : str or path
        Target file (conventionally ``.nc``).

    Returns
    -------
    pathlib.Path
        ``path``.
    """
    from .io import atomic_write

    return atomic_write(Path(path), lambda tmp: ds.to_netcdf(tmp, engine="h5netcdf"))


def load_sweep(path):
    """Read a sweep written by :func:`save_sweep` into memory (an :class:`xarray.Dataset`)."""
    import xarray as xr

    with xr.open_dataset(path, engine="h5netcdf") as ds:
        return ds.load()


# ============================================================================================
# input handling
# ============================================================================================
def _as_problem(problem, **overrides) -> SweepProblem:
    overrides = {k: v for k, v in overrides.items() if v is not None}
    if "x0" in overrides:
        overrides["x0"] = _validated_x0(overrides["x0"])
    if isinstance(problem, SweepProblem):
        return dataclasses.replace(problem, **overrides) if overrides else problem
    if _looks_like_case(problem):
        return SweepProblem.from_case(problem, **overrides)
    raise ValueError(f"problem must be a SweepProblem, a hydrofem Case or a case name/path, "
                     f"got {type(problem).__name__}")


def _looks_like_case(obj) -> bool:
    from .case import Case

    return isinstance(obj, Case)


def _validated_x0(x0) -> tuple:
    values = (x0,) if np.ndim(x0) == 0 else tuple(np.asarray(x0, dtype=float).ravel())
    values = tuple(require_position("x0", v) for v in values)
    if not values:
        raise ValueError("x0 must list at least one position in (0, 1)")
    if len(set(values)) != len(values):
        raise ValueError(f"x0 values must be distinct, got {list(values)}")
    return values


def _validated_floor_gaps(floor_gaps) -> np.ndarray:
    if floor_gaps is None:
        raise ValueError("floor_gaps is required (in m) unless the problem is a case")
    gaps = np.sort(require_positive_array("floor_gaps", floor_gaps, "m").ravel())
    if np.unique(gaps).size != gaps.size:
        raise ValueError(f"floor_gaps must be distinct, got {gaps.tolist()}")
    return gaps


def _default_section(beam: Beam):
    try:
        from .fem.geometry import Rectangle
    except ImportError as exc:  # pragma: no cover - hydrofem.fem is part of the package
        raise ValueError(f"no section given and hydrofem.fem is not importable ({exc}); pass "
                         f"section= explicitly") from None
    return Rectangle(beam.width, beam.thickness)


def _section_description(section) -> dict:
    if dataclasses.is_dataclass(section) and not isinstance(section, type):
        params = {f.name: _jsonable(getattr(section, f.name))
                  for f in dataclasses.fields(section)}
        return {"kind": type(section).__name__, "params": params}
    return {"kind": type(section).__name__, "repr": repr(section)}


def _jsonable(value):
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, (tuple, list)):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.generic):
        return value.item()
    return value


def _factory_description(factory) -> str:
    """Import path of a model factory (plus its repr for configured instances)."""
    if factory is None:
        return "hydrofem.fem.FEMModel"
    if isinstance(factory, type) or inspect.isfunction(factory):
        return f"{factory.__module__}.{factory.__qualname__}"
    cls = type(factory)
    text = f"{cls.__module__}.{cls.__qualname__}"
    return f"{text}:{factory!r}" if cls.__repr__ is not object.__repr__ else text


# ============================================================================================
# tasks (run in the workers; module level so that they pickle by reference)
# ============================================================================================
@dataclass(frozen=True)
class _GapTask:
    """Everything one floor gap needs."""

    floor_gap: float
    problem: SweepProblem
    model_factory: Callable | None
    cache: bool


@dataclass(frozen=True)
class _GapResult:
    """Peaks of one floor gap, arrays of shape (n_x0, n_modes); or the error."""

    floor_gap: float
    peak_frequency: np.ndarray | None = None
    peak_psd: np.ndarray | None = None
    quality_factor: np.ndarray | None = None
    is_maximum: np.ndarray | None = None
    error: str | None = None
    warnings: tuple = ()
    seconds: float = math.nan
    cpu_seconds: float = math.nan


def _gap_peaks(task: _GapTask) -> dict:
    """Gamma table of one gap (workers=1: no nested pools), then the peaks at every x0:
    arrays of shape (n_x0, n_modes)."""
    model = _gap_model(task)
    peaks = [_peak_arrays(task.problem, model, x0) for x0 in task.problem.x0]
    return {name: np.stack([p[name] for p in peaks]) for name in peaks[0]}


def _gap_result(task: _GapTask, outcome) -> _GapResult:
    """The record of one gap from its :class:`hydrofem.parallel.Outcome` (errors as
    ``"Type: message"``, warnings as distinct ``"Category: message"`` strings)."""
    messages = tuple(dict.fromkeys(f"{c.__name__}: {m}" for c, m in outcome.warnings))
    timing = {"seconds": outcome.seconds, "cpu_seconds": outcome.cpu_seconds}
    if outcome.error is not None:
        return _GapResult(task.floor_gap, error=outcome.error, warnings=messages, **timing)
    return _GapResult(task.floor_gap, **outcome.value, warnings=messages, **timing)


def _gap_model(task: _GapTask):
    from .tables import GammaTable

    p = task.problem
    table = GammaTable.build(p.section, p.wall_gap, [task.floor_gap], p.reynolds, workers=1,
                             cache=task.cache, progress=False, model_factory=task.model_factory,
                             **p.discretisation)
    return table.at_floor_gap(task.floor_gap)


def _peak_arrays(problem: SweepProblem, model, x0: float) -> dict:
    """Peak frequency (Hz), PSD (m^2/Hz), Q and is_maximum of every mode at x0."""
    spectrum = noise_spectrum(problem.beam, problem.fluid, model, x0, problem.frequencies,
                              problem.n_modes, problem.temperature)
    peaks = spectrum.peaks()
    return {
        "peak_frequency": np.array([p.frequency for p in peaks], dtype=float),
        "peak_psd": np.array([p.psd for p in peaks], dtype=float),
        "quality_factor": np.array([p.quality_factor for p in peaks], dtype=float),
        "is_maximum": np.array([p.is_maximum for p in peaks], dtype=bool),
    }


def _unbounded_reference(problem: SweepProblem) -> dict:
    """Peaks with Sader's blade (unbounded fluid), arrays (n_x0, n_modes), plus is_node."""
    model = SaderBlade()
    per_x0 = [_peak_arrays(problem, model, x0) for x0 in problem.x0]
    out = {name: np.stack([p[name] for p in per_x0]) for name in per_x0[0]}
    out["is_node"] = np.stack([~np.isfinite(problem.beam.spring_constants(x0, problem.n_modes))
                               for x0 in problem.x0])
    return out


# ============================================================================================
# dataset assembly
# ============================================================================================
_UNITS = {
    "peak_frequency": ("Hz", "peak frequency f_p,n of mode n in the total spectrum"),
    "peak_psd": ("m^2/Hz", "one-sided PSD G_W at the peak of mode n (x 1e27: nm^2/GHz)"),
    "quality_factor": ("1", "quality factor Q_n = (1/T0 + Gamma') / Gamma'' at the peak"),
}


def _assemble_dataset(problem: SweepProblem, gaps, results, reference, backend, factory,
                      elapsed):
    """The sweep as an :class:`xarray.Dataset`.

    Variables (dims; units):

    * ``peak_frequency``, ``peak_psd``, ``quality_factor`` (floor_gap, x0, mode; Hz, m^2/Hz,
      1): f_p,n, G_W,p,n, Q_n in the box;
    * ``is_maximum`` (floor_gap, x0, mode; bool): the total spectrum has a local maximum
      for the mode (else the mode is masked and the values are those of its own term);
    * ``frequency_shift``, ``psd_shift``, ``quality_factor_shift`` (floor_gap, x0, mode; 1):
      relative differences (box - unbounded) / unbounded (NaN for node modes' PSD);
    * ``unbounded_peak_frequency``, ``unbounded_peak_psd``, ``unbounded_quality_factor``,
      ``unbounded_is_maximum`` (x0, mode): the reference, Sader's blade in unbounded fluid;
    * ``is_node`` (x0, mode; bool): x0 is a node of the mode (not seen, PSD 0);
    * ``natural_frequency`` (mode; Hz): vacuum natural frequencies f_n;
    * ``failed`` (floor_gap; bool): the gap's task raised; its values are NaN.
    """
    import xarray as xr

    n_gap, n_x0, n_modes = gaps.size, len(problem.x0), problem.n_modes
    data = {name: np.full((n_gap, n_x0, n_modes), np.nan) for name in _PEAK_FIELDS}
    is_max = np.zeros((n_gap, n_x0, n_modes), dtype=bool)
    failed = np.zeros(n_gap, dtype=bool)
    for i, r in enumerate(results):
        if r.error is not None:
            failed[i] = True
            continue
        for name in _PEAK_FIELDS:
            data[name][i] = getattr(r, name)
        is_max[i] = r.is_maximum

    dims3, dims2 = ("floor_gap", "x0", "mode"), ("x0", "mode")
    variables = {}
    for name in _PEAK_FIELDS:
        units, long_name = _UNITS[name]
        variables[name] = (dims3, data[name], {"units": units, "long_name": long_name})
    variables["is_maximum"] = (dims3, is_max, {
        "long_name": "the total spectrum has a local maximum for the mode (else: masked, "
                     "values of the mode's own term)"})
    for name in _PEAK_FIELDS:
        short = name.replace("peak_", "")
        variables[f"{short}_shift"] = (dims3, _relative(data[name], reference[name]), {
            "units": "1",
            "long_name": f"relative shift of {name} from the unbounded fluid (Sader blade): "
                         f"(box - unbounded) / unbounded"})
    for name in _PEAK_FIELDS:
        units, long_name = _UNITS[name]
        variables[f"unbounded_{name}"] = (dims2, reference[name], {
            "units": units, "long_name": f"{long_name}; unbounded fluid (Sader blade)"})
    variables["unbounded_is_maximum"] = (dims2, reference["is_maximum"], {
        "long_name": "is_maximum in the unbounded fluid (Sader blade)"})
    variables["is_node"] = (dims2, reference["is_node"], {
        "long_name": "x0 is a node of the mode: not excited, PSD 0"})
    variables["natural_frequency"] = ("mode", problem.beam.natural_frequencies(n_modes), {
        "units": "Hz", "long_name": "natural frequency f_n in vacuum"})
    variables["failed"] = ("floor_gap", failed, {
        "long_name": "the task of this floor gap failed (values NaN; see attrs['failures'])"})

    coords = {
        "floor_gap": ("floor_gap", gaps, {"units": "m", "long_name": "floor gap l_f"}),
        "x0": ("x0", np.array(problem.x0), {
            "units": "1", "long_name": "measurement position normalised by the length"}),
        "mode": ("mode", np.arange(1, n_modes + 1), {"units": "1", "long_name": "mode n"}),
        "floor_gap_over_width": ("floor_gap", gaps / problem.beam.width, {
            "units": "1", "long_name": "l_f / b"}),
    }
    attrs = _provenance(problem, gaps, results, backend, factory, elapsed)
    return xr.Dataset(variables, coords=coords, attrs=attrs)


def _relative(values: np.ndarray, reference: np.ndarray) -> np.ndarray:
    """(values - reference) / reference, NaN where the reference is 0 or not finite."""
    ref = np.broadcast_to(reference, values.shape)
    ok = np.isfinite(ref) & (ref != 0)
    out = np.full(values.shape, np.nan)
    np.divide(values - ref, ref, out=out, where=ok)
    return out


def _provenance(problem, gaps, results, backend, factory, elapsed) -> dict:
    from . import __version__
    from .io import canonical_json

    failures = {repr(float(r.floor_gap)): r.error for r in results if r.error is not None}
    task_warnings = {repr(float(r.floor_gap)): list(r.warnings) for r in results if r.warnings}
    log_spaced = gaps.size > 2 and np.allclose(np.diff(np.log(gaps)),
                                               np.log(gaps[1] / gaps[0]), rtol=1e-6)
    return {
        "title": "hydrofem floor-gap sweep of the multimode thermal noise peaks",
        "conventions": "SI units; relative shifts are (box - unbounded) / unbounded with the "
                       "unbounded reference Sader's blade (hydrofem.hydrodynamics.SaderBlade)",
        "hydrofem_version": __version__,
        "created": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
        "python_version": platform.python_version(),
        "case_name": problem.name,
        "case_source": problem.source,
        "case_json": json.dumps(problem.as_dict(), sort_keys=True),
        "wall_gap_m": problem.wall_gap,
        "section_json": json.dumps(_section_description(problem.section), sort_keys=True),
        "discretisation_json": canonical_json(problem.discretisation),
        "hydrodynamic_model": _factory_description(factory),
        "reference_model": "hydrofem.hydrodynamics.SaderBlade (unbounded fluid)",
        "reynolds_grid": np.asarray(problem.reynolds, dtype=float),
        "temperature_K": problem.temperature,
        "n_modes": problem.n_modes,
        "floor_gap_spacing": "log" if log_spaced else "linear-or-irregular",
        "execution_backend": backend.describe(),
        "elapsed_s": float(elapsed),
        "task_seconds": np.array([r.seconds for r in results], dtype=float),
        "task_cpu_seconds": np.array([r.cpu_seconds for r in results], dtype=float),
        "n_failures": len(failures),
        "failures": json.dumps(failures, sort_keys=True),
        "task_warnings": json.dumps(task_warnings, sort_keys=True),
    }


def _warn_about(ds) -> None:
    """One :class:`SweepWarning` for the failed gaps, one for task warnings (if any)."""
    failures = json.loads(ds.attrs["failures"])
    if failures:
        listing = "; ".join(f"{float(g):.6g} m ({msg})" for g, msg in failures.items())
        warnings.warn(f"{len(failures)} of {ds.sizes['floor_gap']} floor gaps failed and are "
                      f"NaN in the result (details in attrs['failures']): {listing}",
                      SweepWarning, stacklevel=3)
    task_warnings = json.loads(ds.attrs["task_warnings"])
    if task_warnings:
        unique = list(dict.fromkeys(m for msgs in task_warnings.values() for m in msgs))
        warnings.warn(f"the tasks of {len(task_warnings)} floor gaps issued {len(unique)} "
                      f"distinct warning(s) (in attrs['task_warnings']); first: {unique[0]}",
                      SweepWarning, stacklevel=3)


# ============================================================================================
# command line: ``hydrofem sweep`` (wired into hydrofem/cli.py with add_subcommand)
# ============================================================================================
def add_subcommand(subparsers) -> None:
    """Register ``sweep CASE --floor-gaps START:STOP:N [--log] [--x0 X ...]
    [--workers N | --scheduler tcp://HOST:PORT | --dask-local N] [--out DIR]``."""
    from .cli import _add_case_argument, _add_out_argument

    p = subparsers.add_parser(
        "sweep",
        help="peak frequencies, PSDs and Q of every mode against the floor gap (FEM tables)",
        description="Sweep the floor gap: build the FEM Gamma table of every gap (cached), "
                    "compute the noise spectrum at each x0 and record each mode's peak "
                    "frequency, peak PSD, quality factor and their shift from the unbounded "
                    "fluid (Sader blade). Writes sweep.nc and sweep.png into DIR.")
    _add_case_argument(p)
    p.add_argument("--floor-gaps", required=True, metavar="START:STOP:N",
                   help="floor gaps in m: N values from START to STOP, e.g. 1e-6:1e-5:10")
    p.add_argument("--log", action="store_true", help="log-spaced floor gaps (default linear)")
    p.add_argument("--x0", nargs="+", type=float, metavar="X",
                   help="measurement position(s) in (0, 1) (default: the case's x0)")
    backend = p.add_mutually_exclusive_group()
    backend.add_argument("--workers", type=int, metavar="N",
                         help="local worker processes (default: number of CPUs)")
    backend.add_argument("--scheduler", metavar="tcp://HOST:PORT",
                         help="submit to a running dask scheduler")
    backend.add_argument("--dask-local", type=int, metavar="N",
                         help="start a dask LocalCluster of N worker processes")
    p.add_argument("--no-cache", action="store_true", help="do not use the Gamma-table cache")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    _add_out_argument(p)
    p.set_defaults(func=run_sweep_command)


def run_sweep_command(args, model_factory=None) -> int:
    """Handler of ``hydrofem sweep``: compute, then write sweep.nc and sweep.png atomically.

    ``model_factory`` is for tests (a synthetic model instead of the FEM).
    """
    from .case import load_case
    from .io import atomic_output_dir
    from .plotting import plot_sweep

    gaps = floor_gap_grid(args.floor_gaps, log=args.log)
    case = load_case(args.case)
    ds = sweep_floor_gaps(case, gaps, x0=args.x0, workers=args.workers,
                          scheduler=args.scheduler, dask_local=args.dask_local,
                          progress=not args.quiet, model_factory=model_factory,
                          cache=not args.no_cache)
    with atomic_output_dir(args.out) as tmp:
        save_sweep(ds, tmp / SWEEP_FILENAME)
        plot_sweep(ds, tmp / FIGURE_FILENAME)
        written = sorted(p.name for p in tmp.iterdir())
    print(sweep_summary(ds))
    print(f"wrote {len(written)} files to {args.out}: {', '.join(written)}")
    return 0


def sweep_summary(ds, max_modes: int = 3) -> str:
    """A few lines: the backend, failures and the shift of the first modes at the ends."""
    gaps = ds["floor_gap"].values
    lines = [f"floor-gap sweep of case {ds.attrs['case_name']}: {gaps.size} gaps "
             f"{gaps[0]:.4g} .. {gaps[-1]:.4g} m, {ds.attrs['execution_backend']}, "
             f"{ds.attrs['elapsed_s']:.1f} s"]
    for x0 in ds["x0"].values:
        sel = ds.sel(x0=x0)
        lines.append(f"  x0 = {x0:g}: mode, f_p/MHz and Q at the smallest / largest gap "
                     f"(shift vs unbounded)")
        for n in ds["mode"].values[:max_modes]:
            m = sel.sel(mode=n)
            if bool(m["is_node"]):
                lines.append(f"    {n:>2}  node")
                continue
            cells = [f"{m['peak_frequency'].values[j] / 1e6:9.4f} "
                     f"({100 * m['frequency_shift'].values[j]:+.2f} %) "
                     f"Q {m['quality_factor'].values[j]:7.3g}" for j in (0, -1)]
            lines.append(f"    {n:>2}  " + "  /  ".join(cells))
    failures = json.loads(ds.attrs["failures"])
    if failures:
        first = next(iter(failures.values()))
        lines.append(f"  {len(failures)} floor gap(s) FAILED (NaN): "
                     f"{', '.join(f'{float(g):.4g}' for g in failures)} m; first error: {first}")
    return "\n".join(lines)


# ============================================================================================
# synthetic model (tests, benchmarks): no FEM needed
# ============================================================================================
@dataclass(frozen=True)
class SyntheticSqueezeFilmModel:
    """A cheap bounded-box Gamma(Re) with a squeeze film that grows as the floor gap shrinks.

    Gamma = 1 + 0.3 b/l_f + coth(q H_f)/q + coth(q H_w)/q + 8 / (pi H_f^3 q^2),
    q^2 = -i Re, H = 2 l / b: the shear-wave (Couette) response of floor and walls plus the
    lubrication (squeeze-film) damping Gamma''_sq = 8 / (pi Re H_f^3) of a plate near a wall
    (:func:`hydrofem.fem.squeeze_film_damping`). Gamma' and Gamma'' > 0, Gamma'' ~ 1/Re as
    Re -> 0 and ~ Re^-1/2 as Re -> inf, like the FEM in a bounded box.

    Parameters
    ----------
    width, floor_gap, wall_gap : float
        b, l_f and the wall gap in m.
    cost : float, optional
        CPU time per Reynolds number in s, burnt in a busy loop (to benchmark parallel
        speed-ups).
    """

    width: float
    floor_gap: float
    wall_gap: float
    cost: float = 0.0

    def gamma(self, reynolds) -> np.ndarray:
        re = np.atleast_1d(np.asarray(reynolds, dtype=float))
        _busy(self.cost * re.size)
        q2 = -1j * re
        q = np.sqrt(q2)
        h_floor, h_wall = 2 * self.floor_gap / self.width, 2 * self.wall_gap / self.width
        squeeze = 8.0 / (np.pi * h_floor**3) / q2
        return (1.0 + 0.3 * self.width / self.floor_gap + _coth_over_q(q, h_floor)
                + _coth_over_q(q, h_wall) + squeeze)


@dataclass(frozen=True)
class SyntheticSqueezeFilmFactory:
    """Picklable ``model_factory`` of :class:`SyntheticSqueezeFilmModel`.

    Parameters
    ----------
    cost : float, optional
        Busy CPU time per Reynolds number in s.
    fail_gaps : tuple of float, optional
        Floor gaps (m) for which the factory raises ``ValueError`` (to test failures).
    """

    cost: float = 0.0
    fail_gaps: tuple = ()

    def __call__(self, section, box, **_discretisation) -> SyntheticSqueezeFilmModel:
        if any(math.isclose(box.floor_gap, g, rel_tol=1e-12) for g in self.fail_gaps):
            raise ValueError(f"synthetic failure at floor_gap={box.floor_gap!r} m")
        return SyntheticSqueezeFilmModel(section.width, box.floor_gap, box.wall_gap, self.cost)


def _coth_over_q(q: np.ndarray, h: float) -> np.ndarray:
    """coth(q h) / q, without overflow (e^{-2 q h} <= 1 since Re q > 0)."""
    e = np.exp(-2.0 * q * h)
    return (1.0 + e) / ((1.0 - e) * q)


def _busy(seconds: float) -> None:
    """Burn ``seconds`` of this process's CPU time (a sleep, or a wall-clock loop, would not
    need a core of its own and would fake parallel speed-ups on a busy machine)."""
    end = time.process_time() + seconds
    x = 0.0
    while time.process_time() < end:
        x += math.sqrt(x + 1.0)

