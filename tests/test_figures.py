"""Figures as a reader sees them: the paper's colours, legends, labels, nothing clipped.

Properties of the matplotlib objects, not pixels: the colour of each curve by its label, the
legend entries, mathtext labels, every artist inside the canvas, legends and insets off the
data.
"""

import dataclasses

import numpy as np
import pytest
from hydrofem.study.case import load_case
from hydrofem.study.sweep import sweep_floor_gaps
from matplotlib.colors import same_color

from hydrofem import AIR, noise_spectrum
from hydrofem.hydrodynamics import SaderBlade
from hydrofem.report.figures import write_gamma_figure
from hydrofem.report.paper import PAPER_BEAM
from hydrofem.report.plotting import (
    FAR_FLOOR_COLOUR,
    NEAR_FLOOR_COLOUR,
    THEORY_COLOUR,
    floor_gap_colours,
    floor_gap_label,
    plot_closeup,
    plot_gamma,
    plot_ringdowns,
    plot_spectrum,
    plot_timeseries,
)
from hydrofem.report.plotting_sweep import sweep_figure
from hydrofem.testing import SyntheticSqueezeFilmFactory, synthetic_gamma_table

GAPS = (10e-6, 2e-6)


def _renderer(fig):
    fig.canvas.draw()
    return fig.canvas.get_renderer()


def assert_not_clipped(fig):
    """Every artist (labels, legend, titles) lies inside the canvas."""
    box = fig.get_tightbbox(_renderer(fig))  # inches
    w, h = fig.get_size_inches()
    assert box.x0 >= -1e-6 and box.y0 >= -1e-6, box
    assert box.x1 <= w + 1e-6 and box.y1 <= h + 1e-6, (box, w, h)


def assert_legend_off_the_axes(fig):
    """The legend(s) overlap no axes (so never the data)."""
    renderer = _renderer(fig)
    legends = fig.legends + [ax.get_legend() for ax in fig.axes if ax.get_legend()]
    assert legends
    for legend in legends:
        box = legend.get_window_extent(renderer)
        for ax in fig.axes:
            assert not box.overlaps(ax.get_window_extent(renderer)), ax


def legend_labels(fig):
    return [t.get_text() for legend in fig.legends for t in legend.get_texts()]


def colour_of(ax, label):
    (line,) = [ln for ln in ax.get_lines() if ln.get_label() == label]
    return line.get_color()


def test_floor_gap_colours_follow_the_paper():
    colours = floor_gap_colours([2e-6, 10e-6, 5e-6])
    assert same_color(colours[10e-6], FAR_FLOOR_COLOUR)  # l_f = l_w: red
    assert same_color(colours[2e-6], NEAR_FLOOR_COLOUR)  # the near floor: blue
    assert same_color(FAR_FLOOR_COLOUR, "tab:red") and same_color(NEAR_FLOOR_COLOUR, "tab:blue")
    assert len(set(colours.values())) == 3
    assert floor_gap_label(2e-6) == r"FEM, $l_f$ = 2 $\mu$m"


def test_gamma_figure_colours_as_in_every_command(tmp_path):
    """``hydrofem run`` and ``hydrofem gamma`` both draw :func:`write_gamma_figure`."""
    table = synthetic_gamma_table(0.9e-6, 93e-9, 10e-6, GAPS, np.geomspace(1e-2, 1e2, 21))
    fig = write_gamma_figure(table, tmp_path / "gamma.png", title=r"$\Gamma$")
    for ax in fig.axes:
        assert same_color(colour_of(ax, "Sader blade (unbounded, zero thickness)")
                          if ax is fig.axes[0] else ax.get_lines()[0].get_color(),
                          THEORY_COLOUR)
    ax = fig.axes[0]
    assert same_color(colour_of(ax, floor_gap_label(10e-6)), FAR_FLOOR_COLOUR)
    assert same_color(colour_of(ax, floor_gap_label(2e-6)), NEAR_FLOOR_COLOUR)
    assert sorted(legend_labels(fig)) == sorted(
        ["Sader blade (unbounded, zero thickness)", floor_gap_label(10e-6),
         floor_gap_label(2e-6)])
    assert fig.axes[1].get_ylabel().startswith(r"$\Gamma''$")
    assert_not_clipped(fig)
    assert_legend_off_the_axes(fig)


@pytest.mark.parametrize("x0, entries", [(0.5, ["odd-$n$ modes"]),
                                         (0.25, ["odd-$n$ modes", "even-$n$ modes"])])
def test_spectrum_legend_only_for_curves_drawn(x0, entries):
    f = np.geomspace(1e6, 5e7, 300)
    s = noise_spectrum(PAPER_BEAM, AIR, SaderBlade(), x0, f, n_modes=5)
    far = (f, 2 * s.psd)
    fig = plot_spectrum(s, comparison={floor_gap_label(10e-6): far},
                        colours={floor_gap_label(10e-6): FAR_FLOOR_COLOUR},
                        label="Sader blade (theory)")
    assert legend_labels(fig) == entries + ["Sader blade (theory)", floor_gap_label(10e-6)]
    ax = fig.axes[0]
    assert same_color(colour_of(ax, "Sader blade (theory)"), THEORY_COLOUR)
    assert same_color(colour_of(ax, floor_gap_label(10e-6)), FAR_FLOOR_COLOUR)
    assert ax.get_title() == rf"$x_0$ = {x0:g}" and ax.get_xlabel() == "$f$ (MHz)"
    assert_not_clipped(fig)
    assert_legend_off_the_axes(fig)


