"""The report's case files written in forked processes (hydrofem.report.casefiles) and the
unbounded reference shared between the 2D and axial runs of a case (study.shared_reference),
each against the plain path."""

from __future__ import annotations

import dataclasses
import os
import subprocess
import sys
import types

import numpy as np
import pytest
from hydrofem.study.pipeline import shared_reference
from hydrofem.report.results import run_case

import hydrofem.report.casefiles
import hydrofem.study.pipeline
from hydrofem.report.casefiles import CaseFiles
from hydrofem.report.reproduce import AXIAL_HYDRODYNAMICS, paper_cases, reproduce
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
    test has loaded NGSolve, this process no longer forks (hydrofem.utils.parallel.pool_context),
    and
    the test would only see the in-process path."""
    from hydrofem.utils.parallel import pool_context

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
    the units left (per x0 and the data files, casefiles.UNITS) run two at a time, with the
    same files and names in the same order as in one process."""
    if _rerun_where_fork_is_used(request):
        return
    results, here, split, plain = _in_process(air, tmp_path, "b", "split")
    with CaseFiles(split, workers=2) as files:
        files.submit("a", results)
        while files._units:  # the caller still computes: "a" written by the server alone
            files._collect(block=True)
        files.submit("b", results)
        written = files.finish()  # "b" (4 units) shared out between the server and a helper
    a = [w for w in files.writers if w[0] == "a"]
    b = [w for w in files.writers if w[0] == "b"]
    units = len(hydrofem.report.casefiles.UNITS)  # one x0: spectrum, close-up, ring-down, data
    assert len(a) == units and all(concurrent == 1 and not finishing
                               for _, _, concurrent, finishing in a)
    # the server may start one unit of "b" before "finish" reaches it (it does not idle); the
    # others are shared out: two processes at once
    left = [w for w in b if w[3]]
    assert len(b) == units and len(left) >= 2 and all(w[2] == 2 for w in left)
    assert len({pid for _, pid, _, _ in left}) == 2
    assert list(written) == ["a", "b"] and written["b"] == plain["b"]
    _assert_same_files(plain["b"], here, split)
    assert sorted(p.name for p in split.iterdir()) == sorted(written["a"] + written["b"])


def test_an_overlay_is_drawn_into_the_figures_and_parts_add_up(air, tmp_path, request):
    """A case's data files first, its figures later with another run drawn dashed into them
    (what reproduce does with the axial run): the names of one full submission, the figures
    differ from those without the overlay; a part submitted twice is refused."""
    if _rerun_where_fork_is_used(request):
        return
    results, here, there, plain = _in_process(air, tmp_path, "a", "overlay")
    with CaseFiles(there, workers=2) as files:
        files.submit("a", results, part=("data",))
        files.submit("a", results, part=("ringdown", "spectrum", "closeup"), overlay=results)
        with pytest.raises(ValueError, match="twice"):
            files.submit("a", results, part=("spectrum",))
        written = files.finish()
    assert written["a"] == plain["a"]
    figures = [n for n in plain["a"] if n.endswith(".png")]
    assert figures and all((there / n).read_bytes() != (here / n).read_bytes() for n in figures)


def test_a_failing_case_raises_in_the_caller(tmp_path, monkeypatch):
    # in a forked process, or in this one where fork is not used (NGSolve already loaded here)
    with pytest.raises(AttributeError), CaseFiles(tmp_path, workers=2) as files:
        files.submit("broken", object())  # no .case: write_results fails
        files.finish()
    with pytest.raises(ValueError, match="workers"):
        CaseFiles(tmp_path, workers=-1)
    monkeypatch.setattr(hydrofem.report.casefiles, "_write_case", lambda *a: [])
    with pytest.raises(ValueError, match="twice"), CaseFiles(tmp_path, workers=1) as files:
        files.submit("y", types.SimpleNamespace(x0=(0.5,)))  # what the units need of it
        files.submit("y", types.SimpleNamespace(x0=(0.5,)))
    with pytest.raises(ValueError, match="different names"):  # files of one prefix
        reproduce(tmp_path / "r", progress=False, air="paper-air", water="paper-air")
    assert not (tmp_path / "r").exists()


def test_shared_reference_is_computed_once_and_equal(monkeypatch):
    # spectra only (the reference's ring-downs are memoised under the same key with the times)
    case = dataclasses.replace(paper_cases()[0], n_modes=3, n_frequencies=400)
    axial_case = dataclasses.replace(case, hydrodynamics=AXIAL_HYDRODYNAMICS)
    calls = []
    model_result = hydrofem.study.pipeline.model_result

    def counting(case, model, x0, **kwargs):
        calls.append(kwargs.get("label") == hydrofem.study.pipeline.REFERENCE_LABEL)
        return model_result(case, model, x0, **kwargs)

    def solve(c):
        return hydrofem.study.pipeline.solve(c, outputs=("peaks", "spectra"), progress=False,
                                             workers=1,
                                    model_factory=FACTORY, cache=False)

    plain = solve(case)
    monkeypatch.setattr(hydrofem.study.pipeline, "model_result", counting)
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


