"""The study pipeline (hydrofem.study.pipeline.solve): one schema for every study, new coordinates
as
new dimensions. The FEM is replaced by the synthetic squeeze-film model (hydrofem.testing):
what is tested here is the pipeline; the FEM is tested in tests/test_fem.py."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import xarray as xr

from hydrofem import Execution, run_case, solve, sweep_floor_gaps
from hydrofem.study.case import load_case
from hydrofem.study.pipeline import OUTPUTS
from hydrofem.testing import SyntheticSqueezeFilmFactory

SYNTHETIC = SyntheticSqueezeFilmFactory()
QUIET = dict(execution=Execution(workers=1, progress=False), cache=False,
             model_factory=SYNTHETIC)


@pytest.fixture(scope="module")
def case():
    return dataclasses.replace(load_case("paper-air"), n_frequencies=300, n_modes=5)


@pytest.fixture(scope="module")
def wall_sweep(case):
    return solve(case, floor_gaps=[2e-6, 10e-6], sweep={"wall_gap": [5e-6, 10e-6, 20e-6]},
                 outputs=("peaks", "spectra"), **QUIET)


def test_a_new_coordinate_is_a_new_dimension(wall_sweep):
    ds = wall_sweep
    assert ds["peak_frequency"].dims == ("wall_gap", "floor_gap", "x0", "mode")
    assert ds["psd"].dims == ("wall_gap", "floor_gap", "x0", "frequency")
    assert ds["failed"].dims == ("wall_gap", "floor_gap")
    # the unbounded reference has no box: it does not depend on the wall gap
    assert ds["unbounded_peak_frequency"].dims == ("x0", "mode")
    np.testing.assert_array_equal(ds["wall_gap"], [5e-6, 10e-6, 20e-6])
    assert ds["wall_gap"].attrs["units"] == "m"
    assert ds.attrs["sweep_dims"] == "wall_gap"


def test_each_point_of_a_sweep_equals_its_own_study(case, wall_sweep):
    for wall in (5e-6, 20e-6):
        single = solve(dataclasses.replace(case, wall_gap=wall), floor_gaps=[2e-6, 10e-6],
                       outputs=("peaks", "spectra"), **QUIET)
        for name in ("peak_frequency", "peak_psd", "quality_factor", "psd", "frequency_shift"):
            np.testing.assert_array_equal(wall_sweep[name].sel(wall_gap=wall).values,
                                          single[name].values, err_msg=name)


def test_closer_walls_damp_more(wall_sweep):
    # The synthetic model's Couette term coth(q H_w)/q grows as the wall approaches (as the
    # FEM does), most for the fundamental, whose Stokes layer is the thickest: its Q rises
    # with the wall gap, and the change fades once the wall is many Stokes lengths away.
    q = wall_sweep["quality_factor"].sel(floor_gap=10e-6, x0=0.25, mode=1).values
    assert q[0] < q[1] < q[2]
    assert q[2] - q[1] < 1e-2 * (q[1] - q[0])


def test_a_beam_parameter_sweep_moves_the_reference_too(case):
    ds = solve(case, floor_gaps=[5e-6], sweep={"tension": [4e-6, 8.5e-6]}, outputs=("peaks",),
               **QUIET)
    assert ds["unbounded_peak_frequency"].dims == ("tension", "x0", "mode")
    assert ds["natural_frequency"].dims == ("tension", "mode")
    f1 = ds["natural_frequency"].sel(mode=1).values
    assert f1[1] > f1[0]  # more tension, stiffer string
    beam = dataclasses.replace(case.beam, tension=4e-6)
    np.testing.assert_allclose(f1[0], beam.natural_frequencies(1)[0], rtol=1e-14)


def test_run_and_sweep_share_one_schema(case, tmp_path, monkeypatch):
    monkeypatch.setenv("HYDROFEM_CACHE_DIR", str(tmp_path))
    quiet = Execution(workers=1, progress=False)
    sweep = sweep_floor_gaps(case, execution=quiet, model_factory=SYNTHETIC)
    run = run_case(case, execution=quiet, model_factory=SYNTHETIC).dataset
    for name, var in sweep.data_vars.items():
        assert name in run, name
        assert run[name].dims == var.dims, name
        assert run[name].attrs.get("units") == var.attrs.get("units"), name
        xr.testing.assert_allclose(run[name], var)
    assert {"psd", "modal_psd", "ringdown", "autocorrelation", "unbounded_ringdown",
            "gamma_real"} <= set(run.data_vars)


@pytest.mark.parametrize("kwargs, match", [
    (dict(outputs=("peaks", "noise")), "outputs"),
    (dict(outputs=()), "outputs"),
    (dict(sweep={"floor_gap": [1e-6]}), "floor_gaps="),
    (dict(sweep={"x0": [0.3]}), "x0="),
    (dict(sweep={"colour": [1.0]}), "cannot sweep 'colour'"),
    (dict(sweep={"wall_gap": [1e-6, 1e-6]}), "distinct"),
    (dict(sweep={"wall_gap": [-1e-6]}), "wall_gap"),
    (dict(errors="ignore"), "errors"),
])
def test_bad_study_input_raises_value_error(case, kwargs, match):
    with pytest.raises(ValueError, match=match):
        solve(case, **{**QUIET, **kwargs})


def test_outputs_select_variables(case):
    ds = solve(case, floor_gaps=[5e-6], outputs=("gamma",), **QUIET)
    assert "gamma_real" in ds and "peak_frequency" not in ds and "psd" not in ds
    assert set(OUTPUTS) == {"peaks", "spectra", "timeseries", "gamma"}


def test_ringdown_window_grows_for_a_slow_overdamped_decay(case):
    """A squeeze film in a viscous liquid decays far more slowly than the unbounded Q_1 that
    sets the default window (10 tau_1 here): the window is doubled, at the same time step,
    until the ring-down has decayed below RINGDOWN_TAIL in its last tenth."""
    from hydrofem.physics.fluid import Fluid
    from hydrofem.physics.timedomain import RINGDOWN_TAIL, ringdown_tail
    from hydrofem.study.pipeline import ringdown_window

    viscous = dataclasses.replace(case, fluid=Fluid(density=1150.0, viscosity=6e-3),
                                  n_frequencies=200, n_modes=3)
    f1 = viscous.beam.natural_frequencies(1)[0]
    default = ringdown_window(viscous)
    assert default[-1] * f1 == pytest.approx(10.0)
    ds = solve(viscous, floor_gaps=[0.3e-6], x0=[0.25], **QUIET)
    t, w = ds["time"].values, ds["ringdown"].values[0, 0]
    assert t[-1] * f1 >= 20.0
    np.testing.assert_allclose(t[:default.size], default, rtol=1e-12, atol=0)
    assert ringdown_tail(w[:default.size]) > RINGDOWN_TAIL  # cut by the default window
    assert ringdown_tail(w) <= RINGDOWN_TAIL  # the whole decay now
    assert ringdown_tail(ds["unbounded_ringdown"].values[0]) <= RINGDOWN_TAIL
