"""``hydrofem reproduce``: every case of Barbish & Paul, side by side with the published numbers.

Cases (paper Sec. IV): water at x0 = 1/2 and 1/4 with floor gaps 5 um (= l_w) and 2 um, wall
gap 5 um; air at x0 = 1/4 with floor gaps 10 um (= l_w) and 2 um, wall gap 10 um. Each is run
with :func:`hydrofem.run.run_case` (FEM Gamma table of the real 0.9 um x 93 nm section in the
real box, and Sader's zero-thickness blade in unbounded fluid).

The report puts three columns side by side for every peak table: Sader-blade theory
(unbounded, h = 0), our FEM table, and the paper's 3D simulation, plus the paper's theory
column. For l_f = 2 um the paper's theory column used the near-wall fit of Tung et al. (2008),
whose coefficients we do not have: it is shown as published, never recomputed.

Published values, including those quoted only in the text, come from :mod:`hydrofem.paper`.
"""

from __future__ import annotations

import dataclasses
import json
import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import __version__, paper
from .case import Case, load_case
from .diagnostics import diagnostics_from_spectrum
from .run import Results, check_output_path, first_minimum, run_case
from .timedomain import static_compliance

__all__ = ["Report", "Table", "add_reproduce_subcommand", "reproduce"]

#: One-line physical explanations used in the report.
NOTES: dict[str, str] = {
    "thickness": "FEM vs blade: the real section (h/b = 0.103) raises Gamma' by 4-8 % and "
                 "Gamma'' by 2-4 % at the Re of the air modes (validation/"
                 "nb_fem_convergence.py), so FEM peaks are a few percent lower (more damping) "
                 "and very slightly lower in frequency than the zero-thickness blade's.",
    "tail": "Ring-down tail: in an unbounded 2D fluid Gamma'' ~ 1/(Re ln Re) as Re -> 0 "
            "(Stokes paradox), giving a slow algebraic tail; a bounded box has a finite "
            "zero-frequency drag, so the FEM ring-down decays exponentially at long times.",
    "high_modes": "Modes 8-11: the paper's 3D simulation lies up to 1 % below theory in f_p "
                  "(~20 time steps per period of mode 11); our spectra have no time stepping, "
                  "so they follow theory there and the difference to the simulation column is "
                  "numerical, not physical.",
    "tung": "l_f = 2 um: the paper's theory column uses the near-wall fit of Tung et al. "
            "(2008), whose coefficients we do not have; it is shown as published and not "
            "recomputed.",
    "minimum": "The real section (thickness) in the closed box has more added mass and "
               "damping than the unbounded blade (-0.224 nm, 2 % off the paper), so its first "
               "minimum is ~5 % shallower. " + "{tail}",
    "floor": "A closer floor adds squeeze-film damping at low frequency (Gamma'' grows "
             "~ (b/l_f)^3 / Re); the higher modes, with thinner Stokes layers, hardly feel it.",
    "window": "The paper's simulation ran for 40 tau_1 only; its first-mode G_W,p is 2.8 % "
              "low for that reason (stated in the paper), which our closed-form spectrum "
              "does not share.",
}


@dataclass(frozen=True)
class Table:
    """A comparison table: title, column names, rows of numbers/strings, one-line notes."""

    key: str
    title: str
    columns: tuple[str, ...]
    rows: tuple[tuple, ...]
    notes: tuple[str, ...] = ()

    def to_markdown(self) -> str:
        """The table as Markdown (numbers with 4-5 significant digits, ``-`` for missing)."""
        lines = [f"### {self.title}", "", "| " + " | ".join(self.columns) + " |",
                 "|" + "---|" * len(self.columns)]
        for row in self.rows:
            lines.append("| " + " | ".join(_cell(v, c) for v, c in zip(row, self.columns,
                                                                         strict=True)) + " |")
        if self.notes:
            lines.append("")
            lines += [f"- {n}" for n in self.notes]
        return "\n".join(lines) + "\n"

    def to_dict(self) -> dict:
        return {"title": self.title, "columns": list(self.columns),
                "rows": [[_json(v) for v in row] for row in self.rows], "notes": list(self.notes)}


