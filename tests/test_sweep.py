"""Floor-gap sweeps (hydrofem.sweep_floor_gaps): backends, failures, netCDF, CLI handler, figure.

All but one test use the synthetic squeeze-film model (no FEM); ``test_real_fem_coarse`` runs
the real FEM on a very coarse mesh.
"""

from __future__ import annotations

import argparse
import dataclasses
import importlib.util
import json
import time
import warnings

import numpy as np
import pytest
import xarray as xr

from hydrofem import AIR, Beam
from hydrofem.cli.sweep import floor_gap_grid
from hydrofem.cli.sweep import register as add_subcommand
from hydrofem.cli.sweep import sweep_command as run_sweep_command
from hydrofem.errors import SchedulerConnectionError, SweepWarning
from hydrofem.report.plotting_sweep import sweep_figure
from hydrofem.study.case import Case, Numerics, load_case
from hydrofem.study.sweep import sweep_floor_gaps
from hydrofem.testing import SyntheticSqueezeFilmFactory
from hydrofem.utils.io import load_dataset as load_sweep
from hydrofem.utils.io import save_dataset as save_sweep
from hydrofem.utils.parallel import Execution

GAPS = [1e-6, 2e-6, 5e-6, 10e-6]
SYNTHETIC = SyntheticSqueezeFilmFactory()
QUIET = dict(cache=False)


def quiet(**backend) -> Execution:
    """The execution of these tests: no progress bars, ``backend`` as given."""
    return Execution(progress=False, **backend)
HAS_DASK = importlib.util.find_spec("distributed") is not None
needs_dask = pytest.mark.skipif(not HAS_DASK, reason="dask.distributed is not installed")


@pytest.fixture(autouse=True)
def _private_cache(tmp_path, monkeypatch):
    """Every test gets its own Gamma-table cache directory (inherited by worker processes)."""
    monkeypatch.setenv("HYDROFEM_CACHE_DIR", str(tmp_path / "cache"))


@pytest.fixture(scope="module")
def case():
    return dataclasses.replace(load_case("paper-air"), n_frequencies=200, n_modes=6)


@pytest.fixture(scope="module")
def serial(case):
    """The reference result: in-process, synthetic model."""
    return sweep_floor_gaps(case, GAPS, execution=quiet(workers=1),
                            model_factory=SYNTHETIC, **QUIET)


def data_only(ds):
    """The dataset without attrs (they record the backend, the timings and the time)."""
    return ds.drop_attrs()


# --------------------------------------------------------------------------------------------
# floor_gap_grid
# --------------------------------------------------------------------------------------------
def test_floor_gap_grid_linear_and_log():
    np.testing.assert_allclose(floor_gap_grid("1e-6:4e-6:4"), [1e-6, 2e-6, 3e-6, 4e-6])
    log = floor_gap_grid(" 1e-6 : 1e-4 : 3 ", log=True)
    np.testing.assert_allclose(log, [1e-6, 1e-5, 1e-4])
    assert log[0] == 1e-6 and log[-1] == 1e-4
    np.testing.assert_array_equal(floor_gap_grid("2e-6:2e-6:1"), [2e-6])


@pytest.mark.parametrize("spec", [
    "", "1e-6:1e-5", "1e-6:1e-5:3:4", "a:1e-5:3", "1e-6:1e-5:x", "1e-6:1e-5:2.5",
    "0:1e-5:3", "-1e-6:1e-5:3", "1e-6:0:3", "1e-6:1e-5:0", "1e-6:1e-5:-2", "nan:1e-5:3",
    "1e-6:inf:3", "1e-5:1e-6:3", "1e-6:1e-6:3", "1e-6:2e-6:1", "1e-6::3",
])
def test_floor_gap_grid_rejects_bad_input(spec):
    with pytest.raises(ValueError, match="START:STOP:N|must be"):
        floor_gap_grid(spec)


