"""The "FEM + axial flow" column of the reproduce report (hydrofem.report.reproduce, notes).

The pipeline, not the FEM: hydrofem.testing's synthetic box model with the ``axial_flow``
capability stands in for the 2.5D FEM. With ``axial=0`` it does not depend on kappa, so the
axial runs must give the 2D FEM's peaks (eq. M3 with Gamma(kappa) = Gamma reduces to eq. gx);
with ``axial=1`` Gamma falls with kappa like van Eysden & Sader's blade, so the peaks rise.
"""

from __future__ import annotations

import argparse
import dataclasses
import json

import numpy as np
import pytest

from hydrofem import Execution
from hydrofem.cli.reproduce import register as add_reproduce_subcommand
from hydrofem.report.figures import OVERLAY_LABEL
from hydrofem.report.notes import SHARE_THRESHOLD, axial_share
from hydrofem.report.paper import AIR_QUARTER_PEAK_PSD_NM2_PER_GHZ as PSD
from hydrofem.report.reproduce import (
    AXIAL_HYDRODYNAMICS,
    Report,
    build_report,
    paper_cases,
    reproduce,
)
from hydrofem.report.results import run_case
from hydrofem.study.case import load_case
from hydrofem.study.pipeline import gap_label
from hydrofem.testing import SyntheticSqueezeFilmFactory

FLAT = SyntheticSqueezeFilmFactory(axial=0.0)  # declared axial, independent of kappa
RELIEVED = SyntheticSqueezeFilmFactory(axial=1.0)  # Gamma falls with kappa, as the blade's


def _runs(factory, hydrodynamics=AXIAL_HYDRODYNAMICS):
    cases = dict(zip(("air", "water"), paper_cases(), strict=True))
    serial = Execution(workers=1, progress=False)
    two_d = {k: run_case(c, execution=serial, model_factory=factory) for k, c in cases.items()}
    axial = {k: run_case(dataclasses.replace(c, hydrodynamics=hydrodynamics), execution=serial,
                         model_factory=factory) for k, c in cases.items()}
    return two_d, axial


@pytest.fixture(scope="module")
def flat():
    return _runs(FLAT)


@pytest.fixture(scope="module")
def relieved():
    return _runs(RELIEVED)


def _column(table, name):
    i = table.columns.index(name)
    return np.array([np.nan if row[i] is None else row[i] for row in table.rows], dtype=float)


def test_axial_column_beside_the_fem_in_every_peak_table(relieved):
    two_d, axial = relieved
    report = build_report(two_d["air"], two_d["water"], axial=axial)
    assert report.axial == AXIAL_HYDRODYNAMICS
    for key in ("tab:air-x0p25-fn/10um", "tab:air-x0p25-fn/2um", "tab:air-x0p25-gwn/10um",
                "tab:air-x0p25-gwn/2um"):
        t = report.table(key)
        assert t.columns[2].startswith("FEM table") and t.columns[3].startswith(
            "FEM + axial flow")
        assert "d% axial vs sim" in t.columns and "d% axial vs FEM" in t.columns
        assert ("share of sim - theory" in t.columns) == ("gwn" in key)
        assert any("FEM + axial flow: the same" in n for n in t.notes)
    fluid = report.table("tab:fluid-prop")
    assert "f_p,1 FEM + axial flow (MHz)" in fluid.columns and "d% FEM + axial" in fluid.columns
    assert [r[0] for r in fluid.rows] == ["air", "water"]
    md = report.to_markdown()
    assert "FEM + axial flow" in md and f'hydrodynamics = "{AXIAL_HYDRODYNAMICS}"' in md
    data = json.loads(report.to_json())
    assert "FEM + axial flow (nm^2/GHz)" in data["tables"]["tab:air-x0p25-gwn/10um"]["columns"]