def _cell(value, column: str) -> str:
    if value is None:
        return "-"
    if isinstance(value, str):
        return value
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    v = float(value)
    if not math.isfinite(v):
        return "inf"
    if "%" in column:
        return f"{v:+.2f}"
    if v != 0 and (abs(v) < 1e-2 or abs(v) >= 1e5):
        return f"{v:.4e}"
    return f"{v:.5g}"


def _json(value):
    if value is None or isinstance(value, str):
        return value
    if isinstance(value, (int, np.integer)) and not isinstance(value, bool):
        return int(value)
    v = float(value)
    return v if math.isfinite(v) else None


def rel_percent(ours, reference) -> float | None:
    """100 (ours / reference - 1), or None if either is missing, infinite or reference is 0."""
    if ours is None or reference is None:
        return None
    a, b = float(ours), float(reference)
    if not (math.isfinite(a) and math.isfinite(b)) or b == 0.0:
        return None
    return 100.0 * (a / b - 1.0)


@dataclass(frozen=True)
class Report:
    """The reproduction report: tables of ours vs the paper, notes, timings.

    Attributes
    ----------
    tables : tuple of Table
        ``tab:fn-kn``, ``tab:fluid-prop``, ``tab:air-x0p25-fn`` (10 and 2 um),
        ``tab:air-x0p25-gwn`` (10 and 2 um) and the values quoted in the text.
    results : dict
        The :class:`~hydrofem.run.Results` of each case, by case name.
    timings : dict
        Wall times in s: per case and stage, and the total.
    """

    tables: tuple[Table, ...]
    results: dict = field(repr=False)
    timings: dict = field(default_factory=dict)

    def table(self, key: str) -> Table:
        """The table with ``key`` (e.g. ``"tab:air-x0p25-fn/10um"``)."""
        for t in self.tables:
            if t.key == key:
                return t
        raise KeyError(key)

    def to_markdown(self) -> str:
        """The whole report as Markdown."""
        parts = ["# Reproduction of Barbish & Paul, multimodal nanobeam", "",
                 f"hydrofem {__version__}. Ours: Sader blade (unbounded, zero thickness) and FEM "
                 f"Gamma table (the real 0.9 um x 93 nm section in the real box). d% = "
                 f"100 (ours / paper - 1).", ""]
        parts += [t.to_markdown() for t in self.tables]
        parts.append("### Timings (s)\n")
        parts += [f"- {k}: {v:.2f}" for k, v in _flat_timings(self.timings).items()]
        return "\n".join(parts) + "\n"

    def to_json(self) -> str:
        """The report as JSON text (tables, timings)."""
        data = {"hydrofem_version": __version__,
                "tables": {t.key: t.to_dict() for t in self.tables},
                "timings_s": _flat_timings(self.timings)}
        return json.dumps(data, indent=2, allow_nan=False) + "\n"

    def write(self, out_dir) -> list[Path]:
        """Write ``report.md``, ``report.json`` and every case's outputs (prefixed) atomically.

        Records the per-case plotting time and ``timings["write"]`` (everything but the two
        report files) before writing the report, so that they appear in it.
        """
        from .io import atomic_output_dir

        out = Path(out_dir)
        t0 = time.perf_counter()
        with atomic_output_dir(out) as tmp:
            names = []
            for name, results in self.results.items():
                names += results.write_files(tmp, prefix=f"{name}_", gamma_figure=False)
                key = results.case.fluid.name
                if isinstance(self.timings.get(key), dict):
                    self.timings[key]["plotting"] = results.timings["plotting"]
            self.timings["write"] = time.perf_counter() - t0
            (tmp / "report.md").write_text(self.to_markdown(), encoding="utf-8")
            (tmp / "report.json").write_text(self.to_json(), encoding="utf-8")
            names += ["report.md", "report.json"]
        return [out / n for n in names]