def test_a_unit_failing_in_the_server_or_a_helper_raises_in_the_caller(air, tmp_path,
                                                                        monkeypatch, request):
    if _rerun_where_fork_is_used(request):
        return
    _, results = air

    def broken(results, directory, prefix, part, *args):
        if "data" in part:
            raise ValueError(f"boom in {prefix}")
        return []

    monkeypatch.setattr(hydrofem.report.casefiles, "_write_case", broken)  # the server's too
    for submitted_while_computing in (True, False):  # run by the server / shared out in finish
        with pytest.raises(ValueError, match="boom in a_"), CaseFiles(tmp_path) as files:
            files.submit("a", results)
            if submitted_while_computing:
                while files._units:
                    files._collect(block=True)
            files.finish()
    with CaseFiles(tmp_path) as files:  # the server gone: a clear error, not a broken pipe
        files._server[0].kill()
        files._server[0].join()
        with pytest.raises(RuntimeError, match="stopped unexpectedly"):
            files.submit("a", results)
            files.finish()


def test_figure_overlay_and_positions_are_checked(air, tmp_path):
    from hydrofem.report.figures import write_figures

    case, results = air
    with pytest.raises(ValueError, match="positions"):
        write_figures(results, tmp_path, kinds=("ringdown",), positions=(0.3,))
    other = run_case(dataclasses.replace(case, x0=(0.5,)), progress=False, workers=1,
                     model_factory=FACTORY, cache=False)
    with pytest.raises(ValueError, match="overlay"):
        write_figures(results, tmp_path, kinds=("ringdown",), overlay=other)
    assert not list(tmp_path.iterdir())  # nothing drawn before the check
    with pytest.raises(ValueError, match="part"), CaseFiles(tmp_path, workers=0) as files:
        files.submit("a", results, part=("figures",))


def test_cases_and_results_pickle_to_equal_objects(air):
    # the case-file server receives each case's Results pickled (hydrofem.report.casefiles)
    import pickle

    case, results = air
    again = pickle.loads(pickle.dumps(results))
    assert again.case == case and again.dataset.identical(results.dataset)
    assert dict(again.case.fem) == dict(case.fem) and isinstance(again.case.fem, type(case.fem))
    assert again.fem[(10e-6, 0.25)].peaks == results.fem[(10e-6, 0.25)].peaks


def test_stored_spectrum_and_psd_at_are_the_views_spectra(air):
    # what the figures draw instead of evaluating the views' spectra again
    _, results = air
    view = results.fem[(10e-6, 0.25)].spectrum
    stored = results.stored_spectrum(10e-6, 0.25)
    np.testing.assert_array_equal(stored.psd, view.psd)
    np.testing.assert_array_equal(stored.modal_psd, view.modal_psd)
    f = np.linspace(2e6, 3e6, 7)
    np.testing.assert_allclose(results.psd_at(None, 0.25, f),
                               results.blade[0.25].spectrum.evaluate(f).sum(axis=0), rtol=1e-14)
    for call in (lambda: results.stored_spectrum(3e-6, 0.25),
                 lambda: results.psd_at(10e-6, 0.3, f)):
        with pytest.raises(ValueError, match="floor_gap|x0"):
            call()
    with pytest.raises(ValueError, match="frequencies"):
        results.psd_at(10e-6, 0.25, [-1.0])


def test_the_closeup_does_not_reach_below_the_table(air, tmp_path):
    # a table whose smallest Re is that of 2.3 MHz, inside the first peak's close-up window of
    # the paper's air case (2.0 ... 3.3 MHz): the close-up starts there, drawing no Gamma that
    # the table would extrapolate; with the paper's table (Re from 1e-3, 11 kHz) it starts at
    # f_p - 6 f_p / Q as before
    from hydrofem.report import figures

    case, results = air
    re_lo = case.fluid.reynolds(2 * np.pi * 2.3e6, case.beam.width)
    narrow = dataclasses.replace(case, table={"re_min": re_lo, "re_max": 100.0, "n": 24})
    short = run_case(narrow, progress=False, workers=1, model_factory=FACTORY, cache=False)
    starts = []
    for res in (results, short):
        fig = figures._closeup(res, 0.25, figures._fem_curves(res, None, 0.25),
                               tmp_path / "c.png", "t")
        starts.append(fig.axes[0].get_lines()[0].get_xdata()[0] * 1e6)  # MHz -> Hz
    blade = results.blade[0.25].peaks[0]
    expected = blade.frequency * (1 - min(0.9, 6 / max(blade.quality_factor, 0.5)))
    assert starts[0] == pytest.approx(expected, rel=1e-12)
    assert starts[0] < 2.3e6 and starts[1] == pytest.approx(2.3e6, rel=1e-12)
    assert not fig.axes[0].texts  # the peak (2.49 MHz) is inside the window: no note


def test_a_closeup_without_its_peak_says_why(air, tmp_path):
    # a table that starts above the first peak (2.49 MHz, at 2.7 MHz): the close-up can only
    # show a flank, and its note names the peak, the table's lowest frequency and the remedy
    from hydrofem.report import figures

    case, _ = air
    re_lo = case.fluid.reynolds(2 * np.pi * 2.7e6, case.beam.width)
    high = dataclasses.replace(case, table={"re_min": re_lo, "re_max": 100.0, "n": 24})
    res = run_case(high, progress=False, workers=1, model_factory=FACTORY, cache=False)
    fig = figures._closeup(res, 0.25, figures._fem_curves(res, None, 0.25),
                           tmp_path / "c.png", "t")
    (note,) = [t.get_text() for t in fig.axes[0].texts]
    assert "first peak (blade) at 2.49 MHz" in note and "f >= 2.7 MHz" in note
    assert "re_min" in note
