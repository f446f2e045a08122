"""``hydrofem run``: one case end to end, FEM Gamma table -> spectra -> time series -> files.

:func:`run_case` takes a :class:`~hydrofem.case.Case` (or a case file / built-in name) and

1. builds (or loads from the disk cache) one :class:`~hydrofem.tables.GammaTable` of the
   case's real cross-section in its real box, over all the case's floor gaps;
2. per floor gap and per position x0: the ``n_modes``-mode noise spectrum (paper eq.
   ``eq:gx``) with the tabulated FEM Gamma, its peaks, and the autocorrelation and ring-down
   (eqs. ``eq:auto``, ``eq:noise``) over ~1.5 Q_1 periods tau_1 = 1/f_1 (40 tau_1 in air,
   10 tau_1 in water, as in the paper);
3. the same with Sader's zero-thickness blade in an unbounded fluid (``SaderBlade``), the
   paper's theory, for comparison.

Everything is returned in a frozen :class:`Results`; :meth:`Results.write` writes a netCDF of
spectra and time series, ``summary.json``, ``summary.md`` and PNG figures in the style of the
paper's Figs. 2-5, atomically (temporary directory next to the target, then moved).

SI units at every public boundary; the summary prints the paper's units (MHz, nm^2/GHz, nm).

The figure functions in the section "figures" below are additions that
:mod:`hydrofem.plotting` does not (yet) provide: the overlay of several ring-downs on twin
axes (W in nm left, C in nm^2 right, as the paper's Figs. 2a-5a) and the low-frequency close-up
(Fig. 3).
"""

from __future__ import annotations

import dataclasses
import json
import math
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType

import numpy as np

from . import __version__
from ._validation import require_position, require_positive
from .case import Case, load_case
from .hydrodynamics import SaderBlade
from .io import atomic_output_dir, check_output_path
from .spectrum import Peak, Spectrum, noise_spectrum
from .timedomain import (
    DEFAULT_INITIAL_DEFLECTION,
    autocorrelation,
    ringdown_from_autocorrelation,
    ringdown_times,
    static_compliance,
)

__all__ = [
    "ModelResult",
    "Results",
    "add_run_subcommand",
    "first_minimum",
    "model_result",
    "run_case",
]

#: W(x0, 0) of the ring-downs in m (the paper's 1 nm).
INITIAL_DEFLECTION = DEFAULT_INITIAL_DEFLECTION
#: Stages reported in ``Results.timings`` (seconds).
STAGES = ("table", "spectra", "transforms", "plotting")
#: Label of the analytic comparison model.
BLADE_LABEL = "Sader blade (unbounded, h = 0)"


# --------------------------------------------------------------------------------------------
# results
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class ModelResult:
    """Spectrum, peaks and time series of one hydrodynamic model at one position x0.

    Attributes
    ----------
    label : str
        Human-readable model name (e.g. ``"FEM l_f = 2 um"``).
    x0 : float
        Normalised position in (0, 1).
    floor_gap : float or None
        Floor gap in m (None for the unbounded blade).
    spectrum : Spectrum
        G_W(x0, f) on the case's frequency grid (m^2/Hz).
    peaks : tuple of Peak
        One per mode (see :meth:`hydrofem.spectrum.Spectrum.peaks`).
    times : ndarray
        t in s.
    ringdown : ndarray
        W(x0, t) in m, W(x0, 0) = :data:`INITIAL_DEFLECTION`.
    autocorrelation : ndarray
        C(t) = <w(x0, 0) w(x0, t)> in m^2.
    """

    label: str
    x0: float
    floor_gap: float | None
    spectrum: Spectrum = field(repr=False)
    peaks: tuple[Peak, ...] = field(repr=False)
    times: np.ndarray = field(repr=False)
    ringdown: np.ndarray = field(repr=False)
    autocorrelation: np.ndarray = field(repr=False)


