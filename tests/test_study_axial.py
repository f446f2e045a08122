"""Axial flow through the study (Contract 2): Case.hydrodynamics "diagonal" / "full" give the
2D schema with the coupled spectrum. The FEM is replaced by the synthetic squeeze-film model
with a kappa dependence (hydrofem.testing); the 2.5D FEM is tested in tests/test_fem.py."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from hydrofem import Execution, run_case, solve
from hydrofem.physics.modal import sine_coefficients
from hydrofem.report.summary import summary_dict
from hydrofem.study.case import load_case
from hydrofem.tables import GammaTable
from hydrofem.tables.axial import AxialGammaTable
from hydrofem.tables.grid import axial_wavenumber_grid
from hydrofem.testing import SyntheticSqueezeFilmFactory, SyntheticSqueezeFilmModel

AXIAL = SyntheticSqueezeFilmFactory(axial=1.0)
FLAT = SyntheticSqueezeFilmFactory(axial=0.0)  # kappa-independent, with the capability
QUIET = dict(execution=Execution(workers=1, progress=False), cache=False)
J = 16


@pytest.fixture(scope="module")
def case():
    return dataclasses.replace(load_case("paper-air"), n_frequencies=300, n_modes=5,
                               n_harmonics=J)


@pytest.fixture(scope="module")
def flat(case):
    out = {kind: solve(dataclasses.replace(case, hydrodynamics=kind), model_factory=FLAT,
                       outputs=("peaks", "spectra", "timeseries"), floor_gaps=[2e-6],
                       x0=[0.25], **QUIET)
           for kind in ("2d", "diagonal", "full")}
    return out


def test_kappa_independent_axial_paths_equal_the_2d_path(case, flat):
    """With Gamma independent of kappa, "diagonal" is eq. gx term by term (round-off) and
    "full" is eq. gx up to the Parseval deficit of the J-harmonic expansion:
    Gamma_nm = Gamma sum_j c_nj c_mj / 2 = Gamma (delta_nm - e_nm), |e_nm| <= the deficit."""
    two, diag, full = flat["2d"], flat["diagonal"], flat["full"]
    c = sine_coefficients(case.beam, case.n_modes, J)
    deficit = np.max(np.abs(0.5 * c @ c.T - np.eye(case.n_modes)))
    assert 1e-12 < deficit < 1e-3
    for name in ("peak_frequency", "peak_psd", "quality_factor", "psd", "autocorrelation",
                 "ringdown"):
        a, b = two[name].values, diag[name].values
        # the two peak searches (Spectrum.peaks, CoupledSpectrum.peaks) stop their Brent
        # refinement at ~1e-7 in f (G_p, quadratic at the maximum: (Q 1e-7)^2 ~ 1e-9); the
        # spectra are the same sums: round-off; the time series use a quadrature grid centred
        # on the (differently refined) peaks: C(t) is grid-independent to ~1e-7 C(0)
        # (tests/test_timedomain.py), here measured 2e-12
        rtol = {"peak_frequency": 1e-6, "quality_factor": 1e-6, "peak_psd": 1e-8}.get(name, 1e-9)
        atol = (1e-9 if name in ("autocorrelation", "ringdown") else 1e-12) * np.nanmax(abs(a))
        np.testing.assert_allclose(b, a, rtol=rtol, atol=atol, err_msg=name)
        # the response is smooth in Gamma_nm: a relative change e gives at most ~Q e at a peak
        np.testing.assert_allclose(full[name].values, a, rtol=300 * deficit,
                                   atol=300 * deficit * np.nanmax(np.abs(a)), err_msg=name)
    np.testing.assert_allclose(diag["modal_psd"].values, two["modal_psd"].values, rtol=1e-9)


def test_schema_and_attrs_are_those_of_2d(case, flat):
    two, full = flat["2d"], flat["full"]
    for name in two.data_vars:
        assert name in full and full[name].dims == two[name].dims, name
    assert full.attrs["hydrodynamics"] == "full" and full.attrs["n_harmonics"] == J
    assert flat["diagonal"].attrs["n_harmonics"] == 0 and two.attrs["hydrodynamics"] == "2d"
    # summary.json: J, or null where no harmonic sum is used (netCDF attrs hold 0 there)
    assert summary_dict(full)["n_harmonics"] == J
    assert summary_dict(flat["diagonal"])["n_harmonics"] is None
    assert summary_dict(two)["n_harmonics"] is None


def test_diagonal_and_full_differ_where_couplings_exist(case):
    ds = {kind: solve(dataclasses.replace(case, hydrodynamics=kind), model_factory=AXIAL,
                      outputs=("peaks", "gamma"), floor_gaps=[2e-6], **QUIET)
          for kind in ("2d", "diagonal", "full")}
    g2, gd, gf = (ds[k]["peak_psd"].sel(x0=0.25).values[0] for k in ("2d", "diagonal", "full"))
    assert np.all(np.abs(gd / g2 - 1) > 1e-4)   # axial flow changes every peak
    assert np.all(np.abs(gf / gd - 1) > 1e-6)   # the couplings and the harmonic sum
    assert ds["full"]["axial_gamma_real"].dims == ("floor_gap", "axial_wavenumber", "reynolds")
    kappa = ds["full"]["axial_wavenumber"].values
    np.testing.assert_array_equal(kappa, axial_wavenumber_grid(case.beam, J, case.n_modes))
    np.testing.assert_array_equal(ds["full"]["gamma_real"].values,
                                  ds["full"]["axial_gamma_real"].values[:, 0])


def test_bad_input_names_the_parameter(case):
    with pytest.raises(ValueError, match="hydrodynamics must be one of"):
        solve(dataclasses.replace(case, hydrodynamics="3d"), model_factory=AXIAL, **QUIET)
    with pytest.raises(ValueError, match="n_harmonics"):
        dataclasses.replace(case, hydrodynamics="full", n_harmonics=3)
    two_d = SyntheticSqueezeFilmFactory()  # a 2D-only model
    with pytest.raises(ValueError, match="hydrodynamics='full' needs a model with axial flow"):
        solve(dataclasses.replace(case, hydrodynamics="full"), model_factory=two_d, **QUIET)


def test_axial_table_interpolates_in_kappa_and_refuses_outside():
    """Against the synthetic model at mid-nodes (in u) and between Re nodes; kappa beyond the
    nodes is a ValueError naming axial_wavenumber (no 2D fallback)."""
    from hydrofem.fem.geometry import Rectangle
    from hydrofem.report.paper import PAPER_BEAM

    re = np.geomspace(1e-3, 1e2, 41)
    # spacing 0.25 (38 nodes) for the accuracy claim; the default 0.5 (20 nodes) gives 1.9e-5
    kappa = axial_wavenumber_grid(PAPER_BEAM, 128, 11, spacing=0.25)
    table = AxialGammaTable.build(Rectangle(0.9e-6, 93e-9), 10e-6, [2e-6, 10e-6], re, kappa,
                                  model_factory=AXIAL, progress=False, cache=False, workers=1)
    assert isinstance(table, AxialGammaTable) and table.values.shape == (2, kappa.size, 41)
    model = table.at_floor_gap(2e-6)
    assert model.axial_flow
    exact = SyntheticSqueezeFilmModel(0.9e-6, 2e-6, 10e-6, axial=1.0)
    mid = np.sqrt(kappa[1:] * kappa[:-1])[1:]
    got = model.gamma(re[:, None], mid[None, :])
    want = exact.gamma(re[:, None], mid[None, :])
    # synthetic Gamma(kappa) is as smooth as the FEM's; 38 nodes: <= 1e-6 (measured 2e-7)
    assert np.max(np.abs(got / want - 1)) < 1e-6
    np.testing.assert_allclose(model.gamma(re, 0.0), table.at_wavenumber(0.0).gamma(re, 2e-6),
                               rtol=1e-14)
    with pytest.raises(ValueError, match=r"axial_wavenumber must lie in the table's range"):
        model.gamma(1.0, kappa[-1] * 1.01)


def test_axial_cache_round_trip(tmp_path, monkeypatch):
    from hydrofem.fem.geometry import Rectangle

    monkeypatch.setenv("HYDROFEM_CACHE_DIR", str(tmp_path))
    re, kappa = np.geomspace(1e-2, 1e2, 8), np.array([0.0, 0.1, 0.5, 1.0])
    args = (Rectangle(0.9e-6, 93e-9), 10e-6, [2e-6], re)
    first = AxialGammaTable.build(*args, kappa, model_factory=AXIAL, workers=1,
                             progress=False)
    # two files: the axial one and the 2D table whose values are its kappa = 0 row
    names = sorted(p.name for p in tmp_path.iterdir())
    assert len(names) == 2 and sum("kappa0-1x4" in n for n in names) == 1
    again = AxialGammaTable.build(*args, kappa, model_factory=AXIAL, workers=1,
                                  progress=False)
    np.testing.assert_array_equal(again.values, first.values)
    two_d = GammaTable.build(*args, model_factory=AXIAL, workers=1, progress=False)  # a hit
    assert len(list(tmp_path.iterdir())) == 2
    # kappa = 0 is the 2D table bit for bit (the 2D and axial studies share their Gamma there)
    np.testing.assert_array_equal(first.values[:, 0, :], two_d.values)


def test_run_case_views_and_summary(case):
    res = run_case(dataclasses.replace(case, hydrodynamics="full", x0=(0.25,),
                                       floor_gaps=(2e-6,)), model_factory=AXIAL,
                   **QUIET)
    view = res.fem[(2e-6, 0.25)]
    rows = view.spectrum.evaluate(res.case.frequencies()[:50])
    np.testing.assert_allclose(rows.sum(axis=0), view.spectrum.psd[:50], rtol=1e-12)
    assert view.peaks[0].frequency == float(res.dataset["peak_frequency"].values[0, 0, 0])
    text = res.summary_table()
    assert f"hydrodynamics: full (axial flow, modal matrix Gamma_nm, J = {J} harmonics)" in text
    assert res.to_dict()["hydrodynamics"] == "full" and res.to_dict()["n_harmonics"] == J


def test_axial_relief_figure_draws_the_table_ratios(case, tmp_path):
    # gamma_axial.png of an axial run (hydrofem run): per floor gap and mode n in {1, 3, 5},
    # Gamma(Re, kappa_n) / Gamma(Re, 0) part by part, read back from the drawn lines against
    # the run's own axial table; a 2D run draws no such figure
    from hydrofem.physics.modal import mode_wavenumbers
    from hydrofem.report.figures import write_axial_relief_figure

    res = run_case(dataclasses.replace(case, hydrodynamics="diagonal", x0=(0.25,)),
                   model_factory=AXIAL, **QUIET)
    (tmp_path / "axial").mkdir()
    (tmp_path / "flat").mkdir()
    names = res.write_files(tmp_path / "axial")
    assert "gamma_axial.png" in names and (tmp_path / "axial" / "gamma_axial.png").stat().st_size
    fig = write_axial_relief_figure(res, None)
    ax_re, ax_im = fig.axes[:2]
    kappa = mode_wavenumbers(case.beam, case.n_modes)
    lines = iter(zip(ax_re.get_lines(), ax_im.get_lines(), strict=True))
    for g in sorted(res.floor_gaps, reverse=True):
        model = res.axial_table.at_floor_gap(g)
        for n in (1, 3, 5):
            real, imag = next(lines)
            re = real.get_xdata()
            gamma, two_d = model.gamma(re, axial_wavenumber=kappa[n - 1]), model.gamma(re)
            np.testing.assert_allclose(real.get_ydata(), gamma.real / two_d.real, rtol=1e-12)
            np.testing.assert_allclose(imag.get_ydata(), gamma.imag / two_d.imag, rtol=1e-12)
    flat = run_case(dataclasses.replace(case, x0=(0.25,)), model_factory=AXIAL, **QUIET)
    flat_names = flat.write_files(tmp_path / "flat")
    assert "gamma.png" in flat_names and "gamma_axial.png" not in flat_names
    with pytest.raises(ValueError, match="axial-flow run"):
        write_axial_relief_figure(flat, None)
    from hydrofem.report.plotting import plot_axial_relief

    with pytest.raises(ValueError, match="differ"):
        plot_axial_relief([1.0, 2.0], {"c": (np.ones(3), "k", "-")})


def test_cli_sweep_carries_the_hydrodynamics(tmp_path, capsys):
    import argparse

    from hydrofem.cli import CommandError
    from hydrofem.cli.sweep import register, sweep_command
    from hydrofem.utils.io import load_dataset

    parser = argparse.ArgumentParser(prog="hydrofem")
    register(parser.add_subparsers(dest="command"))
    common = ["sweep", "paper-air", "--floor-gaps", "2e-6:1e-5:2", "--x0", "0.25",
              "--workers", "1", "--quiet", "--no-cache", "--out", str(tmp_path / "out")]
    args = parser.parse_args([*common, "--hydrodynamics", "full", "--harmonics", "24"])
    assert sweep_command(args, model_factory=AXIAL) == 0
    ds = load_dataset(tmp_path / "out" / "sweep.nc")
    assert ds.attrs["hydrodynamics"] == "full" and ds.attrs["n_harmonics"] == 24
    assert "hydrodynamics: full (axial flow, modal matrix Gamma_nm, J = 24" in \
        capsys.readouterr().out
    with pytest.raises(CommandError, match="--harmonics J must be >= n_modes"):
        sweep_command(parser.parse_args([*common, "--hydrodynamics", "full", "--harmonics",
                                         "4"]), model_factory=AXIAL)
    with pytest.raises(CommandError, match="--harmonics J is used only with --hydrodynamics full"):
        sweep_command(parser.parse_args([*common, "--hydrodynamics", "diagonal", "--harmonics",
                                         "24"]), model_factory=AXIAL)
    with pytest.raises(SystemExit):
        parser.parse_args([*common, "--hydrodynamics", "3d"])
