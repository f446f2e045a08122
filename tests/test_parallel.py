"""Tests of hydrofem.utils.parallel: one execution layer, the same Outcomes on every backend."""

from __future__ import annotations

import importlib.util
import os
import sys
import threading
import time
import warnings

import pytest

from hydrofem.errors import SchedulerConnectionError
from hydrofem.utils import parallel
from hydrofem.utils.parallel import Backend, Outcome, choose_backend, run

HAS_DASK = importlib.util.find_spec("distributed") is not None
needs_dask = pytest.mark.skipif(not HAS_DASK, reason="dask.distributed is not installed")

QUIET = dict(progress=False)
SERIAL, PROCESSES = Backend("serial"), Backend("processes", workers=2)


# --------------------------------------------------------------------------------------------
# tiny tasks (module level: picklable by reference)
# --------------------------------------------------------------------------------------------
def square(x):
    return x * x


def fail_on_three(x):
    if x == 3:
        raise ValueError(f"bad   task\n{x}")
    return x


def warn_twice(x):
    warnings.warn(f"warning {x}", RuntimeWarning, stacklevel=2)
    warnings.warn(f"note {x}", UserWarning, stacklevel=2)
    return x


def report_units(n):
    for _ in range(n + 5):  # more than its weight: capped
        parallel.report_progress(1)
    return n


def environment(_):
    return {k: os.environ.get(k) for k in parallel.WORKER_ENVIRONMENT}


class UnpicklableError(Exception):
    def __init__(self, a, b):
        super().__init__(f"{a}/{b}")
        self.lock = threading.Lock()  # cannot be pickled


def raise_unpicklable(_):
    raise UnpicklableError(1, 2)


def exit_process(x):
    if x == 1:
        os._exit(3)
    time.sleep(0.5)
    return x


def values(outcomes):
    return [o.value for o in outcomes]


# --------------------------------------------------------------------------------------------
# results
# --------------------------------------------------------------------------------------------
@pytest.mark.parametrize("backend", [SERIAL, PROCESSES, Backend("processes", workers=5)])
def test_results_in_task_order(backend):
    tasks = list(range(9, -1, -1))
    outcomes = run(square, tasks, backend, **QUIET)
    assert values(outcomes) == [t * t for t in tasks]
    assert all(isinstance(o, Outcome) and o.error is None for o in outcomes)
    assert all(o.seconds >= 0 and o.cpu_seconds >= 0 for o in outcomes)
    assert run(square, [], backend, **QUIET) == []


@pytest.mark.parametrize("backend", [SERIAL, PROCESSES])
def test_failure_is_an_outcome_with_error_and_exception(backend):
    outcomes = run(fail_on_three, range(5), backend, **QUIET)
    assert values(outcomes) == [0, 1, 2, None, 4]
    bad = outcomes[3]
    assert bad.error == "ValueError: bad task 3"  # whitespace folded
    assert isinstance(bad.exception, ValueError) and str(bad.exception) == "bad   task\n3"
    assert all(o.exception is None for o in outcomes if o is not bad)


def test_unpicklable_exception_keeps_the_error_text():
    serial, processes = (run(raise_unpicklable, [0], b, **QUIET)[0] for b in (SERIAL, PROCESSES))
    assert serial.error == processes.error == "UnpicklableError: 1/2"
    assert isinstance(serial.exception, UnpicklableError)
    assert processes.exception is None  # could not come back from the worker


def test_backend_failures_are_outcomes():
    unpicklable = run(lambda x: x, [1, 2], PROCESSES, **QUIET)
    assert all(o.error and o.value is None for o in unpicklable)
    crashed = run(exit_process, [0, 1], PROCESSES, **QUIET)
    assert crashed[1].error.startswith("BrokenProcessPool")
    assert isinstance(crashed[1].exception, Exception) and crashed[1].seconds != crashed[1].seconds


@pytest.mark.parametrize("backend", [SERIAL, PROCESSES])
def test_warnings_are_recorded_not_shown(backend):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        outcomes = run(warn_twice, [1, 2], backend, **QUIET)
    assert caught == []
    assert outcomes[1].warnings == ((RuntimeWarning, "warning 2"), (UserWarning, "note 2"))


def test_reissue_warnings_once_per_category():
    recorded = [(RuntimeWarning, "a"), (UserWarning, "u"), (RuntimeWarning, "b"),
                (RuntimeWarning, "c")]

    def job():  # reissues for its caller
        parallel.reissue_warnings(recorded, "job x")

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        job()
    assert [(w.category, str(w.message)) for w in caught] == [
        (RuntimeWarning, "a [job x: 2 similar warning(s) not shown]"), (UserWarning, "u")]
    assert caught[0].filename == __file__  # stacklevel: the caller's caller


def test_worker_environment(monkeypatch):
    monkeypatch.delenv("OMP_NUM_THREADS", raising=False)
    monkeypatch.delenv("OPENBLAS_NUM_THREADS", raising=False)
    monkeypatch.setenv("MKL_NUM_THREADS", "3")  # set by the user: kept
    env = run(environment, [0, 1], PROCESSES, **QUIET)[0].value
    assert env == {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "3"}
    assert "OMP_NUM_THREADS" not in os.environ  # restored in this process
    assert run(environment, [0], SERIAL, **QUIET)[0].value["OMP_NUM_THREADS"] is None