def test_floor_gap_grid_rejects_non_string():
    with pytest.raises(ValueError, match="START:STOP:N"):
        floor_gap_grid(3)


# --------------------------------------------------------------------------------------------
# the dataset
# --------------------------------------------------------------------------------------------
def test_dataset_structure_units_and_attrs(serial, case):
    ds = serial
    assert dict(ds.sizes) == {"floor_gap": 4, "x0": 2, "mode": 6}
    np.testing.assert_array_equal(ds["floor_gap"], GAPS)
    np.testing.assert_array_equal(ds["x0"], case.x0)
    np.testing.assert_array_equal(ds["mode"], np.arange(1, 7))
    units = {
        "peak_frequency": "Hz", "peak_psd": "m^2/Hz", "quality_factor": "1",
        "frequency_shift": "1", "psd_shift": "1", "quality_factor_shift": "1",
        "unbounded_peak_frequency": "Hz", "unbounded_peak_psd": "m^2/Hz",
        "unbounded_quality_factor": "1", "natural_frequency": "Hz",
    }
    for name, unit in units.items():
        assert ds[name].attrs["units"] == unit, name
        assert ds[name].attrs["long_name"]
    assert ds["floor_gap"].attrs["units"] == "m"
    for name in ("peak_frequency", "peak_psd", "quality_factor", "is_maximum",
                 "frequency_shift"):
        assert ds[name].dims == ("floor_gap", "x0", "mode")
    assert ds["unbounded_peak_frequency"].dims == ("x0", "mode")
    assert ds["failed"].dims == ("floor_gap",) and not ds["failed"].any()
    assert ds["is_maximum"].dtype == bool

    a = ds.attrs
    for key in ("hydrofem_version", "created", "case_json", "discretisation_json",
                "reynolds_grid", "execution_backend", "hydrodynamic_model", "failures"):
        assert key in a, key
    assert a["case_name"] == "paper-air"
    problem = json.loads(a["case_json"])
    assert problem["beam"]["length"] == case.beam.length and problem["wall_gap"] == 10e-6
    assert json.loads(a["discretisation_json"]) == dict(case.fem)
    assert a["reynolds_grid"].size == case.table["n"]
    assert a["execution_backend"].startswith("serial")
    assert "SyntheticSqueezeFilmFactory" in a["hydrodynamic_model"]
    assert json.loads(a["failures"]) == {} and a["n_failures"] == 0


def test_values_are_consistent(serial):
    ds = serial.sel(x0=0.5)
    # x0 = 1/2 is a node of the even modes: no PSD, no shift of it; odd modes are seen
    node = ds["is_node"].values
    np.testing.assert_array_equal(node, [False, True, False, True, False, True])
    assert np.all(ds["peak_psd"].values[:, node] == 0)
    assert np.all(np.isnan(ds["psd_shift"].values[:, node]))
    assert np.all(ds["peak_psd"].values[:, ~node] > 0)
    # shift = (box - unbounded) / unbounded
    f, f_ref = ds["peak_frequency"], ds["unbounded_peak_frequency"]
    np.testing.assert_allclose(ds["frequency_shift"], (f - f_ref) / f_ref, rtol=1e-12)
    # the squeeze film damps more as the gap shrinks: Q rises monotonically with the gap
    q = ds["quality_factor"].values[:, ~node]
    assert np.all(np.diff(q, axis=0) > 0)
    assert np.all(ds["floor_gap_over_width"] == ds["floor_gap"] / 0.9e-6)


