"""Smoke tests of hydrofem.report.plotting: figures are built from given data and saved as PNG."""

import numpy as np

from hydrofem import AIR, noise_spectrum
from hydrofem.hydrodynamics import SaderBlade, SaderCylinder
from hydrofem.report.paper import PAPER_BEAM
from hydrofem.report.plotting import plot_gamma, plot_spectrum, plot_timeseries

PNG = b"\x89PNG\r\n\x1a\n"


def test_plot_spectrum_with_comparison(tmp_path):
    f = np.geomspace(1e6, 5e7, 400)
    s = noise_spectrum(PAPER_BEAM, AIR, SaderBlade(), 0.5, f, n_modes=5)
    other = noise_spectrum(PAPER_BEAM, AIR, SaderCylinder(), 0.5, f, n_modes=5)
    fig = plot_spectrum(s, tmp_path / "s.png", title="t",
                        comparison={"cylinder": other, "pair": (f, 2 * s.psd)})
    assert (tmp_path / "s.png").read_bytes()[:8] == PNG
    ax = fig.axes[0]
    assert ax.get_xscale() == ax.get_yscale() == "log"
    assert ax.get_xlabel() == "$f$ (MHz)"
    # 3 excited modes (2 and 4 are nodes) + total + 2 comparison curves
    assert len(ax.lines) == 3 + 1 + 2


def test_plot_timeseries_and_gamma(tmp_path):
    t = np.linspace(0, 4e-6, 200)
    w = 1e-9 * np.cos(2 * np.pi * 2.5e6 * t) * np.exp(-t / 2e-6)
    fig = plot_timeseries(t, w, 3e-21 * w / 1e-9, tmp_path / "t.png", tau=1 / 2.5e6)
    assert (tmp_path / "t.png").read_bytes()[:8] == PNG
    assert fig.axes[0].get_xlim()[1] == np.float64(10.0)
    re = np.geomspace(1e-2, 1e2, 50)
    fig = plot_gamma(re, {2e-6: (re[::10], SaderCylinder().gamma(re[::10]))},
                     tmp_path / "g.png", theory={"blade": SaderBlade().gamma(re)})
    assert (tmp_path / "g.png").read_bytes()[:8] == PNG
    assert len(fig.axes) == 2 and fig.axes[1].get_ylabel() == r"$\Gamma''$ (damping)"