@dataclass(frozen=True)
class Results:
    """Everything :func:`run_case` computed for one case (SI units).

    Attributes
    ----------
    case : Case
        The case.
    table : GammaTable
        The FEM Gamma table over all the case's floor gaps.
    fem : Mapping[(floor_gap, x0), ModelResult]
        FEM results per floor gap (m) and position.
    blade : Mapping[x0, ModelResult]
        Sader-blade (unbounded, zero thickness) results per position.
    times : ndarray
        Common time axis of all ring-downs, s.
    timings : dict
        Wall time in s per stage (``table``, ``spectra``, ``transforms``, ``plotting``);
        ``plotting`` is filled in by :meth:`write` (0 until then).
    """

    case: Case
    table: object = field(repr=False)
    fem: Mapping = field(repr=False)
    blade: Mapping = field(repr=False)
    times: np.ndarray = field(repr=False)
    timings: dict = field(default_factory=dict)

    # ---- access ------------------------------------------------------------------------
    @property
    def floor_gaps(self) -> tuple[float, ...]:
        """The case's floor gaps in m."""
        return self.case.floor_gaps

    @property
    def x0(self) -> tuple[float, ...]:
        """The case's positions."""
        return self.case.x0

    @property
    def tau1(self) -> float:
        """tau_1 = 1 / f_1 (vacuum), s."""
        return 1.0 / float(self.case.beam.natural_frequencies(1)[0])

    def peak(self, floor_gap: float | None, x0: float, mode: int) -> Peak:
        """Peak of ``mode`` (1-based); ``floor_gap=None``: the Sader blade."""
        result = self.blade[x0] if floor_gap is None else self.fem[(floor_gap, x0)]
        return result.peaks[mode - 1]

    # ---- text ----------------------------------------------------------------------------
    def summary_table(self) -> str:
        """One-screen summary: per floor gap, x0 and mode, f_p,n (MHz), G_W,p,n (nm^2/GHz), Q_n.

        Each FEM value is followed by the Sader-blade value and the relative difference
        FEM / blade - 1 in percent.
        """
        case = self.case
        lines = [f"hydrofem run: {case.name} ({case.fluid.name or 'fluid'}), wall gap "
                 f"{case.wall_gap * 1e6:g} um, section {case.section} "
                 f"{case.beam.width * 1e6:g} um x {case.beam.thickness * 1e9:g} nm",
                 "FEM table vs Sader blade (unbounded, h = 0); d% = FEM / blade - 1; "
                 "* = masked peak"]
        header = (f"{'n':>3} {'f_p FEM':>9} {'blade':>9} {'d%':>6}  {'G_W,p FEM':>10} "
                  f"{'blade':>10} {'d%':>6}  {'Q FEM':>6} {'blade':>6}")
        for gap in self.floor_gaps:
            for x0 in self.x0:
                lines.append(f"-- l_f = {gap * 1e6:g} um, x0 = {x0:g}   (f in MHz, "
                             f"G_W in nm^2/GHz)")
                lines.append(header)
                fem, blade = self.fem[(gap, x0)].peaks, self.blade[x0].peaks
                for p, q in zip(fem, blade, strict=True):
                    lines.append(_summary_row(p, q))
        lines.append("timings [s]: " + ", ".join(f"{k} {self.timings.get(k, 0.0):.2f}"
                                                 for k in STAGES))
        return "\n".join(lines)

    def to_dict(self) -> dict:
        """JSON-able summary: case, table grid, peaks per model, first ring-down minima, timings.

        SI units; ``null`` for infinite or undefined values.
        """
        case = self.case
        out = {
            "hydrofem_version": __version__,
            "case": case.name,
            "case_source": case.source,
            "fluid": case.fluid.name,
            "wall_gap_m": case.wall_gap,
            "floor_gaps_m": list(case.floor_gaps),
            "x0": list(case.x0),
            "section": case.section,
            "width_m": case.beam.width,
            "thickness_m": case.beam.thickness,
            "temperature_K": case.temperature,
            "n_modes": case.n_modes,
            "fem": dict(case.fem),
            "table": {"reynolds_min": float(self.table.reynolds[0]),
                      "reynolds_max": float(self.table.reynolds[-1]),
                      "n": int(self.table.reynolds.size),
                      "model": getattr(self.table, "model", "")},
            "units": "SI (Hz, m^2/Hz, m, s); null = infinite or undefined",
            "initial_deflection_m": INITIAL_DEFLECTION,
            "results": [],
            "timings_s": {k: float(self.timings.get(k, 0.0)) for k in STAGES},
        }
        entries = [(None, x0, self.blade[x0]) for x0 in self.x0]
        entries += [(gap, x0, self.fem[(gap, x0)]) for gap in self.floor_gaps for x0 in self.x0]
        for gap, x0, r in entries:
            t_min, w_min = first_minimum(r.times, r.ringdown)
            out["results"].append({
                "model": "sader-blade" if gap is None else "fem",
                "label": r.label,
                "floor_gap_m": gap,
                "x0": x0,
                "peaks": [{k: _json_number(v) for k, v in dataclasses.asdict(p).items()}
                          for p in r.peaks],
                "first_minimum": {"time_s": _json_number(t_min), "ringdown_m": _json_number(w_min)},
            })
        return out

    def to_markdown(self) -> str:
        """Markdown version of :meth:`summary_table` (one table per floor gap and x0)."""
        case = self.case
        lines = [f"# hydrofem run: {case.name}", "",
                 f"{case.description}".strip(), "",
                 f"Fluid {case.fluid.name}, wall gap {case.wall_gap * 1e6:g} um, floor gaps "
                 f"{', '.join(f'{g * 1e6:g}' for g in case.floor_gaps)} um, section "
                 f"{case.section} {case.beam.width * 1e6:g} um x "
                 f"{case.beam.thickness * 1e9:g} nm, T = {case.temperature:g} K.", "",
                 f"FEM Gamma table: Re {self.table.reynolds[0]:.3g} .. "
                 f"{self.table.reynolds[-1]:.3g}, {self.table.reynolds.size} points, "
                 f"discretisation {dict(case.fem)}.", ""]
        for gap in self.floor_gaps:
            for x0 in self.x0:
                lines += [f"## l_f = {gap * 1e6:g} um, x0 = {x0:g}", "",
                          "| n | f_p FEM (MHz) | f_p blade (MHz) | diff (%) | G_W,p FEM "
                          "(nm^2/GHz) | G_W,p blade | diff (%) | Q FEM | Q blade |",
                          "|---|---|---|---|---|---|---|---|---|"]
                for p, q in zip(self.fem[(gap, x0)].peaks, self.blade[x0].peaks, strict=True):
                    lines.append(_markdown_row(p, q))
                t_min, w_min = first_minimum(self.times, self.fem[(gap, x0)].ringdown)
                if w_min is not None:
                    lines += ["", f"First ring-down minimum (W(0) = 1 nm): "
                                  f"{w_min * 1e9:.4f} nm at t = {t_min / self.tau1:.3f} tau_1."]
                lines.append("")
        lines.append("Timings (s): " + ", ".join(f"{k} {self.timings.get(k, 0.0):.2f}"
                                                 for k in STAGES))
        return "\n".join(lines) + "\n"

    def to_dataset(self):
        """xarray Dataset of spectra, modal terms, peaks, time series and the Gamma table (SI)."""
        import xarray as xr

        case = self.case
        gaps, xs = list(case.floor_gaps), list(case.x0)
        modes = np.arange(1, case.n_modes + 1)
        f = case.frequencies()

        def fem_stack(get):
            return np.array([[get(self.fem[(g, x)]) for x in xs] for g in gaps])

        def blade_stack(get):
            return np.array([get(self.blade[x]) for x in xs])

        def peak_attr(name):
            return lambda r: [getattr(p, name) for p in r.peaks]

        data = {
            "psd_fem": (("floor_gap", "x0", "frequency"), fem_stack(lambda r: r.spectrum.psd),
                        {"units": "m^2/Hz", "long_name": "G_W(x0, f), FEM Gamma table"}),
            "modal_psd_fem": (("floor_gap", "x0", "mode", "frequency"),
                              fem_stack(lambda r: r.spectrum.modal_psd),
                              {"units": "m^2/Hz", "long_name": "modal terms of eq. gx, FEM"}),
            "psd_blade": (("x0", "frequency"), blade_stack(lambda r: r.spectrum.psd),
                          {"units": "m^2/Hz", "long_name": "G_W(x0, f), Sader blade"}),
            "modal_psd_blade": (("x0", "mode", "frequency"),
                                blade_stack(lambda r: r.spectrum.modal_psd),
                                {"units": "m^2/Hz", "long_name": "modal terms, Sader blade"}),
            "ringdown_fem": (("floor_gap", "x0", "time"), fem_stack(lambda r: r.ringdown),
                             {"units": "m", "long_name": "W(x0, t), FEM"}),
            "autocorrelation_fem": (("floor_gap", "x0", "time"),
                                    fem_stack(lambda r: r.autocorrelation),
                                    {"units": "m^2", "long_name": "<w(x0,0) w(x0,t)>, FEM"}),
            "ringdown_blade": (("x0", "time"), blade_stack(lambda r: r.ringdown),
                               {"units": "m", "long_name": "W(x0, t), Sader blade"}),
            "autocorrelation_blade": (("x0", "time"), blade_stack(lambda r: r.autocorrelation),
                                      {"units": "m^2", "long_name": "C(t), Sader blade"}),
            "gamma_real": (("floor_gap", "reynolds"), np.asarray(self.table.values.real),
                           {"long_name": "Gamma' (FEM table nodes)"}),
            "gamma_imag": (("floor_gap", "reynolds"), np.asarray(self.table.values.imag),
                           {"long_name": "Gamma'' (FEM table nodes)"}),
        }
        for name, unit in (("frequency", "Hz"), ("psd", "m^2/Hz"), ("quality_factor", "1")):
            data[f"peak_{name}_fem"] = (("floor_gap", "x0", "mode"),
                                        fem_stack(peak_attr(name)), {"units": unit})
            data[f"peak_{name}_blade"] = (("x0", "mode"), blade_stack(peak_attr(name)),
                                          {"units": unit})
        coords = {
            "floor_gap": ("floor_gap", np.array(gaps), {"units": "m"}),
            "x0": ("x0", np.array(xs), {"units": "1", "long_name": "position / length"}),
            "frequency": ("frequency", f, {"units": "Hz"}),
            "mode": ("mode", modes),
            "time": ("time", self.times, {"units": "s"}),
            "reynolds": ("reynolds", np.asarray(self.table.reynolds),
                         {"long_name": "rho omega b^2 / (4 mu)"}),
        }
        attrs = {"case": case.name, "fluid": case.fluid.name, "wall_gap_m": case.wall_gap,
                 "temperature_K": case.temperature, "hydrofem_version": __version__,
                 "initial_deflection_m": INITIAL_DEFLECTION,
                 "convention": "one-sided PSD per Hz; Sader (1998) Gamma, e^{-i omega t}"}
        return xr.Dataset(data, coords=coords, attrs=attrs)

    # ---- files ---------------------------------------------------------------------------
    def write(self, out_dir) -> list[Path]:
        """Write ``results.nc``, ``summary.json``, ``summary.md`` and the PNG figures.

        Atomic: everything goes into a temporary directory next to ``out_dir`` first and is
        moved into place only when complete (see :func:`hydrofem.io.atomic_output_dir`); on
        any error nothing is left in ``out_dir``. Records the plotting time in
        ``timings["plotting"]``.

        Returns
        -------
        list of pathlib.Path
            The files written (final locations).
        """
        out = Path(out_dir)
        with atomic_output_dir(out) as tmp:
            names = self.write_files(tmp)
        return [out / n for n in names]

    def write_files(self, directory: Path, prefix: str = "", gamma_figure: bool = True
                    ) -> list[str]:
        """Write all output files into the existing ``directory`` (not atomic); return names.

        ``gamma_figure=False`` skips ``gamma.png`` (the table itself is in ``results.nc``).
        """
        directory = Path(directory)
        names = []
        t0 = time.perf_counter()
        names += write_figures(self, directory, prefix, gamma_figure=gamma_figure)
        self.timings["plotting"] = time.perf_counter() - t0
        nc = f"{prefix}results.nc"
        self.to_dataset().to_netcdf(directory / nc, engine="h5netcdf")
        names.append(nc)
        with open(directory / f"{prefix}summary.json", "w", encoding="utf-8") as fh:
            json.dump(self.to_dict(), fh, indent=2, allow_nan=False)
            fh.write("\n")
        (directory / f"{prefix}summary.md").write_text(self.to_markdown(), encoding="utf-8")
        names += [f"{prefix}summary.json", f"{prefix}summary.md"]
        return names