# --------------------------------------------------------------------------------------------
# progress
# --------------------------------------------------------------------------------------------
def test_no_progress_bar_when_stderr_is_not_a_terminal(capsys, monkeypatch):
    monkeypatch.setattr(sys.stderr, "isatty", lambda: False, raising=False)  # a log file
    assert values(run(report_units, [1, 2], SERIAL, desc="units", weights=[1, 2])) == [1, 2]
    assert "\r" not in capsys.readouterr().err


@pytest.mark.parametrize("backend", [SERIAL, PROCESSES])
def test_progress_total_is_the_sum_of_weights(backend, capsys, monkeypatch):
    monkeypatch.setattr(sys.stderr, "isatty", lambda: True, raising=False)  # a terminal
    weights = [1, 2, 3, 4]
    outcomes = run(report_units, weights, backend, desc="units", unit="solve", weights=weights)
    assert values(outcomes) == weights
    err = capsys.readouterr().err
    assert "units" in err and "10/10" in err and "11/10" not in err
    parallel.report_progress(3)  # outside a run: a no-op
    run(square, [1, 2, 3], backend, desc="plain")
    assert "3/3" in capsys.readouterr().err


def test_bad_weights_and_backend():
    with pytest.raises(ValueError, match="one number per task"):
        run(square, [1, 2], SERIAL, weights=[1])
    with pytest.raises(ValueError, match="weights"):
        run(square, [1], SERIAL, weights=[-1])
    with pytest.raises(ValueError, match="backend"):
        run(square, [1], "serial")
    with pytest.raises(ValueError, match="kind"):
        Backend("threads")
    with pytest.raises(ValueError, match="workers"):
        Backend("processes", workers=0)
    with pytest.raises(ValueError, match="address"):
        Backend("dask")


# --------------------------------------------------------------------------------------------
# choosing a backend
# --------------------------------------------------------------------------------------------
@pytest.mark.parametrize("kwargs, match", [
    (dict(workers=2, dask_local=2), "at most one"),
    (dict(workers=1, scheduler="tcp://127.0.0.1:8786"), "at most one"),
    (dict(scheduler="127.0.0.1:8786"), "tcp://HOST:PORT"),
    (dict(scheduler="tcp://host"), "tcp://HOST:PORT"),
    (dict(workers=0), "workers"),
    (dict(dask_local=0), "dask_local"),
])
def test_bad_backend_options_raise_value_error(kwargs, match):
    with pytest.raises(ValueError, match=match):
        choose_backend(**kwargs)


def test_choose_backend_rules():
    assert choose_backend(workers=1) == SERIAL
    assert choose_backend(workers=8, n_tasks=3) == Backend("processes", workers=3)
    assert choose_backend(workers=8, n_tasks=1) == SERIAL
    cpus = os.cpu_count() or 1
    assert choose_backend(n_tasks=10**6) == (SERIAL if cpus == 1 else Backend("processes", cpus))
    assert choose_backend(dask_local=3, n_tasks=1) == Backend("dask-local", workers=3)
    remote = choose_backend(scheduler=" tcp://10.0.0.1:8786 ")
    assert remote == Backend("dask", address="tcp://10.0.0.1:8786")
    assert SERIAL.describe() == "serial (in-process)"
    assert PROCESSES.describe() == "local processes (ProcessPoolExecutor, workers=2)"
    assert Backend("dask-local", 2).describe() == \
        "dask LocalCluster (n_workers=2, threads_per_worker=1)"
    assert remote.describe() == "dask scheduler tcp://10.0.0.1:8786"


def test_pool_context_forks_only_without_ngsolve():
    import sys

    method = parallel.pool_context().get_start_method()
    if sys.platform.startswith("linux") and "ngsolve" not in sys.modules:
        assert method == "fork"
    else:
        assert method == "spawn"


# --------------------------------------------------------------------------------------------
# dask
# --------------------------------------------------------------------------------------------
@needs_dask
def test_dask_local_equals_serial():
    backend = Backend("dask-local", workers=2)
    tasks = list(range(6))
    outcomes = run(fail_on_three, tasks, backend, **QUIET)
    assert values(outcomes) == values(run(fail_on_three, tasks, SERIAL, **QUIET))
    assert outcomes[3].error == "ValueError: bad task 3"
    assert isinstance(outcomes[3].exception, ValueError)
    warned = run(warn_twice, [7], backend, **QUIET)[0]
    assert warned.warnings == ((RuntimeWarning, "warning 7"), (UserWarning, "note 7"))


@needs_dask
def test_unreachable_scheduler_fails_fast():
    t0 = time.perf_counter()
    with pytest.raises(SchedulerConnectionError, match="tcp://127.0.0.1:1") as info:
        run(square, [1, 2], choose_backend(scheduler="tcp://127.0.0.1:1"), **QUIET)
    assert time.perf_counter() - t0 < 10.0
    assert isinstance(info.value, ValueError) and isinstance(info.value, ConnectionError)


def test_missing_dask_is_an_import_error_with_the_hint(monkeypatch):
    import builtins

    real_import = builtins.__import__

    def no_distributed(name, *args, **kwargs):
        if name == "distributed" or name.startswith("distributed."):
            raise ImportError("No module named 'distributed'")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_distributed)
    with pytest.raises(ImportError, match=r"pip install 'hydrofem\[dask\]'"):
        run(square, [1], Backend("dask-local", workers=1), **QUIET)
