"""Figures of computed results (matplotlib, Agg; no physics is computed here).

Every function takes already computed data, returns a :class:`matplotlib.figure.Figure` and,
if ``path`` is given, saves it as PNG at :data:`DPI`. Figures are created without
``matplotlib.pyplot``, so no global state or GUI backend is involved and nothing leaks between
calls.

* :func:`plot_spectrum` — G_W (nm^2/GHz) vs f (MHz), log-log, with the modal terms (odd modes
  gray, even modes red, as in the paper's Figs. 3-5) and optional comparison curves.
* :func:`plot_timeseries` — ring-down W (nm, left axis) and autocorrelation C (nm^2, right).
* :func:`plot_gamma` — Gamma' and Gamma'' vs Re, log-log, one panel each.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from .constants import BOLTZMANN
from .units import HZ_TO_MHZ, M2_TO_NM2, M_TO_NM, M_TO_UM, PSD_TO_NM2_PER_GHZ, S_TO_US

#: Resolution of saved PNGs.
DPI = 150

ODD_MODE_COLOUR = "0.6"
EVEN_MODE_COLOUR = "#d9544f"
TOTAL_COLOUR = "black"
#: Colours of comparison curves, in order (the paper's: red for the floor at l_f = l_w, blue
#: for the close floor; ``hydrofem run`` passes the floor gaps from the largest down).
COMPARISON_COLOURS = ("#d62728", "#1f77b4", "#2ca02c", "#9467bd", "#ff7f0e", "#17becf")
#: Lower limit of the PSD axis relative to the maximum of the total (the modal terms' far tails
#: would otherwise stretch the axis over tens of decades).
PSD_DYNAMIC_RANGE = 1e-7


def _new_figure(width: float, height: float, **kwargs) -> Figure:
    fig = Figure(figsize=(width, height), **kwargs)
    FigureCanvasAgg(fig)
    return fig


def _save(fig: Figure, path) -> None:
    if path is not None:
        fig.savefig(Path(path), dpi=DPI, format="png")


def plot_spectrum(spectrum, path=None, title: str | None = None, comparison=None,
                  show_modes: bool = True, label: str = "total") -> Figure:
    """Noise spectrum G_W(x0, f) with its modal contributions, log-log.

    Parameters
    ----------
    spectrum : Spectrum
        From :func:`hydrofem.noise_spectrum` (uses ``frequencies`` in Hz, ``psd`` and
        ``modal_psd`` in m^2/Hz).
    path : str or Path, optional
        Where to save the PNG.
    title : str, optional
        Figure title (default: ``"x0 = ..."``).
    comparison : Mapping[str, Spectrum or (frequencies, psd)], optional
        Extra total spectra to overlay (e.g. other floor gaps), label -> a Spectrum or a pair of
        arrays (Hz, m^2/Hz).
    show_modes : bool
        Draw the modal terms (odd modes gray, even modes red; dashed).
    label : str
        Legend label of the main total spectrum.

    Returns
    -------
    matplotlib.figure.Figure
    """
    f_mhz = np.asarray(spectrum.frequencies) * HZ_TO_MHZ
    total = np.asarray(spectrum.psd) * PSD_TO_NM2_PER_GHZ
    fig = _new_figure(7.0, 4.5, layout="constrained")
    ax = fig.add_subplot()
    if show_modes:
        for i, term in enumerate(np.asarray(spectrum.modal_psd)):
            if not np.any(term > 0):  # a node: the mode is not seen at x0
                continue
            odd = i % 2 == 0  # i = n - 1
            ax.loglog(f_mhz, term * PSD_TO_NM2_PER_GHZ, lw=0.8, ls="--",
                      color=ODD_MODE_COLOUR if odd else EVEN_MODE_COLOUR)
        ax.plot([], [], lw=0.8, ls="--", color=ODD_MODE_COLOUR, label="odd modes")
        ax.plot([], [], lw=0.8, ls="--", color=EVEN_MODE_COLOUR, label="even modes")
    ax.loglog(f_mhz, total, lw=1.6, color=TOTAL_COLOUR, label=label)
    top = float(np.max(total))
    for j, (name, curve) in enumerate((comparison or {}).items()):
        freqs, psd = _as_curve(curve)
        values = psd * PSD_TO_NM2_PER_GHZ
        top = max(top, float(np.max(values)))
        ax.loglog(freqs * HZ_TO_MHZ, values, lw=1.2,
                  color=COMPARISON_COLOURS[j % len(COMPARISON_COLOURS)], label=name)
    bottom = max(float(np.min(total[total > 0])) / 3.0, top * PSD_DYNAMIC_RANGE)
    ax.set_ylim(bottom, top * 3.0)
    ax.set_xlim(f_mhz[0], f_mhz[-1])
    ax.set_xlabel("f (MHz)")
    ax.set_ylabel(r"$G_W$ (nm$^2$/GHz)")
    ax.set_title(title if title is not None else f"x0 = {spectrum.x0:g}")
    ax.grid(True, which="major", alpha=0.3)
    ax.legend(fontsize="small", loc="lower left")
    _save(fig, path)
    return fig


def _as_curve(curve) -> tuple[np.ndarray, np.ndarray]:
    if hasattr(curve, "frequencies") and hasattr(curve, "psd"):
        return np.asarray(curve.frequencies, dtype=float), np.asarray(curve.psd, dtype=float)
    freqs, psd = curve
    freqs, psd = np.asarray(freqs, dtype=float), np.asarray(psd, dtype=float)
    if freqs.shape != psd.shape:
        raise ValueError(f"comparison curve: frequencies {freqs.shape} and psd {psd.shape} "
                         f"differ in shape")
    return freqs, psd


def plot_timeseries(times, ringdown, autocorrelation, path=None, tau: float | None = None,
                    title: str | None = None) -> Figure:
    """Ring-down W(x0, t) (nm, left axis) and autocorrelation C(t) (nm^2, right axis).

    Parameters
    ----------
    times : array_like
        t in s.
    ringdown : array_like
        W(x0, t) in m.
    autocorrelation : array_like
        C(t) in m^2.
    path : str or Path, optional
        Where to save the PNG.
    tau : float, optional
        Time unit in s (e.g. tau_1 = 1 / f_1); the axis then shows t / tau_1. Default: us.
    title : str, optional
        Figure title.
    """
    t = np.asarray(times, dtype=float)
    w = np.asarray(ringdown, dtype=float)
    c = np.asarray(autocorrelation, dtype=float)
    if not (t.shape == w.shape == c.shape):
        raise ValueError(f"times {t.shape}, ringdown {w.shape} and autocorrelation {c.shape} "
                         f"must have the same shape")
    if tau is not None:
        if not (np.isfinite(tau) and tau > 0):
            raise ValueError(f"tau must be a finite number > 0 (in s), got {tau!r}")
        x, xlabel = t / tau, r"$t/\tau_1$"
    else:
        x, xlabel = t * S_TO_US, r"$t$ ($\mu$s)"
    fig = _new_figure(7.0, 4.0, layout="constrained")
    ax = fig.add_subplot()
    ax.plot(x, w * M_TO_NM, color=TOTAL_COLOUR, lw=1.0, label="ring-down W")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(r"$W(x_0, t)$ (nm)")
    ax.axhline(0.0, color="0.8", lw=0.6)
    right = ax.twinx()
    right.plot(x, c * M2_TO_NM2, color=EVEN_MODE_COLOUR, lw=1.0, ls="--",
               label="autocorrelation C")
    right.set_ylabel(r"$C(t)$ (nm$^2$)", color=EVEN_MODE_COLOUR)
    right.tick_params(axis="y", colors=EVEN_MODE_COLOUR)
    ax.set_xlim(x[0], x[-1])
    handles = ax.get_legend_handles_labels()[0] + right.get_legend_handles_labels()[0]
    ax.legend(handles=handles, fontsize="small", loc="upper right")
    if title:
        ax.set_title(title)
    _save(fig, path)
    return fig


def plot_gamma(reynolds, curves: Mapping, path=None, title: str | None = None) -> Figure:
    """Gamma'(Re) and Gamma''(Re), log-log, in two panels.

    Parameters
    ----------
    reynolds : array_like
        Re of the curves given as plain arrays.
    curves : Mapping[str, complex array or (reynolds, complex array)]
        label -> Gamma on ``reynolds``, or a pair (its own Re, Gamma) (e.g. table nodes).
        Non-positive parts cannot be shown on log axes and are left out.
    path : str or Path, optional
        Where to save the PNG.
    title : str, optional
        Figure title.
    """
    re_shared = np.asarray(reynolds, dtype=float)
    fig = _new_figure(9.0, 4.0, layout="constrained")
    ax_re, ax_im = fig.subplots(1, 2)
    for j, (name, curve) in enumerate(curves.items()):
        if isinstance(curve, tuple):
            re, gamma = np.asarray(curve[0], dtype=float), np.asarray(curve[1])
        else:
            re, gamma = re_shared, np.asarray(curve)
        if re.shape != gamma.shape:
            raise ValueError(f"curve {name!r}: Re {re.shape} and Gamma {gamma.shape} differ in "
                             f"shape")
        colour = COMPARISON_COLOURS[j % len(COMPARISON_COLOURS)]
        style = {"marker": "o", "ms": 3, "ls": "none"} if re.size < 60 else {"lw": 1.3}
        for ax, part in ((ax_re, gamma.real), (ax_im, gamma.imag)):
            ax.loglog(re, np.where(part > 0, part, np.nan), color=colour, label=name, **style)
    ax_re.set_ylabel(r"$\Gamma'$")
    ax_im.set_ylabel(r"$\Gamma''$")
    for ax in (ax_re, ax_im):
        ax.set_xlabel("Re")
        ax.grid(True, which="major", alpha=0.3)
    ax_re.legend(fontsize="small")
    if title:
        fig.suptitle(title)
    _save(fig, path)
    return fig


def plot_ringdowns(times, curves: Mapping, force: float, temperature: float, tau: float,
                   path=None, title: str | None = None, inset: tuple | None = None):
    """Several ring-downs W(x0, t) (nm, left axis) with the autocorrelation C on the right axis.

    C = k_B T W / F0 (eq. ``eq:auto``), so one curve per model serves both axes, as in the
    paper's Figs. 2a-5a.

    Parameters
    ----------
    times : ndarray
        t in s.
    curves : Mapping[str, (ndarray, colour)]
        label -> (W in m, matplotlib colour).
    force : float
        F0 in N (W(x0, 0) / static compliance).
    temperature : float
        T in K.
    tau : float
        Time unit tau_1 in s (the axis shows t / tau_1).
    path : path-like, optional
        PNG to write.
    title : str, optional
        Figure title.
    inset : (t_lo, t_hi) in units of tau, optional
        Draw an inset close-up of that window (the paper's Fig. 5a inset).
    """
    x = np.asarray(times) / tau
    fig = _new_figure(7.0, 4.2)
    fig.subplots_adjust(left=0.1, right=0.88, bottom=0.12, top=0.92)
    ax = fig.add_subplot()
    for label, (w, colour) in curves.items():
        ax.plot(x, np.asarray(w) * M_TO_NM, color=colour, lw=1.0, label=label)
    ax.axhline(0.0, color="0.6", lw=0.6, ls="--")
    ax.set_xlim(x[0], x[-1])
    ax.set_xlabel(r"$t/\tau_1$")
    ax.set_ylabel(r"$W(x_0, t)$ (nm)")
    right = ax.twinx()
    lo, hi = ax.get_ylim()
    scale = BOLTZMANN * temperature / force * M2_TO_NM2 / M_TO_NM  # W in nm -> C in nm^2
    right.set_ylim(lo * scale, hi * scale)
    right.set_ylabel(r"$\langle w(x_0,0)\, w(x_0,t)\rangle$ (nm$^2$)")
    ax.legend(fontsize="small", loc="lower right")
    if inset is not None:
        sub = ax.inset_axes([0.5, 0.56, 0.47, 0.38])
        sel = (x >= inset[0]) & (x <= inset[1])
        for _, (w, colour) in curves.items():
            sub.plot(x[sel], np.asarray(w)[sel] * M_TO_NM, color=colour, lw=0.9)
        sub.tick_params(labelsize="x-small")
    if title:
        ax.set_title(title)
    _save(fig, path)
    return fig


def plot_closeup(frequencies, curves: Mapping, path=None, title: str | None = None) -> Figure:
    """Low-frequency close-up of G_W (linear f in MHz, log G in nm^2/GHz; paper Fig. 3).

    Parameters
    ----------
    frequencies : ndarray
        f in Hz.
    curves : Mapping[str, (psd, colour, style)]
        label -> (G_W in m^2/Hz on ``frequencies``, colour, "line" or "markers").
    path : path-like, optional
        PNG to write.
    title : str, optional
        Figure title.
    """
    f = np.asarray(frequencies) * HZ_TO_MHZ
    fig = _new_figure(6.0, 4.0)
    fig.subplots_adjust(left=0.16, right=0.97, bottom=0.12, top=0.92)
    ax = fig.add_subplot()
    for label, (psd, colour, style) in curves.items():
        g = np.asarray(psd) * PSD_TO_NM2_PER_GHZ
        if style == "markers":
            ax.semilogy(f, g, ls="none", marker="o", ms=2.5, markevery=12, color=colour,
                        label=label)
        else:
            ax.semilogy(f, g, color=colour, lw=1.4, label=label)
    ax.set_xlabel("f (MHz)")
    ax.set_ylabel(r"$G_W$ (nm$^2$/GHz)")
    if title:
        ax.set_title(title)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small")
    _save(fig, path)
    return fig


def sweep_figure(ds):
    """f_p, G_W,p, Q and the frequency shift of every mode against the floor gap.

    One column per x0, four rows: peak frequency (MHz), peak PSD (nm^2/GHz, log), Q (log) and
    the relative shift of the peak frequency from the unbounded fluid (%); one line per mode,
    modes with a node at x0 omitted. Filled markers: a maximum of the total spectrum; open:
    masked by the neighbours. The x axis (floor gap in um) is logarithmic when the gaps are
    log-spaced (``attrs["floor_gap_spacing"] == "log"``).

    Parameters
    ----------
    ds : xarray.Dataset
        From :func:`sweep_floor_gaps`.

    Returns
    -------
    matplotlib.figure.Figure
    """
    from matplotlib import colormaps

    n_x0, modes = ds.sizes["x0"], ds["mode"].values
    fig = _new_figure(4.2 * n_x0 + 1.2, 11.0, layout="constrained")
    axes = fig.subplots(4, n_x0, sharex=True, squeeze=False)
    gap_um = ds["floor_gap"].values * M_TO_UM
    colours = colormaps["viridis"](np.linspace(0.0, 0.9, modes.size))
    rows = (("peak_frequency", HZ_TO_MHZ, "$f_{p,n}$ (MHz)", "linear"),
            ("peak_psd", PSD_TO_NM2_PER_GHZ, "$G_{W,p,n}$ (nm$^2$/GHz)", "log"),
            ("quality_factor", 1.0, "$Q_n$", "log"),
            ("frequency_shift", 100.0, "$f_{p,n}$ shift from unbounded (%)", "linear"))
    handles = {}
    for col, x0 in enumerate(ds["x0"].values):
        sel = ds.sel(x0=x0)
        seen = [k for k, n in enumerate(modes) if not bool(sel["is_node"].sel(mode=n))]
        for row, (name, scale, label, yscale) in enumerate(rows):
            ax = axes[row, col]
            for k in seen:
                m = sel.isel(mode=k)
                handles[modes[k]] = _plot_mode(ax, gap_um, m[name].values * scale,
                                               m["is_maximum"].values, colours[k],
                                               f"n = {modes[k]}")
            if yscale == "log" and _has_positive(sel[name].values[:, seen]):
                ax.set_yscale("log")
            ax.set_ylabel(label)
            ax.grid(True, which="both", alpha=0.3)
        axes[0, col].set_title(f"{ds.attrs.get('case_name', '')}: x0 = {x0:g}")
        axes[-1, col].set_xlabel("floor gap $l_f$ (um)")
        if ds.attrs.get("floor_gap_spacing") == "log":
            axes[-1, col].set_xscale("log")
    if handles:
        order = sorted(handles)
        fig.legend([handles[n] for n in order], [f"n = {n}" for n in order],
                   loc="outside right upper", fontsize="small")
    return fig


def _has_positive(values: np.ndarray) -> bool:
    return bool(np.any(np.isfinite(values) & (values > 0)))


def _plot_mode(ax, x, y, is_maximum, colour, label):
    (line,) = ax.plot(x, y, "-", color=colour, label=label, lw=1.2)
    ax.plot(x[is_maximum], y[is_maximum], "o", color=colour, ms=3.5)
    masked = ~is_maximum & np.isfinite(y)
    ax.plot(x[masked], y[masked], "o", mfc="none", color=colour, ms=3.5)
    return line


def plot_sweep(ds, path=None) -> Figure:
    """:func:`sweep_figure`, saved as PNG to ``path`` if given."""
    fig = sweep_figure(ds)
    _save(fig, path)
    return fig


def plot_fit(result, path=None, title: str | None = None) -> Figure:
    """A fitted spectrum (:class:`hydrofem.fit.FitResult`): data, model, per-mode terms
    (scaled, plus the background) and the normalised residuals sqrt(K) (P/S - 1), log f axis.

    Excluded bins (spikes, outside the mask) are drawn in red.
    """
    f = np.asarray(result.frequencies)
    data, model = np.asarray(result.psd), np.asarray(result.model_psd())
    terms = np.asarray(result.modal_psd())
    background = model - terms.sum(axis=0)
    fig = _new_figure(7.0, 6.0)
    ax, rax = fig.subplots(2, 1, sharex=True, gridspec_kw={"height_ratios": [3, 1]})
    mask = np.asarray(result.mask)
    ax.loglog(f[mask], data[mask], ".", ms=1.5, color="0.55", label="data")
    if (~mask).any():
        ax.loglog(f[~mask], data[~mask], "x", ms=4, color="#d62728", label="excluded")
    floor = model.max() * PSD_DYNAMIC_RANGE
    for i, term in enumerate(terms):
        if np.any(term > floor):
            ax.loglog(f, term + background, lw=0.7, color=COMPARISON_COLOURS[i % 6], alpha=0.8)
    ax.loglog(f, model, lw=1.3, color=TOTAL_COLOUR, label="fit")
    ax.set_ylim(max(floor, data[mask].min() / 2), data.max() * 3)
    ax.set_ylabel("PSD (data units / Hz)")
    ax.legend(loc="best", fontsize=8)
    ax.set_title(title if title is not None else
                 f"fit: deviance {result.deviance:.0f} / {result.degrees_of_freedom} dof")
    res = np.asarray(result.normalised_residuals())
    rax.semilogx(f[mask], res[mask], ".", ms=1.5, color="0.3")
    rax.axhline(0.0, color=TOTAL_COLOUR, lw=0.8)
    rax.set_ylabel("sqrt(K)(P/S-1)")
    rax.set_xlabel("f (Hz)")
    fig.tight_layout()
    _save(fig, path)
    return fig