def _json_number(value):
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if value is None:
        return None
    v = float(value)
    return v if math.isfinite(v) else None


def _rel_percent(a: float, b: float) -> float | None:
    if not (math.isfinite(a) and math.isfinite(b)) or b == 0.0:
        return None
    return 100.0 * (a / b - 1.0)


def _pct(value: float | None, spec: str = "{:+.2f}") -> str:
    return "n/a" if value is None else spec.format(value)


def _summary_row(p: Peak, q: Peak) -> str:
    if p.is_node:
        return f"{p.mode:>3} {'node':>9}"
    mark = "" if p.is_maximum else "*"
    return (f"{p.mode:>3} {p.frequency / 1e6:>9.4f} {q.frequency / 1e6:>9.4f} "
            f"{_pct(_rel_percent(p.frequency, q.frequency)):>6}  "
            f"{p.psd * 1e27:>10.4g}{mark:1}{q.psd * 1e27:>10.4g} "
            f"{_pct(_rel_percent(p.psd, q.psd), '{:+.1f}'):>6}  "
            f"{p.quality_factor:>6.3g} {q.quality_factor:>6.3g}")


def _markdown_row(p: Peak, q: Peak) -> str:
    if p.is_node:
        return f"| {p.mode} | node | node | | | | | | |"
    return (f"| {p.mode} | {p.frequency / 1e6:.4f} | {q.frequency / 1e6:.4f} | "
            f"{_pct(_rel_percent(p.frequency, q.frequency))} | {p.psd * 1e27:.5g} | "
            f"{q.psd * 1e27:.5g} | {_pct(_rel_percent(p.psd, q.psd))} | "
            f"{p.quality_factor:.3g} | {q.quality_factor:.3g} |")