def _ringdown(t, q=26.0, f1=2.5e6):
    return 1e-9 * np.cos(2 * np.pi * f1 * t) * np.exp(-np.pi * f1 * t / q)


def test_ringdown_figure_defines_tau1_keeps_labels_and_inset_off_the_curves():
    tau = 1 / 2.5e6
    t = np.linspace(0.0, 40 * tau, 2000)
    curves = {floor_gap_label(10e-6): (_ringdown(t), FAR_FLOOR_COLOUR),
              floor_gap_label(2e-6): (0.9 * _ringdown(t), NEAR_FLOOR_COLOUR),
              "Sader blade (theory)": (0.95 * _ringdown(t), THEORY_COLOUR)}
    fig = plot_ringdowns(t, curves, force=1e-9, temperature=298.0, tau=tau, inset=(0.0, 3.0))
    main, inset, right = fig.axes[0], main_inset(fig), fig.axes[-1]
    assert r"$\tau_1 = 1/f_1$ = 0.4 $\mu$s" in main.get_xlabel()
    assert right.get_ylabel() == r"$\langle w(x_0,0)\, w(x_0,t)\rangle$ (nm$^2$)"
    assert inset.get_xlabel() and inset.get_ylabel()  # the inset is labelled
    assert_not_clipped(fig)  # the right-axis label was cut before
    assert_legend_off_the_axes(fig)
    # no point of the main curves lies under the inset or its tick and axis labels
    renderer = _renderer(fig)
    box = inset.get_tightbbox(renderer)
    for line in main.get_lines()[:3]:
        xy = main.transData.transform(np.column_stack(line.get_data()))
        inside = ((xy[:, 0] > box.x0) & (xy[:, 0] < box.x1)
                  & (xy[:, 1] > box.y0) & (xy[:, 1] < box.y1))
        assert not inside.any(), line.get_label()


def main_inset(fig):
    (inset,) = fig.axes[0].child_axes
    return inset


def test_timeseries_and_closeup_are_not_clipped():
    tau = 1 / 2.5e6
    t = np.linspace(0.0, 40 * tau, 800)
    fig = plot_timeseries(t, _ringdown(t), 3e-21 * _ringdown(t) / 1e-9, tau=tau, title="t")
    assert fig.axes[0].get_xlabel().startswith(r"$t/\tau_1$")
    assert_not_clipped(fig)
    assert_legend_off_the_axes(fig)
    f = np.linspace(2e6, 3e6, 100)
    fig = plot_closeup(f, {"Sader blade (theory)": (np.ones(100) * 1e-26, THEORY_COLOUR,
                                                    "line")})
    assert_not_clipped(fig)
    assert_legend_off_the_axes(fig)
    # a second model drawn dashed in the colours of the first (reproduce's axial overlay)
    fig = plot_closeup(f, {"a": (np.ones(100) * 1e-26, "C1", "markers"),
                           "a + axial": (np.ones(100) * 2e-26, "C1", "dashed")})
    dashed = [line for line in fig.axes[0].get_lines() if line.get_label() == "a + axial"]
    assert dashed[0].get_linestyle() == "--" and same_color(dashed[0].get_color(), "C1")
    assert_not_clipped(fig)
    with pytest.raises(ValueError, match="style"):
        plot_closeup(f, {"a": (np.ones(100), "C1", "dotted")})


def test_gamma_of_a_single_gap_is_red_and_not_clipped():
    re = np.geomspace(1e-2, 1e2, 80)
    fig = plot_gamma(re, {2e-6: SaderBlade().gamma(re)}, title="t")
    assert same_color(colour_of(fig.axes[0], floor_gap_label(2e-6)), FAR_FLOOR_COLOUR)
    assert_not_clipped(fig)


def test_sweep_figure_readable_with_eleven_modes():
    case = dataclasses.replace(load_case("paper-air"), n_frequencies=200)
    ds = sweep_floor_gaps(case, [2e-6, 5e-6, 10e-6], x0=0.25, workers=1, progress=False,
                          cache=False, model_factory=SyntheticSqueezeFilmFactory())
    fig = sweep_figure(ds)
    labels = [ax.get_ylabel() for ax in fig.axes]
    assert not any(lab == "$f_{p,n}$ (MHz)" for lab in labels)  # no row of flat lines
    assert "shift" in labels[0] or "f_{p,n}^{\\infty}" in labels[0]
    styles = {(line.get_color(), line.get_marker()) for line in fig.axes[0].get_lines()
              if not line.get_label().startswith("_")}
    assert len(styles) == 11  # every mode has its own colour and marker
    assert legend_labels(fig) == [f"$n$ = {n}" for n in range(1, 12)]
    assert fig.axes[-1].get_xlabel() == r"floor gap $l_f$ ($\mu$m)"
    assert_not_clipped(fig)
    assert_legend_off_the_axes(fig)