def test_plain_parameters_without_case(case):
    from hydrofem.fem.geometry import Rectangle

    beam = Beam(length=40e-6, width=0.9e-6, thickness=93e-9, density=2960.0,
                youngs_modulus=300e9, tension=8.5e-6)
    problem = Case.from_parameters(beam, AIR, wall_gap=10e-6, x0=0.25,
                                   frequencies=np.geomspace(1e5, 6e7, 200), n_modes=3,
                                   numerics=Numerics(
                                       section=Rectangle(beam.width, beam.thickness),
                                       reynolds={"re_min": 1e-3, "re_max": 1e2, "n": 12}))
    ds = sweep_floor_gaps(problem, [3e-6, 1e-6], execution=quiet(workers=1),
                          model_factory=SYNTHETIC, **QUIET)
    assert dict(ds.sizes) == {"floor_gap": 2, "x0": 1, "mode": 3}
    np.testing.assert_array_equal(ds["floor_gap"], [1e-6, 3e-6])  # sorted
    assert json.loads(ds.attrs["case_json"])["name"] == "custom"
    assert np.isfinite(ds["peak_frequency"]).all()


def test_floor_gaps_default_to_the_case_s(case):
    ds = sweep_floor_gaps(case, execution=quiet(workers=1), x0=0.25,
                          model_factory=SYNTHETIC, **QUIET)
    np.testing.assert_array_equal(ds["floor_gap"], sorted(case.floor_gaps))
    problem = Case.from_parameters(case.beam, case.fluid, wall_gap=case.wall_gap, x0=case.x0,
                                   frequencies=case.frequencies())
    with pytest.raises(ValueError, match="floor_gaps is required"):
        sweep_floor_gaps(problem, execution=quiet(workers=1), model_factory=SYNTHETIC, **QUIET)


# (every bad backend option is checked in tests/test_parallel.py; two show they reach it)
@pytest.mark.parametrize("kwargs, match", [
    (dict(workers=2, dask_local=2), "at most one"),
    (dict(scheduler="127.0.0.1:8786"), "tcp://HOST:PORT"),
    (dict(x0=1.0), "x0"),
    (dict(model_factory="fem"), "model_factory"),
])
def test_bad_options_raise_value_error(case, kwargs, match):
    with pytest.raises(ValueError, match=match):
        backend = {k: kwargs.pop(k) for k in ("workers", "dask_local", "scheduler")
                   if k in kwargs}
        sweep_floor_gaps(case, GAPS, **{"model_factory": SYNTHETIC, **QUIET, **kwargs},
                         execution=quiet(**backend))


@pytest.mark.parametrize("gaps", [[], [1e-6, 1e-6], [1e-6, -1e-6], [np.nan]])
def test_bad_floor_gaps_raise_value_error(case, gaps):
    with pytest.raises(ValueError, match="floor_gaps"):
        sweep_floor_gaps(case, gaps, execution=quiet(workers=1), model_factory=SYNTHETIC, **QUIET)


# --------------------------------------------------------------------------------------------
# backends: identical results
# --------------------------------------------------------------------------------------------
def test_local_processes_equal_serial(case, serial):
    ds = sweep_floor_gaps(case, GAPS, execution=quiet(workers=2), model_factory=SYNTHETIC, **QUIET)
    assert "workers=2" in ds.attrs["execution_backend"]
    xr.testing.assert_identical(data_only(ds), data_only(serial))


@needs_dask
def test_dask_local_cluster_equals_serial(case, serial):
    ds = sweep_floor_gaps(case, GAPS, execution=quiet(dask_local=2),
                          model_factory=SYNTHETIC, **QUIET)
    assert "LocalCluster" in ds.attrs["execution_backend"]
    xr.testing.assert_identical(data_only(ds), data_only(serial))


@needs_dask
def test_existing_scheduler_equals_serial(case, serial):
    from dask.distributed import LocalCluster

    with LocalCluster(n_workers=1, threads_per_worker=2, processes=True,
                      dashboard_address=None) as cluster:
        ds = sweep_floor_gaps(case, GAPS, execution=quiet(scheduler=cluster.scheduler_address),
                              model_factory=SYNTHETIC, **QUIET)
    assert cluster.scheduler_address in ds.attrs["execution_backend"]
    xr.testing.assert_identical(data_only(ds), data_only(serial))


