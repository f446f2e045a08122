"""One execution layer for independent tasks: in-process, local processes or dask.

:func:`run` applies a function to a list of tasks on a :class:`Backend` and returns one
:class:`Outcome` per task, in task order, whatever the backend:

* ``"serial"``: in this process, one task after the other;
* ``"processes"``: a :class:`concurrent.futures.ProcessPoolExecutor` of ``workers`` processes
  started with :func:`pool_context` and the one-thread environment :data:`WORKER_ENVIRONMENT`;
* ``"dask-local"``: a temporary :class:`dask.distributed.LocalCluster` of ``workers``
  single-threaded worker processes;
* ``"dask"``: an existing dask cluster, reached at ``address`` (``tcp://HOST:PORT``).

dask is optional (``pip install hydrofem[dask]``) and imported only when asked for. The
results do not depend on the backend: bit for bit with a deterministic task; with NGSolve to
the FEM's own reproducibility (~1e-14 relative, last bits differ between fresh processes).

A task that raises does not stop the others: its Outcome carries the error text (and the
exception itself where it survives the trip from the worker); the caller decides what a
failure means. Warnings issued inside a task are recorded in its Outcome, not shown (in worker
processes they would be lost, in a loop of thousands of solves they would repeat);
:func:`reissue_warnings` shows them once per category for a whole job. A task may call
:func:`report_progress` to advance the progress bar in finer units than whole tasks.
"""

from __future__ import annotations

import contextlib
import math
import multiprocessing
import os
import pickle
import queue as _queue
import re
import signal
import sys
import time
import warnings
from collections.abc import Callable, Generator, Iterator, Mapping
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import dataclass

from ..errors import SchedulerConnectionError
from .deprecation import deprecated_keywords
from .progress import Progress, report_progress, reporting, validated_weights
from .validation import require_count

__all__ = [
    "BACKEND_KINDS",
    "EXECUTION_KEYWORDS",
    "SCHEDULER_TIMEOUT",
    "WORKER_ENVIRONMENT",
    "Backend",
    "Execution",
    "Outcome",
    "choose_backend",
    "execution_from",
    "format_error",
    "pool_context",
    "reissue_warnings",
    "report_progress",
    "run",
]

#: Seconds to wait for an existing dask scheduler before giving up.
SCHEDULER_TIMEOUT = 5.0

#: Environment of the local worker processes (variables the user has set are kept): one
#: OpenMP/BLAS thread per process, as dask's nanny does, since the tasks are the parallelism.
#: (Multi-threaded OpenBLAS in the FEM's umfpack fallback was measured 5-8x slower on a loaded
#: 2-core machine.)
WORKER_ENVIRONMENT = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1",
                      "MKL_NUM_THREADS": "1"}

#: The values of :attr:`Backend.kind`.
BACKEND_KINDS = ("serial", "processes", "dask-local", "dask")

_ADDRESS = re.compile(r"(tcp|tls|ws|wss)://[^\s:/]+:\d{1,5}")


# --------------------------------------------------------------------------------------------
# backends
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Backend:
    """How to run tasks.

    Parameters
    ----------
    kind : {"serial", "processes", "dask-local", "dask"}
        See the module docstring.
    workers : int, optional
        Processes of ``"processes"`` and ``"dask-local"`` (>= 1; default 1).
    address : str, optional
        Scheduler address of ``"dask"``, e.g. ``"tcp://10.0.0.1:8786"``.
    """

    kind: str
    workers: int = 1
    address: str = ""

    def __post_init__(self):
        if self.kind not in BACKEND_KINDS:
            raise ValueError(f"backend kind must be one of {', '.join(BACKEND_KINDS)}, "
                             f"got {self.kind!r}")
        object.__setattr__(self, "workers", require_count("workers", self.workers))
        if self.kind == "dask" and not self.address:
            raise ValueError("a 'dask' backend needs the scheduler address, e.g. "
                             "tcp://HOST:PORT")

    def describe(self) -> str:
        """One line for provenance records, e.g. ``"local processes (..., workers=4)"``."""
        if self.kind == "serial":
            return "serial (in-process)"
        if self.kind == "processes":
            return f"local processes (ProcessPoolExecutor, workers={self.workers})"
        if self.kind == "dask-local":
            return f"dask LocalCluster (n_workers={self.workers}, threads_per_worker=1)"
        return f"dask scheduler {self.address}"


