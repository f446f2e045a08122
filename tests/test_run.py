"""hydrofem.report.results (run_case, Results, files), its CLI and hydrofem.report.reproduce
(Report).

Most tests use a cheap synthetic bounded-box model (``ChannelModel``, ~1 ms per Gamma) instead
of the FEM: what is tested here is the pipeline, not the FEM (tests/test_fem.py). One test runs
the real FEM on a coarse discretisation.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math

import numpy as np
import pytest

from hydrofem import BOLTZMANN, Execution, static_compliance
from hydrofem.cli.reproduce import register as add_reproduce_subcommand
from hydrofem.cli.run import register as add_run_subcommand
from hydrofem.physics.timedomain import ringdown_times
from hydrofem.report.paper import (
    AIR_QUARTER_PEAK_MHZ,
    AIR_QUARTER_PEAK_PSD_NM2_PER_GHZ,
    PAPER_BEAM,
    SPRING_CONSTANTS_QUARTER,
)
from hydrofem.report.reproduce import Report, reproduce
from hydrofem.report.results import Results, run_case
from hydrofem.report.summary import first_minimum
from hydrofem.study.case import load_case
from hydrofem.study.pipeline import INITIAL_DEFLECTION

SERIAL = Execution(workers=1, progress=False)


class ChannelModel:
    """Synthetic Gamma of a plate between two walls (shear waves), positive parts, smooth."""

    def __init__(self, section, box, **_):
        self.h = (2 * box.floor_gap / section.width, 2 * box.wall_gap / section.width)

    def gamma(self, reynolds):
        q2 = -1j * np.atleast_1d(np.asarray(reynolds, dtype=float))
        q = np.sqrt(q2)
        out = 1.0 + 0.8 / (q2 + 3.0)
        for h in self.h:
            e = np.exp(-2 * q * h)
            out = out + (1 + e) / (1 - e) / q
        return out


@pytest.fixture(scope="module")
def cache_dir(tmp_path_factory):
    mp = pytest.MonkeyPatch()
    path = tmp_path_factory.mktemp("cache")
    mp.setenv("HYDROFEM_CACHE_DIR", str(path))
    yield path
    mp.undo()


@pytest.fixture(scope="module")
def air(cache_dir):
    return run_case("paper-air", model_factory=ChannelModel, execution=SERIAL)


@pytest.fixture(scope="module")
def written(air, tmp_path_factory):
    out = tmp_path_factory.mktemp("w") / "out"
    return out, air.write(out)


# ------------------------------------------------------------------------------ contents
def test_results_blade_is_a_deprecated_alias_of_unbounded(air):
    # one name for the unbounded reference (Sader's blade in unbounded fluid): "unbounded"
    with pytest.warns(DeprecationWarning, match="use Results.unbounded"):
        views = air.blade
    assert views is air.unbounded
    assert air.peak(None, 0.25, 1) == air.unbounded[0.25].peaks[0]


def test_results_hold_every_gap_and_position(air):
    case = air.case
    assert isinstance(air, Results)
    assert set(air.fem) == {(g, x) for g in case.floor_gaps for x in case.x0}
    assert set(air.unbounded) == set(case.x0)
    for r in [*air.fem.values(), *air.unbounded.values()]:
        assert len(r.peaks) == 11
        assert r.spectrum.psd.shape == case.frequencies().shape
        assert r.ringdown.shape == r.autocorrelation.shape == air.times.shape
        assert r.ringdown[0] == pytest.approx(INITIAL_DEFLECTION, rel=2e-3)
        # C(0) = k_B T sum_n 1/k_n (equipartition)
        assert r.autocorrelation[0] == pytest.approx(
            BOLTZMANN * case.temperature * static_compliance(case.beam, r.x0), rel=2e-3)
    np.testing.assert_array_equal(air.table.floor_gaps, sorted(case.floor_gaps))
    assert set(air.timings) >= {"table", "spectra", "transforms"}
    assert all(v >= 0 for v in air.timings.values())
    with pytest.raises(dataclasses.FrozenInstanceError):
        air.times = None


def test_views_evaluate_their_spectrum_only_when_asked(air):
    # the peaks and time series are the Dataset's; the spectrum is evaluated on first access
    # (the reproduce report reads only the peaks) and equals the stored PSD
    key = next(iter(air.fem))
    fresh = air._view(*key)
    assert fresh.peaks == air.fem[key].peaks and fresh.__dict__["_spectrum"] is None
    psd = air.dataset["psd"].sel(floor_gap=key[0], x0=key[1]).values
    np.testing.assert_allclose(fresh.spectrum.psd, psd, rtol=1e-12)
    assert fresh.__dict__["_spectrum"] is fresh.spectrum  # evaluated once, kept
    with pytest.raises(dataclasses.FrozenInstanceError):
        fresh.label = "other"


def test_ringdown_window_is_40_periods_in_air(air):
    """The paper's 40 tau_1 in air (from the unbounded Q_1); the synthetic channel damps less
    than the FEM (which keeps 40 tau_1: its tails are <= 1.1 %), so the study doubled the
    window at the same step until every ring-down had decayed (RINGDOWN_TAIL)."""
    from hydrofem.physics.timedomain import RINGDOWN_TAIL, ringdown_tail
    from hydrofem.study.pipeline import ringdown_window

    f1 = PAPER_BEAM.natural_frequencies(1)[0]
    default = ringdown_window(air.case)
    assert default[-1] * f1 == pytest.approx(40.0)
    assert air.times[-1] * f1 / 40.0 in (1.0, 2.0, 4.0, 5.0)  # doubled, capped at 200 tau_1
    np.testing.assert_allclose(air.times[:default.size], default, rtol=1e-12, atol=0)
    tails = [ringdown_tail(r.ringdown) for r in [*air.fem.values(), *air.unbounded.values()]]
    assert max(tails) <= RINGDOWN_TAIL
    assert ringdown_times(1e6, 0.9)[-1] == pytest.approx(10e-6)  # water: 10 tau_1


def test_sader_blade_columns_match_the_paper_theory(air):
    # tab:air-x0p25-fn / -gwn, theory columns at l_f = 10 um (= unbounded blade).
    peaks = air.unbounded[0.25].peaks
    f = np.array([p.frequency for p in peaks]) / 1e6
    g = np.array([p.psd for p in peaks]) * 1e27
    np.testing.assert_allclose(f, AIR_QUARTER_PEAK_MHZ["theory_10um"], rtol=5e-4)
    # the paper prints 3 significant digits (0.116 for 0.11587): half an ulp is 0.4 %
    np.testing.assert_allclose(g, AIR_QUARTER_PEAK_PSD_NM2_PER_GHZ["theory_10um"], rtol=4.5e-3)


def test_nodes_at_midpoint(air):
    for n in (2, 4, 6, 8, 10):
        assert air.peak(None, 0.5, n).is_node
        assert air.peak(air.floor_gaps[0], 0.5, n).is_node
    assert not air.peak(None, 0.25, 2).is_node


def test_summary_table_is_one_screen_with_all_rows(air):
    text = air.summary_table()
    lines = text.splitlines()
    assert len(lines) <= 60 and max(map(len, lines)) <= 110
    for gap in air.floor_gaps:
        for x0 in air.x0:
            assert f"l_f = {gap * 1e6:g} um, x0 = {x0:g}" in text
    assert "node" in text
    # the blade value of mode 1 at x0 = 1/4 (10.79 nm^2/GHz) is printed next to the FEM one
    row = next(ln for ln in lines[lines.index(next(ln for ln in lines if "x0 = 0.25" in ln)):]
               if ln.split()[:1] == ["1"])
    assert "2.4854" in row and "10.79" in row


def test_first_minimum_refines_a_sampled_cosine():
    t = np.linspace(0, 2, 201)
    w = np.exp(-t) * np.cos(2 * np.pi * t)
    t_min, w_min = first_minimum(t, w)
    fine = np.linspace(0, 1, 200001)
    exact = np.exp(-fine) * np.cos(2 * np.pi * fine)
    assert t_min == pytest.approx(fine[np.argmin(exact)], abs=1e-4)
    assert w_min == pytest.approx(exact.min(), rel=1e-4)
    assert first_minimum(t, np.exp(-t)) == (None, None)


def test_default_reynolds_grid_covers_the_peaks():
    case = dataclasses.replace(load_case("paper-water"), table={})
    re = case.reynolds_grid()
    assert re.size >= 40  # reynolds_grid_for's 40 points, widened to the frequency grid
    f_peak1 = 0.5478e6  # water f_p,1 (blade)
    assert re[0] < 0.6 * case.fluid.reynolds(2 * np.pi * f_peak1, case.beam.width)
    f = case.frequencies()  # no frequency of the spectrum reads an extrapolated Gamma
    re_f = case.fluid.reynolds(2 * np.pi * np.array([f.min(), f.max()]), case.beam.width)
    assert re[0] <= re_f[0] * (1 + 1e-12) and re[-1] >= re_f[1] * (1 - 1e-12)


# ------------------------------------------------------------------------------ files
def test_write_produces_all_files(written, air):
    import xarray as xr

    out, paths = written
    names = {p.name for p in paths}
    assert {"results.nc", "summary.json", "summary.md", "gamma.png"} <= names
    for x0 in air.x0:
        assert {f"ringdown_x0-{x0:g}.png", f"spectrum_x0-{x0:g}.png",
                f"closeup_x0-{x0:g}.png"} <= names
    assert sorted(p.name for p in out.iterdir()) == sorted([*names, ".hydrofem-files"])
    for p in paths:
        if p.suffix == ".png":
            assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    with xr.open_dataset(out / "results.nc", engine="h5netcdf") as ds:
        assert ds["psd"].shape == (2, 2, air.case.n_frequencies)
        assert ds["unbounded_ringdown"].shape == (2, air.times.size)
        np.testing.assert_allclose(ds["unbounded_psd"].sel(x0=0.25).values,
                                   air.unbounded[0.25].spectrum.psd)
        assert ds["frequency"].attrs["units"] == "Hz"
    summary = json.loads((out / "summary.json").read_text())
    assert summary["case"] == "paper-air"
    blade = next(r for r in summary["results"] if r["model"] == "sader-blade" and r["x0"] == 0.5)
    assert blade["peaks"][1]["psd"] == 0.0 and blade["peaks"][1]["is_node"]
    assert "| 1 |" in (out / "summary.md").read_text()


def test_write_is_atomic_on_failure(air, tmp_path, monkeypatch):
    import hydrofem.report.figures as figures_module

    def broken(results, directory, prefix="", gamma_figure=True):
        (directory / "half.png").write_bytes(b"x")
        raise RuntimeError("disk full")

    monkeypatch.setattr(figures_module, "write_figures", broken)
    out = tmp_path / "out"
    with pytest.raises(RuntimeError, match="disk full"):
        air.write(out)
    assert not out.exists()
    assert list(tmp_path.iterdir()) == []  # no temporary directory left behind


def test_write_into_existing_directory_keeps_other_files(air, tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (out / "mine.txt").write_text("keep")
    air.write(out)
    assert (out / "mine.txt").read_text() == "keep"
    assert (out / "summary.json").exists()


def test_cases_and_results_pickle_to_equal_objects(air):
    # e.g. to send them to other processes
    import pickle

    again = pickle.loads(pickle.dumps(air))
    assert again.case == air.case and again.dataset.identical(air.dataset)
    assert dict(again.case.fem) == dict(air.case.fem)
    assert isinstance(again.case.fem, type(air.case.fem))
    assert again.fem[(10e-6, 0.25)].peaks == air.fem[(10e-6, 0.25)].peaks


# ------------------------------------------------------------------------------ bad input
@pytest.mark.parametrize("change, match", [
    ({"floor_gaps": (10e-6, 0.0)}, "floor_gap"),
    ({"floor_gaps": (-2e-6,)}, "floor_gap"),
    ({"x0": (0.25, 1.0)}, "x0"),
    ({"x0": (0.0,)}, "x0"),
])
def test_bad_case_values_raise_value_error(change, match):
    with pytest.raises(ValueError, match=match):
        run_case(dataclasses.replace(load_case("paper-air"), **change), execution=SERIAL,
                 model_factory=ChannelModel)


def test_unknown_case_and_bad_files_raise_value_error(tmp_path):
    with pytest.raises(ValueError, match="not found"):
        run_case("no-such-case", execution=SERIAL)
    from hydrofem.study.case import PAPER_AIR_TOML

    text = load_case("paper-air").source and PAPER_AIR_TOML
    bad = tmp_path / "bad.toml"
    bad.write_text(text.replace("wall_gap = 10e-6", "wall_gap = 10e-6\nflor_gap = 1e-6"))
    with pytest.raises(ValueError, match="unknown key 'flor_gap'"):
        run_case(bad, execution=SERIAL)
    missing = tmp_path / "missing.toml"
    missing.write_text(text.replace("[box]", "[boxx]"))
    with pytest.raises(ValueError):
        run_case(missing, execution=SERIAL)


def _parser():
    parser = argparse.ArgumentParser(prog="hydrofem")
    sub = parser.add_subparsers(dest="command")
    add_run_subcommand(sub)
    add_reproduce_subcommand(sub)
    return parser


def test_cli_run_bad_input_writes_nothing(tmp_path):
    out = tmp_path / "out"
    args = _parser().parse_args(["run", "no-such-case", "--out", str(out)])
    with pytest.raises(ValueError):
        args.func(args)
    args = _parser().parse_args(["run", "--workers", "0", "--out", str(out)])
    with pytest.raises(ValueError, match="workers"):
        args.func(args)
    assert list(tmp_path.iterdir()) == []


def test_output_path_that_is_a_file_fails_before_any_work(tmp_path):
    path = tmp_path / "file"
    path.write_text("x")
    with pytest.raises(ValueError, match="not a directory"):
        run_case("paper-air", out=path, execution=SERIAL, model_factory=ChannelModel)
    with pytest.raises(ValueError, match="not a directory"):
        reproduce(path, progress=False, model_factory=ChannelModel, workers=1)
    assert path.read_text() == "x"


def test_cli_run_defaults():
    args = _parser().parse_args(["run"])
    assert args.case is None and args.workers is None and args.out.as_posix() == "hydrofem-out/run"
    args = _parser().parse_args(["reproduce", "--out", "x"])
    assert str(args.out) == "x"


# ------------------------------------------------------------------------------ real FEM
def test_coarse_fem_run_is_close_to_the_blade(cache_dir):
    case = dataclasses.replace(load_case("paper-air"), x0=(0.25,), floor_gaps=(10e-6, 2e-6),
                               fem={"order": 3, "section_h": 0.3, "corner_h": 0.01},
                               table={"re_min": 1e-2, "re_max": 1e2, "n": 8, "kind": "chebyshev"})
    res = run_case(case, execution=SERIAL)
    for n in (1, 6, 11):
        fem, blade = res.peak(10e-6, 0.25, n), res.peak(None, 0.25, n)
        assert fem.frequency == pytest.approx(blade.frequency, rel=2e-3)
        # finite thickness and the box raise Gamma'' a few percent: G_W,p a few percent lower
        assert 0.85 < fem.psd / blade.psd < 1.0
    # the close floor (2 um) adds squeeze-film damping: the first peak drops by ~18 %
    drop = 1 - res.peak(2e-6, 0.25, 1).psd / res.peak(10e-6, 0.25, 1).psd
    assert 0.1 < drop < 0.3


# ------------------------------------------------------------------------------ reproduce
def test_reproduce_report_with_synthetic_model(cache_dir, tmp_path):
    out = tmp_path / "rep"
    report = reproduce(out, progress=False, workers=1, model_factory=ChannelModel)
    assert isinstance(report, Report)
    keys = [t.key for t in report.tables]
    assert keys == ["tab:fn-kn", "tab:fluid-prop", "tab:air-x0p25-fn/10um",
                    "tab:air-x0p25-fn/2um", "tab:air-x0p25-gwn/10um", "tab:air-x0p25-gwn/2um",
                    "text"]
    fn_kn = report.table("tab:fn-kn")
    k_quarter = [row[8] for row in fn_kn.rows]  # after n, f_n x4, k(1/2) x3
    np.testing.assert_allclose(k_quarter, SPRING_CONSTANTS_QUARTER, rtol=1e-3)
    f10 = report.table("tab:air-x0p25-fn/10um")
    assert f10.columns[1].startswith("Sader blade") and f10.columns[3] == "paper 3D sim"
    assert all(abs(row[5]) < 0.05 for row in f10.rows)  # blade vs paper theory, in %
    f2 = report.table("tab:air-x0p25-gwn/2um")
    assert "Tung" in f2.columns[4] and any("Tung" in n for n in f2.notes)
    assert all(row[5] is None for row in f2.rows)  # no blade-vs-Tung comparison invented
    md = report.to_markdown()
    for needle in ("tab:air-x0p25-gwn", "-0.22", "0.187", "Tung", "26.5"):
        assert needle in md
    data = json.loads(report.to_json())
    assert set(data["tables"]) == set(keys)
    names = sorted(p.name for p in out.iterdir())
    assert "report.md" in names and "report.json" in names
    assert "paper-air_summary.json" in names and "paper-water_ringdown_x0-0.5.png" in names
    assert not any(math.isnan(v) for v in data["timings_s"].values())


def test_report_names_tables_as_the_paper_notes_once_ratios(cache_dir):
    """Headings say Table III..V (the order of \\label{tab:...} in the paper), each note is
    written out once and referred to afterwards, order-of-magnitude quotes are ratios."""
    import re as regex
    from pathlib import Path

    from hydrofem.report.paper import TABLE_NUMBERS
    from hydrofem.report.reproduce import build_report

    tex = (Path(__file__).resolve().parents[2] / "shared" / "reference"
           / "barbish-paul-multimodal-nanobeam.tex")
    if tex.exists():  # the numbering follows the source's table order
        labels = regex.findall(r"\\label\{(tab:[^}]+)\}", tex.read_text(encoding="utf-8"))
        assert list(TABLE_NUMBERS) == labels
    air, water = (run_case(name, execution=SERIAL, model_factory=ChannelModel)
                  for name in ("paper-air", "paper-water"))
    report = build_report(air, water)
    assert report.table("tab:fn-kn").title.startswith("Table III:")
    assert report.table("tab:air-x0p25-gwn/2um").title.startswith("Table V:")
    assert not any(t.title.startswith("tab:") for t in report.tables)
    full = [n for t in report.tables for n in t.notes if "(see the note under" not in n]
    assert len(full) == len(set(full))  # no note written out twice
    quoted = report.table("text")
    order = [r for r in quoted.rows if "order of magnitude" in r[5]]
    assert order and all(isinstance(r[4], str) and r[4].startswith("ratio ") for r in order)


def test_summary_names_the_discretisation():
    """The summary states the FEM discretisation: the overrides, or "defaults" (not "{}")."""
    from hydrofem.report.summary import discretisation_text

    assert discretisation_text({"discretisation_json": "{}"}) == "defaults"
    assert discretisation_text({"discretisation_json": '{"section_h": 0.2, "order": 3}'}) == (
        "order = 3, section_h = 0.2")