NOTES["minimum"] = NOTES["minimum"].format(tail=NOTES["tail"])


def _flat_timings(timings: dict) -> dict:
    flat = {}
    for k, v in timings.items():
        if isinstance(v, dict):
            flat.update({f"{k}.{s}": float(x) for s, x in v.items()})
        else:
            flat[k] = float(v)
    return flat


# --------------------------------------------------------------------------------------------
# tables
# --------------------------------------------------------------------------------------------
def _fn_kn_table(beam) -> Table:
    n_modes = paper.NATURAL_FREQUENCIES_MHZ.size
    fn = beam.natural_frequencies(n_modes) / 1e6
    k_mid = beam.spring_constants(0.5, n_modes)
    k_q = beam.spring_constants(0.25, n_modes)
    rows = []
    for i in range(n_modes):
        rows.append((i + 1, fn[i], paper.NATURAL_FREQUENCIES_MHZ[i],
                     rel_percent(fn[i], paper.NATURAL_FREQUENCIES_MHZ[i]),
                     paper.NATURAL_FREQUENCIES_SIMULATION_MHZ[i],
                     k_mid[i], paper.SPRING_CONSTANTS_MID[i],
                     rel_percent(k_mid[i], paper.SPRING_CONSTANTS_MID[i]),
                     k_q[i], paper.SPRING_CONSTANTS_QUARTER[i],
                     rel_percent(k_q[i], paper.SPRING_CONSTANTS_QUARTER[i])))
    return Table("tab:fn-kn", "tab:fn-kn: natural frequencies and modal spring constants",
                 ("n", "f_n ours (MHz)", "f_n paper (t)", "d% f", "f_n paper 3D (s)",
                  "k_n(1/2) ours (N/m)",
                  "k_n(1/2) paper", "d% k(1/2)", "k_n(1/4) ours (N/m)", "k_n(1/4) paper",
                  "d% k(1/4)"),
                 tuple(rows),
                 ("inf: x0 is a node of the mode. The paper's 3D solid-mechanics column (s) "
                  "lies 0.1-0.3 % above theory (its beam mesh); ours is the exact "
                  "Euler-Bernoulli theory.",))


def _fluid_table(air: Results, water: Results) -> Table:
    rows = []
    for res, x0, key in ((air, 0.25, "air"), (water, 0.25, "water")):
        ref = paper.FLUID_TABLE[key]
        far = max(res.floor_gaps)
        blade = res.peak(None, x0, 1).frequency
        fem = res.peak(far, x0, 1).frequency
        delta = res.case.fluid.stokes_length(2 * np.pi * blade)
        rows.append((key, x0, blade / 1e6, fem / 1e6, ref["peak_frequency_mhz"],
                     rel_percent(blade / 1e6, ref["peak_frequency_mhz"]),
                     rel_percent(fem / 1e6, ref["peak_frequency_mhz"]),
                     delta * 1e6, ref["stokes_length_um"],
                     rel_percent(delta * 1e6, ref["stokes_length_um"]),
                     res.case.wall_gap / delta))
    return Table("tab:fluid-prop", "tab:fluid-prop: first peak and Stokes length",
                 ("fluid", "x0", "f_p,1 blade (MHz)", "f_p,1 FEM l_f=l_w (MHz)",
                  "f_p,1 paper (t)", "d% blade", "d% FEM", "delta_s,1 ours (um)",
                  "delta_s,1 paper", "d% delta", "l_w/delta_s,1"),
                 tuple(rows),
                 ("f_p,1 is the first maximum of the total spectrum at x0 = 1/4 (in water the "
                  "overlapping mode 2 pulls it up from 0.547 MHz); delta_s,1 = "
                  "sqrt(nu / omega_p,1) at the blade's f_p,1.",
                  "FEM in water: the real thickness and the walls at only ~10 Stokes lengths "
                  "add mass loading (Gamma' up), which lowers f_p,1 by a few percent; in air "
                  "(T0 ~ 1e-3) the same change of Gamma is invisible in f_p,1."))