# --------------------------------------------------------------------------------------------
# computing
# --------------------------------------------------------------------------------------------
def first_minimum(times, ringdown) -> tuple[float | None, float | None]:
    """Time (s) and value (m) of the first negative local minimum of a ring-down.

    This is the paper's "first anti-node" of W(x0, t) (e.g. -0.22 nm in water). Returns
    ``(None, None)`` if the ring-down never goes negative.
    """
    w = np.asarray(ringdown, dtype=float)
    t = np.asarray(times, dtype=float)
    inner = np.flatnonzero((w[1:-1] < w[:-2]) & (w[1:-1] <= w[2:]) & (w[1:-1] < 0.0)) + 1
    if inner.size == 0:
        return None, None
    j = int(inner[0])
    # parabolic refinement through the three samples round the minimum
    y0, y1, y2 = w[j - 1], w[j], w[j + 1]
    curvature = y0 - 2.0 * y1 + y2
    shift = 0.5 * (y0 - y2) / curvature if curvature > 0 else 0.0
    dt = t[j + 1] - t[j]
    return float(t[j] + shift * dt), float(y1 - 0.25 * (y0 - y2) * shift)


def _validated_case(case) -> Case:
    if not isinstance(case, Case):
        case = load_case(case)  # a path or a built-in name (CaseError is a ValueError)
    for gap in case.floor_gaps:
        require_positive("floor_gap", gap, "m")
    require_positive("wall_gap", case.wall_gap, "m")
    for x0 in case.x0:
        require_position("x0", x0)
    return case


