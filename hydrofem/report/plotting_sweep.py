"""The floor-gap sweep figure (:func:`sweep_figure`, :func:`plot_sweep`), in the conventions of
:mod:`hydrofem.report.plotting` (constrained layout, legend outside, mathtext units)."""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from ..utils.units import M_TO_UM, PSD_TO_NM2_PER_GHZ
from .plotting import CYCLE_COLOURS, LEGEND, new_figure, save_png, x0_text

__all__ = ["MODE_MARKERS", "plot_sweep", "sweep_figure"]


#: Markers of the modes in :func:`sweep_figure` (with :data:`CYCLE_COLOURS`: 11 modes are
#: told apart by colour and marker).
MODE_MARKERS = ("o", "s", "^", "v", "D", "P", "X", "<", ">", "h", "*")


def sweep_figure(ds):
    """Frequency shift, G_W,p and Q of every mode against the floor gap.

    One column per x0, three rows: the relative shift of the peak frequency from the
    unbounded fluid (%), the peak PSD (nm^2/GHz, log) and Q (log); one line per mode, told
    apart by colour and marker, modes with a node at x0 omitted. Filled markers: a maximum of
    the total spectrum; open: masked by the neighbours. The x axis (floor gap in um) is
    logarithmic when the gaps are log-spaced (``attrs["floor_gap_spacing"] == "log"``). (The
    absolute f_p,n hardly moves with the gap; it is in the dataset and the summary.)

    Parameters
    ----------
    ds : xarray.Dataset
        From :func:`sweep_floor_gaps`.

    Returns
    -------
    matplotlib.figure.Figure
    """
    n_x0, modes = ds.sizes["x0"], ds["mode"].values
    fig = new_figure(4.2 * n_x0 + 1.4, 8.5)
    axes = fig.subplots(3, n_x0, sharex=True, squeeze=False)
    gap_um = ds["floor_gap"].values * M_TO_UM
    rows = (("frequency_shift", 100.0,
             r"$(f_{p,n} - f_{p,n}^{\infty}) / f_{p,n}^{\infty}$ (%)", "linear"),
            ("peak_psd", PSD_TO_NM2_PER_GHZ, "$G_{W,p,n}$ (nm$^2$/GHz)", "log"),
            ("quality_factor", 1.0, "$Q_n$", "log"))
    handles = {}
    for col, x0 in enumerate(ds["x0"].values):
        sel = ds.sel(x0=x0)
        seen = [k for k, n in enumerate(modes) if not bool(sel["is_node"].sel(mode=n))]
        for row, (name, scale, label, yscale) in enumerate(rows):
            ax = axes[row, col]
            for k in seen:
                m = sel.isel(mode=k)
                handles[modes[k]] = _plot_mode(ax, gap_um, m[name].values * scale,
                                               m["is_maximum"].values, k, f"$n$ = {modes[k]}")
            if yscale == "log" and _has_positive(sel[name].values[:, seen]):
                ax.set_yscale("log")
            ax.set_ylabel(label)
            ax.grid(True, which="both", alpha=0.3)
        title = f"{ds.attrs.get('case_name', '')}: {x0_text(x0)}".lstrip(": ")
        axes[0, col].set_title(title)
        axes[-1, col].set_xlabel(r"floor gap $l_f$ ($\mu$m)")
        if ds.attrs.get("floor_gap_spacing") == "log":
            axes[-1, col].set_xscale("log")
    if handles:
        order = sorted(handles)
        fig.legend([handles[n] for n in order], [f"$n$ = {n}" for n in order],
                   title="mode (filled: maximum\nof the total; open:\nmasked)",
                   title_fontsize="small", **LEGEND)
    return fig


def _has_positive(values: np.ndarray) -> bool:
    return bool(np.any(np.isfinite(values) & (values > 0)))


def _plot_mode(ax, x, y, is_maximum, k, label):
    colour = CYCLE_COLOURS[k % len(CYCLE_COLOURS)]
    marker = MODE_MARKERS[k % len(MODE_MARKERS)]
    (line,) = ax.plot(x, y, "-", color=colour, marker=marker, mfc=colour, ms=4.5, lw=1.2,
                      label=label, markevery=np.flatnonzero(is_maximum).tolist())
    masked = ~is_maximum & np.isfinite(y)
    ax.plot(x[masked], y[masked], ls="none", marker=marker, mfc="none", color=colour, ms=4.5)
    return line


def plot_sweep(ds, path=None) -> Figure:
    """:func:`sweep_figure`, saved as PNG to ``path`` if given."""
    fig = sweep_figure(ds)
    save_png(fig, path)
    return fig