def _air_peak_table(air: Results, gap_um: int, quantity: str) -> Table:
    gap = gap_um * 1e-6
    if quantity == "fn":
        ref = paper.AIR_QUARTER_PEAK_MHZ
        unit, scale, key = "MHz", 1e-6, "tab:air-x0p25-fn"
        title = f"tab:air-x0p25-fn: peak frequency f_p,n (MHz), x0 = 1/4, l_f = {gap_um} um"
    else:
        ref = paper.AIR_QUARTER_PEAK_PSD_NM2_PER_GHZ
        unit, scale, key = "nm^2/GHz", 1e27, "tab:air-x0p25-gwn"
        title = f"tab:air-x0p25-gwn: peak value G_W,p,n (nm^2/GHz), x0 = 1/4, l_f = {gap_um} um"
    theory, sim = ref[f"theory_{gap_um}um"], ref[f"simulation_{gap_um}um"]
    fem_gap = _matching_gap(air, gap)
    rows = []
    for n in range(1, theory.size + 1):
        b, f = air.peak(None, 0.25, n), air.peak(fem_gap, 0.25, n)
        vb = (b.frequency if quantity == "fn" else b.psd) * scale
        vf = (f.frequency if quantity == "fn" else f.psd) * scale
        t, s = theory[n - 1], sim[n - 1]
        rows.append((n, vb, vf, s, t, rel_percent(vb, t) if gap_um == 10 else None,
                     rel_percent(vf, s), rel_percent(vf, t), rel_percent(s, t)))
    theory_name = "paper theory" + (" (Tung fit)" if gap_um == 2 else " (blade)")
    notes = [NOTES["thickness"], NOTES["high_modes"] if quantity == "fn" else NOTES["window"]]
    if gap_um == 2:
        notes.append(NOTES["tung"])
        notes.append(NOTES["floor"])
    return Table(f"{key}/{gap_um}um", title,
                 ("n", f"Sader blade ({unit})", f"FEM table ({unit})", "paper 3D sim",
                  theory_name, "d% blade vs theory", "d% FEM vs sim", "d% FEM vs theory",
                  "d% paper sim vs theory"),
                 tuple(rows), tuple(notes))


def _matching_gap(results: Results, gap: float) -> float:
    for g in results.floor_gaps:
        if abs(g - gap) <= 1e-9 * gap:
            return g
    raise ValueError(f"floor gap {gap!r} m is not in case {results.case.name}")