@pytest.mark.slow
def test_kappa_independent_model_gives_the_2d_columns(flat):
    two_d, axial = flat
    report = build_report(two_d["air"], two_d["water"], axial=axial)
    for key in ("tab:air-x0p25-fn/10um", "tab:air-x0p25-gwn/2um"):
        t = report.table(key)
        # Gamma independent of kappa: the modal matrix is Gamma delta_nm, eq. M5 is eq. gx
        np.testing.assert_allclose(_column(t, t.columns[3]), _column(t, t.columns[2]),
                                   rtol=1e-6)
    fluid = report.table("tab:fluid-prop")
    np.testing.assert_allclose(_column(fluid, "f_p,1 FEM + axial flow (MHz)"),
                               _column(fluid, "f_p,1 FEM l_f=l_w (MHz)"), rtol=1e-6)


def test_share_is_the_axial_part_of_the_papers_difference(relieved):
    two_d, axial = relieved
    assert axial["air"].dataset.attrs["hydrodynamics"] == AXIAL_HYDRODYNAMICS
    report = build_report(two_d["air"], two_d["water"], axial=axial)
    for gap in ("10um", "2um"):
        t = report.table(f"tab:air-x0p25-gwn/{gap}")
        fem, ax = _column(t, t.columns[2]), _column(t, t.columns[3])
        share = _column(t, "share of sim - theory")
        sim, theory = PSD[f"simulation_{gap}"], PSD[f"theory_{gap}"]
        quoted = np.abs(sim / theory - 1) >= SHARE_THRESHOLD
        assert np.all(np.isnan(share) == ~quoted)  # no share where the paper's difference is tiny
        # recomputed from the printed columns: (axial - FEM) / (sim - theory)
        np.testing.assert_allclose(share[quoted], ((ax - fem) / (sim - theory))[quoted],
                                   rtol=1e-3)
        # the synthetic model's kappa dependence (hydrofem.testing: less added mass, more
        # axial shear) moves the higher modes (larger kappa_n) much more than mode 1
        rise = ax / fem - 1
        assert np.all(rise != 0) and abs(rise[10]) > 10 * abs(rise[0])
        line = next(n for n in t.notes if n.startswith(f"l_f = {gap}: axial flow raises"))
        assert "Left after it" in line


def test_axial_share_definition():
    assert axial_share(1.0, 1.05, 1.10, 1.0) == pytest.approx(0.5)
    assert axial_share(1.0, 0.95, 1.10, 1.0) == pytest.approx(-0.5)
    assert axial_share(1.0, 1.05, 1.005, 1.0) is None  # paper's difference below 1 %


def test_no_axial_report_and_bad_choices(relieved, tmp_path):
    two_d, axial = relieved
    plain = build_report(two_d["air"], two_d["water"])
    assert plain.axial is None
    assert not any("axial" in c for t in plain.tables for c in t.columns)
    with pytest.raises(ValueError, match="axial"):
        build_report(two_d["air"], two_d["water"], axial={"air": axial["air"]})
    with pytest.raises(ValueError, match="axial"):
        build_report(two_d["air"], two_d["water"], axial=two_d)  # 2D results are not axial
    with pytest.raises(ValueError, match="axial"):
        reproduce(tmp_path / "x", progress=False, workers=1, model_factory=FLAT,
                  axial="2d")


def test_cli_adds_the_axial_column_unless_no_axial():
    parser = argparse.ArgumentParser()
    add_reproduce_subcommand(parser.add_subparsers())
    assert parser.parse_args(["reproduce"]).no_axial is False
    assert parser.parse_args(["reproduce", "--no-axial"]).no_axial is True
    assert load_case("paper-air").hydrodynamics == "2d"  # the 2D columns stay 2D


