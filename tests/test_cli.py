"""The command line (hydrofem.cli), run in-process through main([...])."""

import contextlib
import csv
import io
import json
import re

import numpy as np
import pytest

import hydrofem.study.pipeline
from hydrofem import __version__, cli
from hydrofem.errors import SolverError
from hydrofem.report.paper import AIR_QUARTER_PEAK_PSD_NM2_PER_GHZ, FLUID_TABLE
from hydrofem.study.case import BUILTIN_CASES


@pytest.fixture(scope="module")
def air_run(tmp_path_factory):
    """One real run of ``hydrofem spectrum --x0 0.25`` into a directory that already exists.

    (Module-scoped, so stdout/stderr are captured by hand: capsys is function-scoped.)
    """
    out = tmp_path_factory.mktemp("run") / "out"
    out.mkdir()
    (out / "keep.txt").write_text("not ours")
    stdout, stderr = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(stdout), contextlib.redirect_stderr(stderr):
        rc = cli.main(["spectrum", "--x0", "0.25", "--out", str(out)])
    return rc, out, stdout.getvalue(), stderr.getvalue()


def _peak_rows(text):
    """(n, f_MHz, G) of the first peak table in ``text``."""
    rows = []
    for line in text.split("Peaks of G_W", 1)[1].splitlines()[2:]:
        m = re.match(r"\s*(\d+)\s+([\d.]+)\s+(\S+)\s+(\S+)$", line)
        if not m:
            break
        rows.append((int(m[1]), float(m[2]), m[3]))
    return rows


def test_spectrum_prints_the_paper_first_air_peak(air_run):
    rc, _, stdout, stderr = air_run
    assert rc == 0
    assert stderr == ""  # air is well inside the continuum regime: no warning
    rows = _peak_rows(stdout)
    assert [r[0] for r in rows] == list(range(1, 12))
    n, f_mhz, g = rows[0]
    # Table tab:fluid-prop / tab:air-x0p25-fn: f_p,1 = 2.486 MHz. We print 2.4854: the paper's
    # value sits 0.025 % high (see tests/test_spectrum.py), so compare at the paper's 3 decimals
    # allowing one unit in the last digit.
    assert f_mhz == pytest.approx(FLUID_TABLE["air"]["peak_frequency_mhz"], abs=1e-3)
    assert float(g) == pytest.approx(AIR_QUARTER_PEAK_PSD_NM2_PER_GHZ["theory_10um"][0],
                                     abs=1e-3)  # 10.787 nm^2/GHz
    assert "Mode diagnostics (air, x0 = 0.25)" in stdout
    assert "node" not in stdout.split("Mode diagnostics")[0]


