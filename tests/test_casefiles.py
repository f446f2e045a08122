"""The report's case files written in forked processes (hydrofem.report.casefiles) and the
unbounded reference shared between the 2D and axial runs of a case (study.shared_reference),
each against the plain path."""

from __future__ import annotations

import dataclasses
import os
import subprocess
import sys

import numpy as np
import pytest

import hydrofem.report.casefiles
import hydrofem.study
from hydrofem.report.casefiles import CaseFiles
from hydrofem.report.reproduce import AXIAL_HYDRODYNAMICS, paper_cases, reproduce
from hydrofem.results import run_case
from hydrofem.study import shared_reference
from hydrofem.testing import SyntheticSqueezeFilmFactory

FACTORY = SyntheticSqueezeFilmFactory(axial=1.0)


@pytest.fixture(scope="module")
def air(tmp_path_factory):
    case = dataclasses.replace(paper_cases()[0], n_modes=3, n_frequencies=400,
                               floor_gaps=(10e-6,))  # coarse: the files, not the physics
    return case, run_case(case, progress=False, workers=1, model_factory=FACTORY, cache=False)


def _in_process(air, tmp_path, key, name):
    """The files of case ``key`` written in this process into ``tmp_path / "here"``, and a new
    empty directory ``tmp_path / name``: (results, here, that directory, {key: names})."""
    _, results = air
    here, there = tmp_path / "here", tmp_path / name
    here.mkdir()
    there.mkdir()
    with CaseFiles(here, workers=0) as files:
        files.submit(key, results)
        return results, here, there, files.finish()


def _rerun_where_fork_is_used(request) -> bool:
    """True if this test was run (and passed) in a fresh interpreter instead: once an earlier
    test has loaded NGSolve, this process no longer forks (hydrofem.parallel.pool_context), and
    the test would only see the in-process path."""
    from hydrofem.parallel import pool_context

    if pool_context().get_start_method() == "fork":
        return False
    if os.environ.get("HYDROFEM_TEST_FRESH"):
        pytest.fail("a fresh interpreter does not fork either")
    proc = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider",
                           request.node.nodeid], cwd=request.config.rootpath,
                          env={**os.environ, "HYDROFEM_TEST_FRESH": "1"},
                          capture_output=True, text=True)
    assert proc.returncode == 0, proc.stdout[-4000:] + proc.stderr[-2000:]
    assert "1 passed" in proc.stdout
    return True


def _submit_a_and_b(files, results) -> None:
    """The same results as two cases, "a" then "b"."""
    files.submit("a", results)
    files.submit("b", results)


def _assert_same_files(names, here, there):
    for name in names:
        if not name.endswith(".nc"):  # figures and summaries byte for byte (netCDF: timestamps)
            assert (there / name).read_bytes() == (here / name).read_bytes(), name


def test_forked_case_files_equal_those_written_in_process(air, tmp_path, request):
    if _rerun_where_fork_is_used(request):
        return
    results, here, forked, plain = _in_process(air, tmp_path, "a", "forked")
    with CaseFiles(forked, workers=2) as files:
        _submit_a_and_b(files, results)
        written = files.finish()
    assert list(written) == ["a", "b"] and written["a"] == plain["a"]
    assert written["b"] == [n.replace("a_", "b_", 1) for n in plain["a"]]
    assert any(n.endswith(".png") for n in plain["a"]) and "a_results.nc" in plain["a"]
    _assert_same_files(plain["a"], here, forked)
    assert sorted(p.name for p in forked.iterdir()) == sorted(written["a"] + written["b"])


def test_the_last_case_split_over_two_processes_writes_the_same_files(air, tmp_path, request):
    """While the caller computes one process at a time (the caller keeps a core); in finish
    a case left alone with two free slots is written in two halves (PARTS), with the same
    files and names in the same order as in one process."""
    if _rerun_where_fork_is_used(request):
        return
    results, here, split, plain = _in_process(air, tmp_path, "b", "split")
    with CaseFiles(split, workers=2) as files:
        _submit_a_and_b(files, results)
        assert len(files._running) == 1 and len(files._pending) == 1  # one while computing
        for _, proc in list(files._running.values()):
            proc.join()  # "a" done: "b" is alone with two free slots in finish
        written = files.finish()
        assert "b" in files._parts and "a" not in files._parts
    assert list(written) == ["a", "b"] and written["b"] == plain["b"]
    _assert_same_files(plain["b"], here, split)
    assert sorted(p.name for p in split.iterdir()) == sorted(written["a"] + written["b"])


def test_a_failing_case_raises_in_the_caller(tmp_path, monkeypatch):
    # in a forked process, or in this one where fork is not used (NGSolve already loaded here)
    with pytest.raises(AttributeError), CaseFiles(tmp_path, workers=2) as files:
        files.submit("broken", object())  # no .case: write_results fails
        files.finish()
    with pytest.raises(ValueError, match="workers"):
        CaseFiles(tmp_path, workers=-1)
    monkeypatch.setattr(hydrofem.report.casefiles, "_write_case", lambda *a: [])
    with pytest.raises(ValueError, match="twice"), CaseFiles(tmp_path, workers=1) as files:
        files.submit("y", object())
        files.submit("y", object())
    with pytest.raises(ValueError, match="different names"):  # files of one prefix
        reproduce(tmp_path / "r", progress=False, air="paper-air", water="paper-air")
    assert not (tmp_path / "r").exists()


def test_shared_reference_is_computed_once_and_equal(monkeypatch):
    # spectra only (the reference's ring-downs are memoised under the same key with the times)
    case = dataclasses.replace(paper_cases()[0], n_modes=3, n_frequencies=400)
    axial_case = dataclasses.replace(case, hydrodynamics=AXIAL_HYDRODYNAMICS)
    calls = []
    model_result = hydrofem.study.model_result

    def counting(case, model, x0, **kwargs):
        calls.append(kwargs.get("label") == hydrofem.study.REFERENCE_LABEL)
        return model_result(case, model, x0, **kwargs)

    def solve(c):
        return hydrofem.study.solve(c, outputs=("peaks", "spectra"), progress=False, workers=1,
                                    model_factory=FACTORY, cache=False)

    plain = solve(case)
    monkeypatch.setattr(hydrofem.study, "model_result", counting)
    with shared_reference():
        first = solve(case)
        n_first = sum(calls)
        axial = solve(axial_case)
    assert n_first == len(case.x0) and sum(calls) == n_first  # not computed again
    solve(axial_case)
    assert sum(calls) == 2 * n_first  # outside the context: computed as before
    # the axial run's reference (Sader's 2D blade: neither box nor axial flow) is the 2D run's
    reference = [v for v in plain.data_vars if v.startswith("unbounded_")]
    assert reference
    for name in reference:
        for ds in (first, axial):
            np.testing.assert_array_equal(ds[name].values, plain[name].values)