def build_table(case: Case, *, workers=None, progress=True, model_factory=None, cache=True):
    """The case's :class:`~hydrofem.tables.GammaTable` (all floor gaps; cached on disk)."""
    from .tables import GammaTable

    return GammaTable.build(case.fem_section(), case.wall_gap, case.floor_gaps,
                            case.reynolds_grid(), workers=workers, cache=cache,
                            progress=progress, model_factory=model_factory, **dict(case.fem))


def model_result(case: Case, model, x0: float, label: str = "", floor_gap=None, times=None,
                 timings=None) -> ModelResult:
    """Spectrum, peaks, autocorrelation and ring-down of one hydrodynamic model at one x0.

    Parameters
    ----------
    case : Case
        Beam, fluid, frequency grid, modes and temperature.
    model : object with ``gamma(reynolds)``
        The hydrodynamic model.
    x0 : float
        Normalised position in (0, 1).
    label : str, optional
        Name of the model in reports.
    floor_gap : float, optional
        Floor gap in m the model belongs to (None: unbounded).
    times : ndarray, optional
        Ring-down times in s (default: :func:`hydrofem.timedomain.ringdown_times` of the
        model's own first peak).
    timings : dict, optional
        Accumulates the seconds spent in ``spectra`` and ``transforms``.
    """
    t0 = time.perf_counter()
    spectrum = noise_spectrum(case.beam, case.fluid, model, x0, case.frequencies(),
                              case.n_modes, case.temperature)
    peaks = tuple(spectrum.peaks())
    if times is None:
        times = ringdown_times(float(spectrum.natural_frequencies[0]), peaks[0].quality_factor)
    t1 = time.perf_counter()
    c = autocorrelation(case.beam, case.fluid, model, x0, times, case.n_modes, case.temperature)
    w = ringdown_from_autocorrelation(case.beam, x0, c, INITIAL_DEFLECTION, case.n_modes,
                                      case.temperature)
    t2 = time.perf_counter()
    if timings is not None:
        timings["spectra"] = timings.get("spectra", 0.0) + t1 - t0
        timings["transforms"] = timings.get("transforms", 0.0) + t2 - t1
    return ModelResult(label=label, x0=x0, floor_gap=floor_gap, spectrum=spectrum, peaks=peaks,
                       times=times, ringdown=w, autocorrelation=c)