def test_spectrum_writes_outputs(air_run):
    _, out, stdout, _ = air_run
    names = {p.name for p in out.iterdir()}
    assert {"spectrum_x0-0.25.csv", "spectrum_x0-0.25.png", "timeseries_x0-0.25.png",
            "timeseries_x0-0.25.csv", "peaks_x0-0.25.csv", "summary.json", "keep.txt",
            ".hydrofem-files"} == names
    assert (out / "keep.txt").read_text() == "not ours"  # other files in DIR are kept
    assert not [p for p in out.parent.iterdir() if p.name.startswith(".out.tmp")]
    assert f"wrote 6 files to {out}" in stdout
    with open(out / "spectrum_x0-0.25.csv") as fh:
        reader = csv.reader(fh)
        header = next(reader)
        data = np.array([[float(v) for v in row] for row in reader])
    assert header[:2] == ["f_Hz", "G_W_m2_per_Hz"] and len(header) == 2 + 11
    assert data.shape == (3000, 13)
    np.testing.assert_allclose(data[:, 1], data[:, 2:].sum(axis=1), rtol=1e-12)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["case"] == "paper-air" and summary["model"] == "sader-blade"
    peaks = summary["positions"][0]["peaks"]
    assert peaks[0]["frequency"] == pytest.approx(2.486e6, rel=5e-4)
    diag = summary["positions"][0]["diagnostics"]
    assert diag[10]["continuum_measure"] == pytest.approx(0.15, abs=0.01)
    for name in ("spectrum_x0-0.25.png", "timeseries_x0-0.25.png"):
        assert (out / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    t, w, c = np.loadtxt(out / "timeseries_x0-0.25.csv", delimiter=",", skiprows=1).T
    assert w[0] == pytest.approx(1e-9, rel=1e-3)  # the paper's 1 nm initial deflection
    assert 35 <= t[-1] * 2.514e6 <= 45  # ~40 tau_1 in air


def _cheap_autocorrelation(beam, fluid, model, x0, times, n_modes, temperature):
    return np.exp(-np.asarray(times) * 1e6) * 1e-21


def test_water_marks_masked_modes(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(hydrofem.study.pipeline, "autocorrelation", _cheap_autocorrelation)
    out = tmp_path / "water"
    assert cli.main(["spectrum", "paper-water", "--x0", "0.5", "--model", "sader-cylinder",
                     "--out", str(out)]) == 0
    stdout = capsys.readouterr().out
    rows = _peak_rows(stdout)
    assert rows[1][2] == "node"  # even modes at the midpoint
    assert rows[2][2].endswith("*")  # mode 3 is masked in water
    assert "masked" in stdout
    t = np.loadtxt(out / "timeseries_x0-0.5.csv", delimiter=",", skiprows=1)[:, 0]
    assert t[-1] * 2.514e6 == pytest.approx(10.0, rel=1e-3)  # ~10 tau_1 in water


def _assert_one_line_error(capsys, *fragments):
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("hydrofem: error: ")
    assert "Traceback" not in err
    for fragment in fragments:
        assert fragment in lines[0]


def _nothing_written(tmp_path):
    return [p.name for p in tmp_path.rglob("*") if p.suffix != ".toml"] == []


def test_bad_x0_exits_2(tmp_path, capsys):
    assert cli.main(["spectrum", "--x0", "1.5", "--out", str(tmp_path / "out")]) == 2
    _assert_one_line_error(capsys, "--x0", "open interval (0, 1)")
    assert _nothing_written(tmp_path)


def test_missing_case_file_exits_2(tmp_path, capsys):
    assert cli.main(["spectrum", str(tmp_path / "nope.toml"), "--out", str(tmp_path / "o")]) == 2
    _assert_one_line_error(capsys, "nope.toml", "not found")
    assert _nothing_written(tmp_path)


def test_unknown_key_exits_2(tmp_path, capsys):
    case = tmp_path / "typo.toml"
    case.write_text(BUILTIN_CASES["paper-air"].replace("floor_gap = [", "flor_gap = ["))
    assert cli.main(["spectrum", str(case), "--out", str(tmp_path / "out")]) == 2
    _assert_one_line_error(capsys, "unknown key 'flor_gap' in [box]; allowed: floor_gap, wall_gap")
    assert _nothing_written(tmp_path)


def test_failure_while_writing_leaves_nothing(tmp_path, capsys, monkeypatch):
    import hydrofem.report.plotting

    def broken(*args, **kwargs):
        raise ValueError("plotting failed")

    monkeypatch.setattr(hydrofem.study.pipeline, "autocorrelation", _cheap_autocorrelation)
    monkeypatch.setattr(hydrofem.report.plotting, "plot_timeseries", broken)
    assert cli.main(["spectrum", "--x0", "0.25", "--out", str(tmp_path / "out")]) == 2
    _assert_one_line_error(capsys, "plotting failed")
    assert list(tmp_path.iterdir()) == []  # no output dir, no temporary directory


def test_continuum_warning_is_printed_once(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(hydrofem.study.pipeline, "autocorrelation", _cheap_autocorrelation)
    text = BUILTIN_CASES["paper-air"].replace(
        '\npreset = "air"', '\ndensity = 0.1\nviscosity = 1.8e-5\nname = "rarefied"\n'
                          'mean_free_path = 0.5e-6\nrelaxation_time = 1.5e-8')
    case = tmp_path / "rarefied.toml"
    case.write_text(text)
    assert cli.main(["spectrum", str(case), "--out", str(tmp_path / "out")]) == 0
    err = capsys.readouterr().err
    assert err.count("hydrofem: warning:") == 1 and err.count("\n") == 1
    assert "leave the continuum regime" in err


def test_version_and_usage(capsys):
    assert cli.main(["--version"]) == 0
    assert capsys.readouterr().out.strip() == f"hydrofem {__version__}"
    assert cli.main(["spectrum", "--model", "comsol"]) == 2  # argparse usage error
    assert "invalid choice" in capsys.readouterr().err
    assert cli.main([]) == 2  # a subcommand is required


def test_written_ringdown_equals_timedomain_ringdown(air_run):
    from hydrofem import AIR, ringdown
    from hydrofem.hydrodynamics import SaderBlade
    from hydrofem.report.paper import PAPER_BEAM

    _, out, _, _ = air_run
    t, w, _ = np.loadtxt(out / "timeseries_x0-0.25.csv", delimiter=",", skiprows=1)[::400].T
    np.testing.assert_allclose(w, ringdown(PAPER_BEAM, AIR, SaderBlade(), 0.25, t),
                               rtol=1e-9, atol=1e-9 * 1e-9)


def test_gamma_command_builds_prints_and_plots(tmp_path, capsys):
    # Real FEM, 4 Re x 1 floor gap (~3 s). The printed Gamma of the 93 nm section in the box lies
    # within 10 % of Sader's zero-thickness blade at Re = 1..10 (thickness +4..5 % in Gamma',
    # validation/fem_convergence.py), and the files are written.
    out = tmp_path / "gamma"
    assert cli.main(["gamma", "--floor-gap", "10e-6", "--re-min", "1", "--re-max", "10",
                     "--n", "4", "--workers", "1", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    rows = [line.split() for line in text.splitlines() if re.match(r"\s+\d", line)]
    assert len(rows) == 4
    for re_, g_re, g_im, blade_re, blade_im in (map(float, r) for r in rows):
        assert 1.0 <= re_ <= 10.0
        assert g_re == pytest.approx(blade_re, rel=0.10)
        assert g_im == pytest.approx(blade_im, rel=0.10)
    assert sorted(p.name for p in out.iterdir()) == [".hydrofem-files", "gamma.png",
                                                     "gamma_table.csv", "gamma_table.nc"]


def test_gamma_command_bad_grid(tmp_path, capsys):
    out = tmp_path / "bad"
    assert cli.main(["gamma", "--n", "2", "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("hydrofem: error:") and not out.exists()


@pytest.mark.parametrize("error", [
    SolverError(
        "the reduced model did not reach tol = 1e-06 with 60 snapshots"),
    FloatingPointError("the unsteady Stokes factorisation failed at Re = 3.0"),
])
def test_solver_failure_is_one_line_and_exit_1(capsys, error):
    # a numerical failure of the FEM on valid input: exit status 1 (computation failed), one
    # line on stderr that carries the solver's message, no traceback
    def handler(args):
        raise error

    assert cli.execute(handler, None) == cli.EXIT_FAILED
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and str(error) in err and "Traceback" not in err