@pytest.fixture(scope="module")
def coarse_air():
    """The paper's air case, coarse (the files, not the physics), in 2D and with axial flow."""
    case = dataclasses.replace(paper_cases()[0], n_modes=3, n_frequencies=400,
                               floor_gaps=(10e-6,))
    serial = Execution(workers=1, progress=False)
    return tuple(run_case(c, execution=serial, model_factory=RELIEVED, cache=False)
                 for c in (case, dataclasses.replace(case, hydrodynamics=AXIAL_HYDRODYNAMICS)))


def test_report_files_draw_each_axial_run_into_its_2d_figures(coarse_air, tmp_path,
                                                              monkeypatch):
    """Each case's figures, with its axial-flow run drawn dashed into them (labelled
    OVERLAY_LABEL, in the colours of the 2D FEM), then its data files, then the axial run's
    data files (no figures of its own), then the report; nothing else in the folder (but
    its hidden manifest)."""
    import hydrofem.report.plotting as plotting

    two_d, axial = coarse_air
    figures = []

    def kept(draw):
        def keep(*args, **kwargs):
            figures.append(draw(*args, **kwargs))
            return figures[-1]
        return keep

    for name in ("plot_ringdowns", "plot_spectrum", "plot_closeup"):
        monkeypatch.setattr(plotting, name, kept(getattr(plotting, name)))
    report = Report(tables=(), results={"a": two_d, "a-axial": axial})
    out = tmp_path / "rep"
    paths = report.write(out, workers=1)  # in this process: the figures are kept above
    names = [p.name for p in paths]
    assert names == ["a_ringdown_x0-0.25.png", "a_spectrum_x0-0.25.png",
                     "a_closeup_x0-0.25.png", "a_results.nc", "a_summary.json",
                     "a_summary.md", "a-axial_results.nc", "a-axial_summary.json",
                     "a-axial_summary.md", "report.md", "report.json"]
    assert sorted(p.name for p in out.iterdir() if not p.name.startswith(".")) == sorted(names)
    assert all(p.parent == out for p in paths)
    assert len(figures) == 3
    for fig in figures:
        lines = {ln.get_label(): ln for ax in fig.axes for ln in ax.get_lines()}
        solid = lines[gap_label(10e-6, mathtext=True)]
        dashed = lines[gap_label(10e-6, OVERLAY_LABEL, mathtext=True)]
        assert dashed.get_linestyle() == "--" and dashed.get_color() == solid.get_color()
        assert not np.array_equal(dashed.get_ydata(), solid.get_ydata())  # the axial run's


def test_axial_runs_unbounded_reference_is_the_2d_runs(coarse_air):
    # Sader's blade in unbounded fluid depends on neither the box nor the hydrodynamics: the
    # axial run's reference columns are the 2D run's, bit for bit
    two_d, axial = coarse_air
    reference = [v for v in two_d.dataset.data_vars if v.startswith("unbounded_")]
    assert reference
    for name in reference:
        np.testing.assert_array_equal(axial.dataset[name].values, two_d.dataset[name].values)


def test_cases_of_one_name_are_refused_before_any_work(tmp_path):
    with pytest.raises(ValueError, match="different names"):  # files of one prefix
        reproduce(tmp_path / "r", progress=False, air="paper-air", water="paper-air")
    assert not (tmp_path / "r").exists()


def test_report_files_are_the_same_from_the_pool_and_in_process(coarse_air, tmp_path):
    """The pool of Report.write writes the files one process writes, in the same order, and
    refuses a worker count that is no positive integer."""
    two_d, axial = coarse_air
    report = Report(tables=(), results={"a": two_d, "a-axial": axial})
    alone = [p.name for p in report.write(tmp_path / "one", workers=1)]
    pooled = [p.name for p in report.write(tmp_path / "two", workers=2)]
    assert pooled == alone
    for name in alone:
        if name.endswith(".json") or name.endswith(".md"):
            assert (tmp_path / "two" / name).read_text() == (tmp_path / "one" / name).read_text()
    with pytest.raises(ValueError, match="workers"):
        report.write(tmp_path / "bad", workers=0)