def _quoted_table(air: Results, water: Results) -> Table:
    q = paper.QUOTED_IN_TEXT
    rows = []

    def add(quantity, model, ours, ref, note=""):
        rows.append((quantity, model, ours, ref, rel_percent(ours, ref), note))

    far_air, near_air = max(air.floor_gaps), min(air.floor_gaps)
    far_w, near_w = max(water.floor_gaps), min(water.floor_gaps)
    add("Q_1 air", "blade", air.peak(None, 0.25, 1).quality_factor, paper.AIR_Q1,
        "Q at the peak, Sader eq. 24; the paper's 26.5 is from its ring-down")
    add("Q_1 air", f"FEM l_f = {far_air * 1e6:g} um", air.peak(far_air, 0.25, 1).quality_factor,
        paper.AIR_Q1, "")
    add("Q_1 water (~1)", "blade", water.peak(None, 0.5, 1).quality_factor, paper.WATER_Q1,
        "order of magnitude quoted")
    for gap, key in ((far_w, "5um"), (near_w, "2um")):
        ref = paper.WATER_FIRST_MINIMUM_NM[key]
        _, w = first_minimum(water.times, water.fem[(gap, 0.5)].ringdown)
        add(f"first ring-down minimum, water x0 = 1/2, l_f = {key} (nm)",
            f"FEM l_f = {gap * 1e6:g} um", None if w is None else w * 1e9, ref,
            NOTES["minimum"] if key == "5um" else "squeeze film: more damping, shallower minimum")
    _, w = first_minimum(water.times, water.blade[0.5].ringdown)
    add("first ring-down minimum, water x0 = 1/2 (nm)", "blade", None if w is None else w * 1e9,
        paper.WATER_FIRST_MINIMUM_NM["5um"], "unbounded fluid, compare with l_f = 5 um")
    drop_fem = 1.0 - air.peak(near_air, 0.25, 1).psd / air.peak(far_air, 0.25, 1).psd
    add("drop of first air peak G_W,p,1, l_f 10 -> 2 um", "FEM", drop_fem,
        paper.AIR_FIRST_PEAK_DROP, "the paper's 18.7 % is its simulation (10.485 -> 8.528)")
    theory = paper.AIR_QUARTER_PEAK_PSD_NM2_PER_GHZ
    add("drop of first air peak, paper theory columns", "paper (t) 10um vs Tung 2um",
        1.0 - theory["theory_2um"][0] / theory["theory_10um"][0], paper.AIR_FIRST_PEAK_DROP,
        "cross-check of the paper's own columns")
    for res, fluid, x0 in ((air, "air", 0.25), (water, "water", 0.5)):
        diag = diagnostics_from_spectrum(res.blade[x0].spectrum)
        add(f"Kn {fluid}", "lambda_f / b", diag[0].knudsen_width, q[f"{fluid}_knudsen"])
        add(f"Wi_1 {fluid}", "tau_f f_p,1 (blade)", diag[0].weissenberg,
            q[f"{fluid}_weissenberg_1"])
        add(f"Wi_11 {fluid}", "tau_f f_p,11 (blade)", diag[10].weissenberg,
            q[f"{fluid}_weissenberg_11"],
            "the paper uses f_11 = 43 MHz" if fluid == "air" else "")
        add(f"Wi_11 + Kn {fluid}", "blade", diag[10].continuum_measure,
            q[f"{fluid}_continuum_11"])
    add("f_p,1 water (Hz)", "blade", water.peak(None, 0.5, 1).frequency, q["water_peak_1_hz"],
        "quoted as ~550 kHz")
    add("f_p,11 water (Hz)", "blade", water.peak(None, 0.5, 11).frequency, q["water_peak_11_hz"],
        "quoted as ~19 MHz")
    beam = water.case.beam
    share = (1.0 / beam.spring_constants(0.5, 11)[10]) / static_compliance(beam, 0.5, 11)
    k_paper = paper.SPRING_CONSTANTS_MID
    share_paper = (1.0 / k_paper[10]) / np.sum(1.0 / k_paper)
    add("mode-11 share of the static deflection, x0 = 1/2", "theory", share,
        q["mid_mode11_static_share"],
        f"quoted as ~0.4 % (4 pm of 1 nm); the paper's own k_n give {100 * share_paper:.2f} %")
    w = water.fem[(far_w, 0.5)].ringdown
    last = (water.times >= 9.0 * water.tau1) & (water.times <= 10.0 * water.tau1)
    add("max abs(W) over 9-10 tau_1 / W(0), water x0 = 1/2", f"FEM l_f = {far_w * 1e6:g} um",
        float(np.max(np.abs(w[last]))) / w[0], q["water_ringdown_10tau"],
        "order of magnitude quoted (~1e-4)")
    return Table("text", "Values quoted in the text",
                 ("quantity", "ours (model)", "ours", "paper", "d%", "note"), tuple(rows))


def build_report(air: Results, water: Results, timings: dict | None = None) -> Report:
    """Assemble the :class:`Report` from the two cases' results."""
    tables = (_fn_kn_table(air.case.beam), _fluid_table(air, water),
              _air_peak_table(air, 10, "fn"), _air_peak_table(air, 2, "fn"),
              _air_peak_table(air, 10, "gwn"), _air_peak_table(air, 2, "gwn"),
              _quoted_table(air, water))
    return Report(tables=tables, results={air.case.name: air, water.case.name: water},
                  timings=dict(timings or {}))