@needs_dask
def test_unreachable_scheduler_fails_fast(case):
    t0 = time.perf_counter()
    with pytest.raises(SchedulerConnectionError, match="tcp://127.0.0.1:1"):
        sweep_floor_gaps(case, GAPS, execution=quiet(scheduler="tcp://127.0.0.1:1"),
                         model_factory=SYNTHETIC,
                         **QUIET)
    assert time.perf_counter() - t0 < 10.0


def test_cache_is_reused(case, serial, tmp_path):
    first = sweep_floor_gaps(case, GAPS, execution=quiet(workers=1), model_factory=SYNTHETIC)
    files = sorted((tmp_path / "cache").glob("gamma_*.nc"))
    assert len(files) == len(GAPS)  # one Gamma table per floor gap
    second = sweep_floor_gaps(case, GAPS, execution=quiet(workers=1), model_factory=SYNTHETIC)
    xr.testing.assert_identical(data_only(first), data_only(second))
    xr.testing.assert_identical(data_only(first), data_only(serial))


# --------------------------------------------------------------------------------------------
# failures
# --------------------------------------------------------------------------------------------
@pytest.mark.parametrize("workers", [1, 2])
def test_failed_gap_is_nan_with_error_and_one_warning(case, serial, workers):
    factory = SyntheticSqueezeFilmFactory(fail_gaps=(2e-6,))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        ds = sweep_floor_gaps(case, GAPS, execution=quiet(workers=workers),
                              model_factory=factory, **QUIET)
    assert len(caught) == 1, [str(w.message) for w in caught]
    assert issubclass(caught[0].category, SweepWarning)
    assert "1 of 4 floor gaps failed" in str(caught[0].message)
    assert "2e-06 m" in str(caught[0].message)

    np.testing.assert_array_equal(ds["failed"], [False, True, False, False])
    for name in ("peak_frequency", "peak_psd", "quality_factor", "frequency_shift"):
        assert np.isnan(ds[name].sel(floor_gap=2e-6)).all(), name
    failures = json.loads(ds.attrs["failures"])
    assert list(failures) == ["2e-06"]
    assert failures["2e-06"].startswith("ValueError: synthetic failure")
    assert ds.attrs["n_failures"] == 1
    ok = [1e-6, 5e-6, 10e-6]
    xr.testing.assert_identical(data_only(ds).drop_vars("failed").sel(floor_gap=ok),
                                data_only(serial).drop_vars("failed").sel(floor_gap=ok))


def test_all_gaps_failing_still_returns_a_dataset(case):
    factory = SyntheticSqueezeFilmFactory(fail_gaps=tuple(GAPS[:2]))
    with pytest.warns(SweepWarning, match="2 of 2 floor gaps failed"):
        ds = sweep_floor_gaps(case, GAPS[:2], execution=quiet(workers=1),
                              model_factory=factory, **QUIET)
    assert ds["failed"].all() and np.isnan(ds["peak_frequency"]).all()
    assert np.isfinite(ds["unbounded_peak_frequency"]).all()


# --------------------------------------------------------------------------------------------
# netCDF, figure, CLI
# --------------------------------------------------------------------------------------------
def test_save_and_load_round_trip(serial, tmp_path):
    path = save_sweep(serial, tmp_path / "sweep.nc")
    back = load_sweep(path)
    xr.testing.assert_identical(back, serial)


def test_sweep_figure(serial):
    fig = sweep_figure(serial)
    assert len(fig.axes) == 3 * serial.sizes["x0"]  # shift, peak PSD, Q
    assert fig.axes[0].get_xscale() == "linear"  # GAPS are not log-spaced
    log = serial.assign_attrs(floor_gap_spacing="log")
    assert sweep_figure(log).axes[0].get_xscale() == "log"


def make_parser():
    parser = argparse.ArgumentParser(prog="hydrofem")
    add_subcommand(parser.add_subparsers(dest="command"))
    return parser