def choose_backend(*, workers=None, scheduler=None, dask_local=None,
                   n_tasks: int | None = None) -> Backend:
    """The backend selected by at most one of ``workers``, ``scheduler``, ``dask_local``.

    Parameters
    ----------
    workers : int, optional
        Local processes (>= 1); default ``os.cpu_count()``. Capped by ``n_tasks`` when given;
        one process means ``Backend("serial")`` (no pool).
    scheduler : str, optional
        Address ``tcp://HOST:PORT`` (or tls/ws/wss) of a running dask scheduler.
    dask_local : int, optional
        Single-threaded worker processes of a temporary dask LocalCluster (>= 1).
    n_tasks : int, optional
        Number of tasks to run.

    Raises
    ------
    ValueError
        More than one option given, a malformed address, or a count < 1.
    """
    given = [name for name, v in (("workers", workers), ("scheduler", scheduler),
                                  ("dask_local", dask_local)) if v is not None]
    if len(given) > 1:
        raise ValueError(f"give at most one of workers, scheduler, dask_local; got "
                         f"{', '.join(given)}")
    if scheduler is not None:
        if not isinstance(scheduler, str) or not _ADDRESS.fullmatch(scheduler.strip()):
            raise ValueError(f"scheduler must be an address like tcp://HOST:PORT, "
                             f"got {scheduler!r}")
        return Backend("dask", address=scheduler.strip())
    if dask_local is not None:
        return Backend("dask-local", workers=require_count("dask_local", dask_local))
    n = require_count("workers", workers) if workers is not None else (os.cpu_count() or 1)
    if n_tasks is not None:
        n = min(n, n_tasks)
    return Backend("serial") if n <= 1 else Backend("processes", workers=n)


@dataclass(frozen=True)
class Execution:
    """Where and how a job's independent tasks run, and whether it shows progress bars.

    One object for :func:`hydrofem.solve`, :func:`hydrofem.sweep_floor_gaps` and
    :func:`hydrofem.run_case` (as capytaine's ``BEMSolver(engine=...)``). Give at most one of
    ``workers``, ``scheduler``, ``dask_local`` and ``backend``; none: local processes, one per
    core (:func:`choose_backend`).

    Parameters
    ----------
    workers : int, optional
        Local processes (>= 1); 1 runs in-process.
    scheduler : str, optional
        Address ``tcp://HOST:PORT`` (or tls/ws/wss) of a running dask scheduler.
    dask_local : int, optional
        Single-threaded worker processes of a temporary dask LocalCluster (>= 1).
    progress : bool, optional
        tqdm progress bars (default True).
    backend : Backend, optional
        An explicit backend instead of the three options above.

    Raises
    ------
    ValueError
        More than one backend option, a malformed address, a count < 1 or a non-bool
        ``progress``.
    """

    workers: int | None = None
    scheduler: str | None = None
    dask_local: int | None = None
    progress: bool = True
    backend: Backend | None = None

    def __post_init__(self):
        if not isinstance(self.progress, bool):
            raise ValueError(f"progress must be True or False, got {self.progress!r}")
        if self.backend is None:
            self.backend_for()  # validates the options now, before any work
            return
        if not isinstance(self.backend, Backend):
            raise ValueError(f"backend must be a hydrofem.utils.parallel.Backend, "
                             f"got {self.backend!r}")
        if any(v is not None for v in (self.workers, self.scheduler, self.dask_local)):
            raise ValueError("give either backend or one of workers, scheduler, dask_local")

    def backend_for(self, n_tasks: int | None = None) -> Backend:
        """The :class:`Backend` to run ``n_tasks`` tasks on (see :func:`choose_backend`)."""
        if self.backend is not None:
            return self.backend
        return choose_backend(workers=self.workers, scheduler=self.scheduler,
                              dask_local=self.dask_local, n_tasks=n_tasks)


#: The keywords that :class:`Execution` groups, as older signatures took them one by one.
EXECUTION_KEYWORDS = ("workers", "scheduler", "dask_local", "progress", "backend")