def gap_label(floor_gap: float) -> str:
    """``"FEM l_f = 2 um"``."""
    return f"FEM l_f = {floor_gap * 1e6:g} um"


def run_case(case=None, *, out=None, progress=True, workers=None, model_factory=None,
             cache=True) -> Results:
    """Run a case: FEM Gamma table, spectra, peaks and time series per floor gap and x0.

    Parameters
    ----------
    case : Case, str or path-like, optional
        A :class:`~hydrofem.case.Case`, a TOML case file or a built-in case name (default:
        the built-in ``paper-air``).
    out : path-like, optional
        If given, :meth:`Results.write` the outputs there (atomically).
    progress : bool
        Progress bars on the long steps (table build, per-model loop).
    workers : int, optional
        Processes for the table build (default: all cores).
    model_factory : callable, optional
        ``model_factory(section, box, **fem)`` -> object with ``gamma(reynolds)``; default
        :class:`hydrofem.fem.FEMModel` (see :meth:`hydrofem.tables.GammaTable.build`).
    cache : bool
        Use the on-disk Gamma cache (default True).

    Returns
    -------
    Results

    Raises
    ------
    ValueError
        Unknown case or key, missing section, floor gap <= 0, x0 outside (0, 1) (all raised
        before any work or any file is written).
    """
    from tqdm.auto import tqdm

    case = _validated_case(case)
    check_output_path(out)
    timings = dict.fromkeys(STAGES, 0.0)
    t0 = time.perf_counter()
    table = build_table(case, workers=workers, progress=progress, model_factory=model_factory,
                        cache=cache)
    timings["table"] = time.perf_counter() - t0

    blade_model = SaderBlade()
    probe = noise_spectrum(case.beam, case.fluid, blade_model, case.x0[0],
                           case.beam.natural_frequencies(1), case.n_modes, case.temperature)
    q1 = float(probe.quality_factors([probe._own_peak(0)[0]])[0])
    times = ringdown_times(float(probe.natural_frequencies[0]), q1)

    jobs = [(None, x0) for x0 in case.x0] + [(g, x0) for g in case.floor_gaps for x0 in case.x0]
    blade, fem = {}, {}
    for gap, x0 in tqdm(jobs, disable=not progress, desc=f"spectra {case.name}", unit="run"):
        if gap is None:
            blade[x0] = model_result(case, blade_model, x0, BLADE_LABEL, None, times, timings)
        else:
            fem[(gap, x0)] = model_result(case, table.at_floor_gap(gap), x0, gap_label(gap),
                                          gap, times, timings)
    results = Results(case=case, table=table, fem=MappingProxyType(fem),
                      blade=MappingProxyType(blade), times=times, timings=timings)
    if out is not None:
        results.write(out)
    return results


# --------------------------------------------------------------------------------------------
# figures (additions to hydrofem.plotting: multi-curve ring-down, low-frequency close-up)
# --------------------------------------------------------------------------------------------
def _gap_colour(results: Results, gap: float) -> str:
    """The floor gaps' colours, from the largest gap down, as in :func:`plot_spectrum`."""
    from .plotting import COMPARISON_COLOURS

    ordered = sorted(results.floor_gaps, reverse=True)
    return COMPARISON_COLOURS[ordered.index(gap) % len(COMPARISON_COLOURS)]