def test_cli_handler_writes_outputs(tmp_path, capsys):
    out = tmp_path / "out"
    args = make_parser().parse_args([
        "sweep", "paper-air", "--floor-gaps", "1e-6:1e-5:3", "--log", "--x0", "0.25",
        "--workers", "1", "--out", str(out), "--quiet", "--no-cache"])
    assert run_sweep_command(args, model_factory=SYNTHETIC) == 0
    assert sorted(p.name for p in out.iterdir()) == [".hydrofem-files", "sweep.nc",
                                                     "sweep.png"]
    ds = load_sweep(out / "sweep.nc")
    np.testing.assert_allclose(ds["floor_gap"], [1e-6, np.sqrt(1e-11), 1e-5])
    assert ds.attrs["floor_gap_spacing"] == "log"
    np.testing.assert_array_equal(ds["x0"], [0.25])
    text = capsys.readouterr().out
    assert "paper-air" in text and "wrote 2 files" in text
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".out.tmp")]


@pytest.mark.parametrize("argv, match", [
    (["--floor-gaps", "1e-6:0:3"], "STOP"),
    (["--floor-gaps", "1e-6:1e-5:3", "--x0", "1.5"], "x0"),
    (["no-such-case.toml", "--floor-gaps", "1e-6:1e-5:3"], "not found"),
    (["--floor-gaps", "1e-6:1e-5:3", "--scheduler", "localhost"], "tcp://HOST:PORT"),
])
def test_cli_handler_bad_input_raises_value_error_and_writes_nothing(tmp_path, argv, match):
    out = tmp_path / "out"
    args = make_parser().parse_args(["sweep", *argv, "--out", str(out), "--quiet"])
    with pytest.raises(ValueError, match=match):
        run_sweep_command(args, model_factory=SYNTHETIC)
    assert not out.exists()


def test_cli_backends_are_mutually_exclusive(capsys):
    with pytest.raises(SystemExit):
        make_parser().parse_args(["sweep", "--floor-gaps", "1e-6:1e-5:3", "--workers", "1",
                                  "--dask-local", "2"])
    assert "not allowed with" in capsys.readouterr().err


# --------------------------------------------------------------------------------------------
# the real FEM, very coarse
# --------------------------------------------------------------------------------------------
def _fem_unavailable() -> str:
    try:
        import ngsolve  # noqa: F401

        from hydrofem.fem import Box, FEMModel, Rectangle  # noqa: F401
    except Exception as exc:  # noqa: BLE001
        return f"hydrofem.fem / ngsolve not usable: {type(exc).__name__}: {exc}"
    return ""


@pytest.mark.skipif(bool(_fem_unavailable()), reason=_fem_unavailable() or "n/a")
def test_real_fem_coarse(case):
    coarse = dict(order=3, max_reynolds=100.0, section_h=0.1, stokes_layer_resolution=2.0)
    # (its speed is measured by validation/benchmark_sweep.py, not here)
    ds = sweep_floor_gaps(case, [2e-6, 10e-6], x0=0.25, execution=quiet(workers=1),
                          discretisation=coarse, reynolds={"re_min": 1e-2, "re_max": 1e2, "n": 8})
    assert not ds["failed"].any(), ds.attrs["failures"]
    assert ds.attrs["hydrodynamic_model"] == "hydrofem.fem.model.ReducedTableFEMModel"
    assert json.loads(ds.attrs["discretisation_json"]) == coarse
    q = ds["quality_factor"].sel(x0=0.25).values
    # the floor at 2 um damps more than at 10 um; far from it, Q is near the unbounded blade
    assert np.all(q[0] < q[1])
    q_ref = ds["unbounded_quality_factor"].sel(x0=0.25).values
    np.testing.assert_allclose(q[1], q_ref, rtol=0.1)
    shift = ds["frequency_shift"].sel(floor_gap=10e-6).values
    assert np.all(np.abs(shift) < 0.01)