def execution_from(execution: Execution | None, deprecated: Mapping, where: str) -> Execution:
    """The :class:`Execution` of a call: ``execution``, or one built from the deprecated
    keywords of :data:`EXECUTION_KEYWORDS` (with a DeprecationWarning), or the default.

    Raises
    ------
    ValueError
        ``execution`` is not an Execution, or it is given with deprecated keywords.
    TypeError
        A keyword outside :data:`EXECUTION_KEYWORDS`.
    """
    if execution is not None and not isinstance(execution, Execution):
        raise ValueError(f"execution must be a hydrofem.Execution, got {execution!r}")
    old = deprecated_keywords(
        where, deprecated, EXECUTION_KEYWORDS,
        f"execution=hydrofem.Execution({', '.join(f'{k}=...' for k in deprecated)})",
        execution is not None, stacklevel=4)
    if old:
        return Execution(**old)
    return Execution() if execution is None else execution


def pool_context():
    """Multiprocessing context for the local process pools.

    ``fork`` on Linux as long as NGSolve has not been imported in this process: the workers
    start in milliseconds and user scripts need no ``if __name__ == "__main__":`` guard. Once
    NGSolve is loaded the parent may hold its (OpenMP/TaskManager) threads, and forking a
    multi-threaded process can deadlock, so ``spawn`` is used then (and on other platforms).
    """
    if sys.platform.startswith("linux") and "ngsolve" not in sys.modules:
        return multiprocessing.get_context("fork")
    return multiprocessing.get_context("spawn")


# --------------------------------------------------------------------------------------------
# outcomes and warnings
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Outcome:
    """What became of one task.

    Parameters
    ----------
    value : object
        The task's return value (None if it failed).
    error : str or None
        ``"TypeName: message"`` (whitespace folded) if the task failed, else None. Also set
        when the backend failed the task (crashed worker, unpicklable task, ...).
    exception : BaseException or None
        The original exception, where it could be kept (always in-process; from a worker if
        it pickles).
    warnings : tuple of (category, message)
        Warnings issued inside the task, in order, repeats included.
    seconds, cpu_seconds : float
        Wall time and process CPU time of the task in s (NaN if the backend failed it).
    """

    value: object = None
    error: str | None = None
    exception: BaseException | None = None
    warnings: tuple = ()
    seconds: float = math.nan
    cpu_seconds: float = math.nan


def format_error(exc: BaseException) -> str:
    """``"TypeName: message"`` with the message's whitespace folded to single spaces."""
    text = " ".join(str(exc).split()) or "(no message)"
    return f"{type(exc).__name__}: {text}"


def reissue_warnings(recorded, label: str, stacklevel: int = 3) -> None:
    """Show recorded warnings once per category for a whole job, counting the repeats.

    Parameters
    ----------
    recorded : iterable of (category, message)
        E.g. the concatenated :attr:`Outcome.warnings` of a job's tasks.
    label : str
        Names the job in the suffix ``" [LABEL: N similar warning(s) not shown]"``.
    stacklevel : int, optional
        As for :func:`warnings.warn`; the default 3 points at the caller's caller.
    """
    by_category: dict = {}
    for category, message in recorded:
        by_category.setdefault(category, []).append(message)
    for category, messages in by_category.items():
        more = len(messages) - 1
        suffix = f" [{label}: {more} similar warning(s) not shown]" if more else ""
        warnings.warn(messages[0] + suffix, category, stacklevel=stacklevel)


def _execute(func: Callable, task, portable: bool = False) -> Outcome:
    """``func(task)`` with its warnings recorded, exceptions caught and time measured.

    ``portable``: the Outcome goes back from another process, so keep the exception only if
    it survives pickling (an exception that cannot be unpickled would break the pool).
    """
    t0, cpu0 = time.perf_counter(), time.process_time()
    value = error = exception = None
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            value = func(task)
        except Exception as exc:  # noqa: BLE001 - a failed task is an Outcome, not a crash
            error, exception = format_error(exc), exc
    seconds, cpu_seconds = time.perf_counter() - t0, time.process_time() - cpu0
    if portable and exception is not None and not _survives_pickling(exception):
        exception = None
    recorded = tuple((w.category, str(w.message)) for w in caught)
    return Outcome(value, error, exception, recorded, seconds, cpu_seconds)


def _survives_pickling(obj) -> bool:
    try:
        return pickle.loads(pickle.dumps(obj)) is not None
    except Exception:  # noqa: BLE001 - any failure means: do not send it
        return False


def _result_or_failure(future) -> Outcome:
    """The future's Outcome, or a failure Outcome if the backend itself failed."""
    try:
        return future.result()
    except Exception as exc:  # noqa: BLE001 - recorded per task, the job goes on
        return Outcome(error=format_error(exc), exception=exc)