def write_figures(results: Results, directory: Path, prefix: str = "",
                  gamma_figure: bool = True) -> list[str]:
    """Figures of the paper's Figs. 2-5 for every x0, and the Gamma table; returns file names."""
    from .plotting import plot_gamma, plot_ringdowns, plot_spectrum

    case = results.case
    names = []
    for x0 in results.x0:
        tag = f"{prefix}x0-{x0:g}"
        blade = results.blade[x0]
        curves = {gap_label(g): (results.fem[(g, x0)].ringdown, _gap_colour(results, g))
                  for g in sorted(results.floor_gaps, reverse=True)}
        curves["Sader blade"] = (blade.ringdown, "black")
        force = INITIAL_DEFLECTION / static_compliance(case.beam, x0, case.n_modes)  # F0, N
        title = f"{case.name}: {case.fluid.name}, x0 = {x0:g}"
        q1 = blade.peaks[0].quality_factor
        inset = (0.0, 3.0) if q1 > 5 else None
        name = f"{tag}_ringdown.png"
        plot_ringdowns(results.times, curves, force, case.temperature, results.tau1,
                       directory / name, title=title + " (ring-down, autocorrelation)",
                       inset=inset)
        names.append(name)
        comparison = {gap_label(g): results.fem[(g, x0)].spectrum
                      for g in sorted(results.floor_gaps, reverse=True)}
        name = f"{tag}_spectrum.png"
        plot_spectrum(blade.spectrum, directory / name, title=title + " (noise spectrum)",
                      comparison=comparison, label="Sader blade (theory)")
        names.append(name)
        name = f"{tag}_closeup.png"
        _closeup(results, x0, directory / name, title + " (close-up, floor effect)")
        names.append(name)
    if not gamma_figure:
        return names
    re = np.geomspace(results.table.reynolds[0], results.table.reynolds[-1], 200)
    gamma_curves = {"Sader blade": SaderBlade().gamma(re)}
    for i, g in enumerate(results.table.floor_gaps):
        gamma_curves[gap_label(g)] = (np.asarray(results.table.reynolds),
                                      np.asarray(results.table.values[i]))
    name = f"{prefix}gamma.png"
    plot_gamma(re, gamma_curves, directory / name,
               title=f"{case.name}: Gamma of the {case.section} in the box vs Sader blade")
    names.append(name)
    return names


def _closeup(results: Results, x0: float, path: Path, title: str):
    """Evaluate the spectra round the first peak and draw the close-up (paper Fig. 3)."""
    from .plotting import plot_closeup

    blade = results.blade[x0]
    f_p = blade.peaks[0].frequency
    q = max(blade.peaks[0].quality_factor, 0.5)
    half = min(0.9, 6.0 / q) * f_p
    f = np.linspace(max(f_p - half, 0.05 * f_p), f_p + 1.5 * half, 600)
    curves = {"Sader blade (theory)": (blade.spectrum.evaluate(f).sum(axis=0), "black", "line")}
    for g in sorted(results.floor_gaps, reverse=True):
        psd = results.fem[(g, x0)].spectrum.evaluate(f).sum(axis=0)
        curves[gap_label(g)] = (psd, _gap_colour(results, g), "markers")
    return plot_closeup(f, curves, path, title)


# --------------------------------------------------------------------------------------------
# command line
# --------------------------------------------------------------------------------------------
def add_run_subcommand(subparsers):
    """Register ``hydrofem run [CASE] [--out DIR] [--workers N]`` on an argparse subparsers."""
    p = subparsers.add_parser(
        "run", help="FEM Gamma table, spectra, peaks and ring-downs of a case, with figures",
        description="Build (or load from the cache) the FEM Gamma table of the case's section in "
                    "its box, compute the noise spectra, peaks, autocorrelations and ring-downs "
                    "per floor gap and x0, compare with Sader's blade, print a one-screen "
                    "summary and write netCDF/JSON/Markdown/PNG outputs.")
    from .cli import _add_case_argument, _add_out_argument

    _add_case_argument(p)
    _add_out_argument(p)
    p.add_argument("--workers", type=int, default=None, metavar="N",
                   help="processes for the FEM table (default: all cores)")
    p.set_defaults(func=_cmd_run)
    return p


def _cmd_run(args) -> int:
    if args.workers is not None and args.workers < 1:
        raise ValueError(f"--workers must be >= 1, got {args.workers}")
    case = _validated_case(load_case(args.case))
    check_output_path(args.out)
    results = run_case(case, progress=True, workers=args.workers)
    written = results.write(args.out)
    print(results.summary_table())
    print(f"wrote {len(written)} files to {args.out}")
    return 0