def _as_case(case) -> Case:
    return case if isinstance(case, Case) else load_case(case)


def paper_cases(air="paper-air", water="paper-water"):
    """The paper's two cases: water at x0 = 1/2, 1/4; air at x0 = 1/4 (floor gaps of the cases)."""
    air_case = dataclasses.replace(_as_case(air), x0=(0.25,))
    water_case = dataclasses.replace(_as_case(water), x0=(0.5, 0.25))
    return air_case, water_case


def reproduce(out=None, *, progress=True, workers=None, model_factory=None, cache=True,
              air="paper-air", water="paper-water") -> Report:
    """Run all the paper's cases and compare with its tables and quoted values.

    Parameters
    ----------
    out : path-like, optional
        If given, write the report and every case's outputs there (atomically).
    progress : bool
        Progress bars.
    workers : int, optional
        Processes for the FEM tables.
    model_factory : callable, optional
        Replacement for ``hydrofem.fem.FEMModel`` (tests).
    cache : bool
        Use the Gamma disk cache.
    air, water : str or Case
        Case names or files for the two fluids (default: the built-in paper cases); their
        floor gaps must include 10 and 2 um (air) and 5 and 2 um (water).

    Returns
    -------
    Report
    """
    air_case, water_case = paper_cases(air, water)
    check_output_path(out)
    t0 = time.perf_counter()
    timings = {}
    results = {}
    for key, case in (("water", water_case), ("air", air_case)):
        t = time.perf_counter()
        results[key] = run_case(case, progress=progress, workers=workers,
                                model_factory=model_factory, cache=cache)
        timings[key] = dict(results[key].timings)
        timings[key]["total"] = time.perf_counter() - t
    report = build_report(results["air"], results["water"], timings)
    report.timings["compute"] = time.perf_counter() - t0
    if out is not None:
        report.write(out)  # records timings["write"] (figures, netCDF, JSON) before the report
    report.timings["total"] = time.perf_counter() - t0
    return report


# --------------------------------------------------------------------------------------------
# command line
# --------------------------------------------------------------------------------------------
def add_reproduce_subcommand(subparsers):
    """Register ``hydrofem reproduce [--out DIR] [--workers N]``."""
    p = subparsers.add_parser(
        "reproduce", help="all the paper's cases, compared with its tables",
        description="Run the paper's water and air cases (FEM Gamma tables and Sader's blade) "
                    "and write a Markdown + JSON report beside the paper's tables.")
    p.add_argument("--out", default=Path("hydrofem-reproduce"), type=Path, metavar="DIR",
                   help="output directory (default: ./hydrofem-reproduce)")
    p.add_argument("--workers", type=int, default=None, metavar="N",
                   help="processes for the FEM tables (default: all cores)")
    p.set_defaults(func=_cmd_reproduce)
    return p


def _cmd_reproduce(args) -> int:
    if args.workers is not None and args.workers < 1:
        raise ValueError(f"--workers must be >= 1, got {args.workers}")
    report = reproduce(args.out, progress=True, workers=args.workers)
    print(report.to_markdown())
    print(f"wrote the report to {args.out}")
    return 0


def main(argv=None) -> int:
    """``python -m hydrofem.reproduce [--out DIR] [--workers N]`` (= ``hydrofem reproduce``)."""
    import argparse
    import sys

    parser = argparse.ArgumentParser(prog="hydrofem")
    add_reproduce_subcommand(parser.add_subparsers(dest="command", required=True))
    args = parser.parse_args(["reproduce", *(sys.argv[1:] if argv is None else argv)])
    try:
        return args.func(args)
    except (ValueError, OSError) as exc:
        print(f"hydrofem: error: {' '.join(str(exc).split())}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