# --------------------------------------------------------------------------------------------
# progress
# --------------------------------------------------------------------------------------------
#: In a local worker process: the queue to the parent's progress bar (set by the initializer).
_worker_queue = None


# --------------------------------------------------------------------------------------------
# running
# --------------------------------------------------------------------------------------------
def run(func: Callable, tasks, backend: Backend, *, progress: bool = True, desc: str = "",
        unit: str = "task", weights=None) -> list[Outcome]:
    """Run ``func(task)`` for every task on ``backend``; Outcomes in task order.

    Parameters
    ----------
    func : callable
        ``func(task) -> value``. Must be picklable (a module-level function) for the process
        and dask backends, and so must the tasks and the values.
    tasks : iterable
        The tasks.
    backend : Backend
        Where to run them (see :func:`choose_backend`).
    progress : bool, optional
        Show a tqdm progress bar (default True).
    desc, unit : str, optional
        Label and unit of the bar.
    weights : sequence of float, optional
        Units of the bar per task (default 1 each): the bar's total is their sum. A task
        advances the bar with :func:`report_progress` (in-process directly, from local worker
        processes through a queue, not from dask workers); when a task completes, the bar is
        topped up to its full weight.

    Returns
    -------
    list of Outcome
        One per task, in task order. A task that raised, whose worker crashed or that could
        not be sent to a worker is an Outcome with ``error`` set; ``run`` does not raise for
        task failures.

    Raises
    ------
    ValueError
        ``backend`` is not a Backend, or bad ``weights``.
    SchedulerConnectionError
        The ``"dask"`` scheduler cannot be reached within :data:`SCHEDULER_TIMEOUT` s.
    ImportError
        A dask backend is asked for but dask.distributed is not installed.
    """
    if not isinstance(backend, Backend):
        raise ValueError(f"backend must be a hydrofem.utils.parallel.Backend (see choose_backend), "
                         f"got {backend!r}")
    tasks = list(tasks)
    tracker = Progress(validated_weights(weights, len(tasks)), progress, desc, unit)
    outcomes: list = [None] * len(tasks)
    if not tasks:
        return outcomes
    with contextlib.ExitStack() as stack:
        completed = _start(func, tasks, backend, tracker, stack)  # dask connects (or fails) here
        stack.enter_context(contextlib.closing(completed))  # stops the workers on any exit
        stack.enter_context(tracker)
        for i, outcome in completed:
            outcomes[i] = outcome
            tracker.finish(i)
    return outcomes


def _start(func, tasks, backend: Backend, tracker: Progress, stack) -> Generator:
    """Iterator of (task index, Outcome) in completion order."""
    if backend.kind == "serial":
        return _completed_serial(func, tasks, tracker)
    if backend.kind == "processes":
        return _completed_processes(func, tasks, min(backend.workers, len(tasks)), tracker)
    distributed = _import_distributed()
    client = stack.enter_context(_dask_client(distributed, backend))
    return _completed_dask(func, tasks, distributed, client)


def _completed_serial(func, tasks, tracker: Progress) -> Iterator[tuple[int, Outcome]]:
    for i, task in enumerate(tasks):
        with reporting(lambda n, i=i: tracker.advance(i, n)):
            outcome = _execute(func, task)
        yield i, outcome


def _init_worker(progress_queue) -> None:
    """Worker set-up: the progress queue; signals left to the parent, which stops the pool
    (SIGINT ignored: a Ctrl-C reaches the whole process group, the parent handles it;
    SIGTERM default); on Linux the worker also dies with its parent, even a killed one."""
    global _worker_queue
    _worker_queue = progress_queue
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    _die_with_parent()


def _die_with_parent() -> None:
    """Linux: SIGTERM this process when its parent exits (prctl PR_SET_PDEATHSIG)."""
    if not sys.platform.startswith("linux"):
        return
    try:
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG = 1
    except (OSError, AttributeError):  # pragma: no cover - no libc: the parent still stops us
        return
    if os.getppid() == 1:  # the parent died before prctl
        os._exit(1)


def _stop_workers(pool: ProcessPoolExecutor) -> None:
    """Terminate the pool's worker processes now (their running tasks are abandoned)."""
    processes = list((getattr(pool, "_processes", None) or {}).values())
    for process in processes:
        with contextlib.suppress(Exception):
            process.terminate()
    for process in processes:
        with contextlib.suppress(Exception):
            process.join(timeout=5)
            if process.is_alive():
                process.kill()


def _execute_in_worker(func, task, index: int) -> Outcome:
    """:func:`_execute` in a worker process, forwarding progress to the parent if it listens."""
    q = _worker_queue
    reporter = None if q is None else (lambda n: q.put((index, n)))
    with reporting(reporter):
        return _execute(func, task, portable=True)


def _completed_processes(func, tasks, workers: int,
                         tracker: Progress) -> Iterator[tuple[int, Outcome]]:
    """Run in :func:`pool_context` worker processes, started (at the submissions) inside
    :func:`_environment`, so that they inherit :data:`WORKER_ENVIRONMENT`."""
    ctx = pool_context()
    progress_queue = ctx.Queue()
    pool = ProcessPoolExecutor(workers, mp_context=ctx, initializer=_init_worker,
                               initargs=(progress_queue,))
    pending: dict = {}
    try:
        with _environment(WORKER_ENVIRONMENT):
            pending = {pool.submit(_execute_in_worker, func, t, i): i
                       for i, t in enumerate(tasks)}
        while pending:
            done, _ = wait(pending, timeout=0.1, return_when=FIRST_COMPLETED)
            _drain(progress_queue, tracker)
            for future in done:
                yield pending.pop(future), _result_or_failure(future)
    except BaseException:  # KeyboardInterrupt, SIGTERM (hydrofem.cli), a closed generator
        if pending:
            _stop_workers(pool)
        raise
    finally:
        pool.shutdown(wait=True, cancel_futures=True)
        progress_queue.close()


def _drain(progress_queue, tracker: Progress) -> None:
    while True:
        try:
            i, n = progress_queue.get_nowait()
        except (_queue.Empty, OSError, ValueError):
            return
        tracker.advance(i, n)


@contextlib.contextmanager
def _environment(values: Mapping[str, str]):
    """Set environment variables that are not set yet; restore on exit."""
    added = [k for k in values if k not in os.environ]
    os.environ.update({k: values[k] for k in added})
    try:
        yield
    finally:
        for k in added:
            os.environ.pop(k, None)


def _completed_dask(func, tasks, distributed, client) -> Iterator[tuple[int, Outcome]]:
    run_id = os.urandom(4).hex()
    futures = {client.submit(_execute_in_worker, func, t, i, key=f"hydrofem-{run_id}-{i}"): i
               for i, t in enumerate(tasks)}
    try:
        for future in distributed.as_completed(list(futures)):
            yield futures[future], _result_or_failure(future)
    finally:
        client.cancel(list(futures))


def _import_distributed():
    try:
        import distributed
    except ImportError as exc:
        raise ImportError(f"scheduler= and dask_local= need dask.distributed, which is not "
                          f"installed ({exc}); pip install 'hydrofem[dask]'") from None
    return distributed


@contextlib.contextmanager
def _dask_client(distributed, backend: Backend):
    """A Client on a fresh LocalCluster, or connected to ``backend.address``; closed on exit."""
    if backend.kind == "dask-local":
        with distributed.LocalCluster(n_workers=backend.workers, threads_per_worker=1,
                                      processes=True, dashboard_address=None) as cluster, \
                distributed.Client(cluster) as client:
            yield client
        return
    try:
        client = distributed.Client(backend.address, timeout=f"{SCHEDULER_TIMEOUT:g}s")
    except (OSError, TimeoutError) as exc:
        raise SchedulerConnectionError(
            f"cannot connect to the dask scheduler at {backend.address} within "
            f"{SCHEDULER_TIMEOUT:g} s ({type(exc).__name__}: {exc}); is it running?"
        ) from None
    with client:
        yield client


def serial_blas():
    """Context manager: BLAS limited to one thread in this process (``threadpoolctl``).

    The dense algebra of hydrofem is small (reduced models r ~ 300; cosine sums and modal
    matrices a few hundred by a few thousand): threads gain nothing there, and on a shared
    2-core machine OpenBLAS's spinning threads made it 5-30x slower (QR and eigen-decompositions
    of the reduced models 20x; cosine sums 0.03 s -> 0.4-0.9 s, validation/benchmark_reproduce.py).
    The table builds run one process per core already.
    """
    from threadpoolctl import threadpool_limits

    return threadpool_limits(limits=1, user_api="blas")
