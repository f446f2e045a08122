"""The ``hydrofem`` command line.

Usage::

    hydrofem --version
    hydrofem run [CASE] [--out DIR] [--workers N]          (the main job)
    hydrofem reproduce [--out DIR]                         (every case of the paper, report)
    hydrofem spectrum [CASE] [--x0 X ...] [--model sader-blade|sader-cylinder] [--out DIR]
    hydrofem gamma [CASE] [--floor-gap M ...] [--re-min RE --re-max RE --n N] [--out DIR]
    hydrofem sweep [CASE] --floor-gaps START:STOP:N [--log] [--workers N | --scheduler ADDR
                   | --dask-local N] [--out DIR]

``CASE`` is a TOML case file or the name of a built-in case (see :mod:`hydrofem.case`; default
``paper-air``). Bad input of any kind (a ``ValueError`` from anywhere, a missing case file, an
unknown key) ends with one line ``hydrofem: error: ...`` on stderr and exit status 2.

Adding a subcommand
-------------------
Write ``_register_<name>(subparsers)``, which adds the parser (use the shared
:func:`_add_case_argument`, :func:`_add_out_argument`, :func:`_add_model_argument`) and sets
``func=_cmd_<name>``, and ``_cmd_<name>(args) -> int``; append the register function to
:data:`SUBCOMMANDS`. Compute everything first, then write the files inside
``with atomic_output_dir(args.out) as tmp:`` so that a failure leaves nothing half-written.
Raise ``ValueError`` (or :class:`CommandError`) for bad input; :func:`main` reports it.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import sys
from collections.abc import Callable
from pathlib import Path

import numpy as np

from . import __version__
from .case import DEFAULT_CASE, Case, load_case
from .diagnostics import DiagnosticsTable, continuum_warning, diagnostics_from_spectrum
from .hydrodynamics import SaderBlade, SaderCylinder
from .io import atomic_output_dir
from .io import write_csv as _write_csv
from .spectrum import Peak, Spectrum

PROG = "hydrofem"
#: Default output directory of every subcommand.
DEFAULT_OUT = "hydrofem-out"
#: Analytic hydrodynamic models selectable with ``--model``.
MODELS: dict[str, Callable[[], object]] = {
    "sader-blade": SaderBlade,
    "sader-cylinder": SaderCylinder,
}
DEFAULT_MODEL = "sader-blade"



class CommandError(ValueError):
    """Bad command-line input; reported as ``hydrofem: error: <message>`` with exit status 2."""


# --------------------------------------------------------------------------------------------
# shared helpers for subcommands
# --------------------------------------------------------------------------------------------
def _add_case_argument(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("case", nargs="?", default=None, metavar="CASE",
                        help=f"TOML case file or built-in case name (default: {DEFAULT_CASE})")


def _add_out_argument(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--out", default=DEFAULT_OUT, metavar="DIR", type=Path,
                        help=f"output directory (default: ./{DEFAULT_OUT})")


def _add_model_argument(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--model", default=DEFAULT_MODEL, choices=sorted(MODELS),
                        help=f"analytic hydrodynamic model (default: {DEFAULT_MODEL})")


def _load_case_with_overrides(args: argparse.Namespace) -> Case:
    """Load ``args.case`` and apply ``--x0`` (if the subcommand has it)."""
    case = load_case(args.case)
    x0 = getattr(args, "x0", None)
    if x0:
        try:
            case = dataclasses.replace(case, x0=tuple(x0))
        except ValueError as exc:
            raise CommandError(f"--x0: {exc}") from None
    return case


def _x0_label(x0: float) -> str:
    """File-name tag of a position: 0.25 -> 'x0-0.25'."""
    return f"x0-{x0:g}"


def _json_value(value):
    """JSON-safe value: numpy scalars to Python, inf/nan to None (null)."""
    if isinstance(value, (np.floating, float)):
        value = float(value)
        return value if math.isfinite(value) else None
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, np.bool_):
        return bool(value)
    return value


def _warn(message: str) -> None:
    print(f"{PROG}: warning: {message}", file=sys.stderr)


# --------------------------------------------------------------------------------------------
# hydrofem spectrum
# --------------------------------------------------------------------------------------------
def _register_spectrum(subparsers) -> None:
    p = subparsers.add_parser(
        "spectrum",
        help="analytic multimode noise spectrum, peak and diagnostics tables, ring-down",
        description="Compute the thermal noise spectrum G_W(x0, f) of the case's beam in its "
                    "fluid with an analytic (unbounded-fluid) hydrodynamic model, print the "
                    "peak table and the continuum diagnostics, and write CSV/JSON/PNG outputs.")
    _add_case_argument(p)
    p.add_argument("--x0", nargs="+", type=float, metavar="X",
                   help="measurement position(s) in (0, 1), normalised by the length "
                        "(default: the case's x0)")
    _add_model_argument(p)
    _add_out_argument(p)
    p.set_defaults(func=_cmd_spectrum)


@dataclasses.dataclass(frozen=True)
class _SpectrumResult:
    """Everything ``hydrofem spectrum`` computes for one x0 (SI units)."""

    x0: float
    spectrum: Spectrum
    peaks: tuple[Peak, ...]
    diagnostics: DiagnosticsTable
    times: np.ndarray
    ringdown: np.ndarray
    autocorrelation: np.ndarray
    tau1: float


def _compute_spectrum(case: Case, model, x0: float) -> _SpectrumResult:
    from .run import model_result

    r = model_result(case, model, x0)
    return _SpectrumResult(x0=x0, spectrum=r.spectrum, peaks=r.peaks,
                           diagnostics=diagnostics_from_spectrum(r.spectrum), times=r.times,
                           ringdown=r.ringdown, autocorrelation=r.autocorrelation,
                           tau1=1.0 / float(r.spectrum.natural_frequencies[0]))


def peak_table_text(peaks, title: str = "") -> str:
    """Text table of the peaks: n, f_p,n (MHz), G_W,p,n (nm^2/GHz), Q_n, with markers.

    ``*`` after G_W: the total spectrum has no local maximum for the mode (masked); the value
    is the peak of the mode's own term. ``node``: x0 is a node of the mode (not seen).
    """
    lines = [title] if title else []
    lines.append(f"{'n':>3}  {'f_p,n/MHz':>10}  {'G_W,p,n/(nm^2/GHz)':>19}  {'Q_n':>7}")
    masked = False
    for p in peaks:
        if p.is_node:
            g = "node"
        else:
            g = f"{p.psd * 1e27:.5g}" + ("" if p.is_maximum else "*")
            masked |= not p.is_maximum
        lines.append(f"{p.mode:>3}  {p.frequency / 1e6:>10.4f}  {g:>19}  "
                     f"{p.quality_factor:>7.3g}")
    if masked:
        lines.append("  * masked: no local maximum of the total spectrum; peak of the mode's "
                     "own term")
    return "\n".join(lines)


def _write_spectrum_outputs(directory: Path, case: Case, model_name: str,
                            results: list[_SpectrumResult]) -> None:
    from .plotting import plot_spectrum, plot_timeseries

    summary = {
        "hydrofem_version": __version__,
        "case": case.name,
        "case_source": case.source,
        "model": model_name,
        "fluid": case.fluid.name,
        "temperature_K": case.temperature,
        "n_modes": case.n_modes,
        "units": "SI (Hz, m^2/Hz, m, kg, N/m, s); null = infinite (node)",
        "positions": [],
    }
    for r in results:
        tag = _x0_label(r.x0)
        s = r.spectrum
        n_modes = s.n_modes
        _write_csv(directory / f"spectrum_{tag}.csv",
                   ["f_Hz", "G_W_m2_per_Hz"] + [f"G_W_mode{n}_m2_per_Hz"
                                                 for n in range(1, n_modes + 1)],
                   (np.column_stack([s.frequencies, s.psd, s.modal_psd.T]).tolist()))
        _write_csv(directory / f"peaks_{tag}.csv",
                   ["mode", "f_p_Hz", "G_W_p_m2_per_Hz", "quality_factor", "is_maximum",
                    "is_node"],
                   ([p.mode, repr(p.frequency), repr(p.psd), repr(p.quality_factor),
                     p.is_maximum, p.is_node] for p in r.peaks))
        _write_csv(directory / f"timeseries_{tag}.csv", ["t_s", "W_m", "C_m2"],
                   np.column_stack([r.times, r.ringdown, r.autocorrelation]).tolist())
        summary["positions"].append({
            "x0": r.x0,
            "peaks": [{k: _json_value(v) for k, v in dataclasses.asdict(p).items()}
                      for p in r.peaks],
            "diagnostics": [{k: _json_value(v) for k, v in row.as_dict().items()}
                            for row in r.diagnostics],
        })
        title = f"{case.name}: {case.fluid.name or 'fluid'}, {model_name}, x0 = {r.x0:g}"
        plot_spectrum(s, directory / f"spectrum_{tag}.png", title=title)
        plot_timeseries(r.times, r.ringdown, r.autocorrelation, directory /
                        f"timeseries_{tag}.png", tau=r.tau1, title=title)
    with open(directory / "summary.json", "w", encoding="utf-8") as fh:
        json.dump(summary, fh, indent=2, allow_nan=False)
        fh.write("\n")


def _cmd_spectrum(args: argparse.Namespace) -> int:
    case = _load_case_with_overrides(args)
    model = MODELS[args.model]()
    results = [_compute_spectrum(case, model, x0) for x0 in case.x0]

    for r in results:
        print(peak_table_text(r.peaks, title=f"Peaks of G_W: case {case.name} "
                                             f"({case.fluid.name or 'fluid'}), {args.model}, "
                                             f"x0 = {r.x0:g}"))
        print()
        print(r.diagnostics.to_text())
        print()
    warning = continuum_warning(row for r in results for row in r.diagnostics)
    if warning:
        _warn(warning)

    with atomic_output_dir(args.out) as tmp:
        _write_spectrum_outputs(tmp, case, args.model, results)
        written = sorted(p.name for p in tmp.iterdir())
    print(f"wrote {len(written)} files to {args.out}: {', '.join(written)}")
    return 0


# --------------------------------------------------------------------------------------------
# hydrofem gamma
# --------------------------------------------------------------------------------------------
def _register_gamma(subparsers) -> None:
    p = subparsers.add_parser(
        "gamma",
        help="build (or load from the cache) the FEM Gamma table and plot it beside Sader",
        description="Solve the unsteady Stokes problem on the case's cross-section in its box "
                    "on a grid of Reynolds numbers and floor gaps (parallel, disk-cached), "
                    "print Gamma' and Gamma'' beside Sader's zero-thickness blade, and write "
                    "the table (netCDF, CSV) and a plot.")
    _add_case_argument(p)
    p.add_argument("--floor-gap", nargs="+", type=float, metavar="M",
                   help="floor gap(s) in m (default: the case's)")
    p.add_argument("--re-min", type=float, help="smallest Re of the grid")
    p.add_argument("--re-max", type=float, help="largest Re of the grid")
    p.add_argument("--n", type=int, help="number of Re grid points (>= 4)")
    p.add_argument("--workers", type=int, default=None,
                   help="parallel processes for the solves (default: all cores)")
    _add_out_argument(p)
    p.set_defaults(func=_cmd_gamma)


def table_grid(case: Case, re_min=None, re_max=None, n=None) -> np.ndarray:
    """The Re grid of a case's Gamma table (:meth:`Case.reynolds_grid`), with overrides."""
    from .tables import reynolds_grid

    base = case.reynolds_grid()
    if re_min is None and re_max is None and n is None:
        return base
    kind = dict(case.table).get("kind", "log")
    return reynolds_grid(base[0] if re_min is None else re_min,
                         base[-1] if re_max is None else re_max,
                         base.size if n is None else n, kind=kind)


def gamma_table_text(table) -> str:
    """Text table: Re, then Gamma', Gamma'' of every floor gap and of Sader's blade."""
    blade = SaderBlade().gamma(table.reynolds)
    header = f"{'Re':>10}"
    for gap in table.floor_gaps:
        label = f"l_f={gap * 1e6:g}um"
        header += f"  {label + ' G_re':>16}  {'G_im':>11}"
    header += f"  {'blade G_re':>11}  {'G_im':>11}"
    lines = [header]
    for j, re in enumerate(table.reynolds):
        row = f"{re:>10.4g}"
        for i in range(table.floor_gaps.size):
            g = table.values[i, j]
            row += f"  {g.real:>16.6g}  {g.imag:>11.6g}"
        row += f"  {blade[j].real:>11.6g}  {blade[j].imag:>11.6g}"
        lines.append(row)
    return "\n".join(lines)


def _cmd_gamma(args: argparse.Namespace) -> int:
    from .plotting import plot_gamma
    from .tables import GammaTable

    case = load_case(args.case)
    gaps = tuple(args.floor_gap) if args.floor_gap else case.floor_gaps
    reynolds = table_grid(case, args.re_min, args.re_max, args.n)
    table = GammaTable.build(case.fem_section(), case.wall_gap, gaps, reynolds,
                             workers=args.workers, **dict(case.fem))
    print(f"Gamma of case {case.name}: {table.section.label()}, wall gap "
          f"{case.wall_gap * 1e6:g} um (Sader convention, Gamma'' > 0 is damping)")
    print(gamma_table_text(table))

    dense = np.geomspace(table.reynolds[0], table.reynolds[-1], 400)
    curves = {f"FEM, floor gap {gap * 1e6:g} um": table.gamma(dense, gap)
              for gap in table.floor_gaps}
    curves["Sader blade (unbounded, zero thickness)"] = SaderBlade().gamma(dense)
    with atomic_output_dir(args.out) as tmp:
        table.save(tmp / "gamma_table.nc")
        _write_csv(tmp / "gamma_table.csv",
                   ["reynolds"] + [f"{part}_floor{gap:g}m" for gap in table.floor_gaps
                                   for part in ("gamma_re", "gamma_im")],
                   ([re] + [v for i in range(table.floor_gaps.size)
                            for v in (table.values[i, j].real, table.values[i, j].imag)]
                    for j, re in enumerate(table.reynolds)))
        plot_gamma(dense, curves, tmp / "gamma.png",
                   title=f"{case.name}: Gamma of the section in the box vs Sader's blade")
        written = sorted(p.name for p in tmp.iterdir())
    print(f"wrote {len(written)} files to {args.out}: {', '.join(written)}")
    return 0


# --------------------------------------------------------------------------------------------
# entry point
# --------------------------------------------------------------------------------------------
#: Register functions of all subcommands, in the order shown by ``--help``.
def _register_sweep(subparsers) -> None:
    from .sweep import add_subcommand

    add_subcommand(subparsers)


def _register_run(subparsers) -> None:
    from .run import add_run_subcommand

    add_run_subcommand(subparsers)


def _register_reproduce(subparsers) -> None:
    from .reproduce import add_reproduce_subcommand

    add_reproduce_subcommand(subparsers)


SUBCOMMANDS: list[Callable] = [_register_run, _register_reproduce, _register_spectrum,
                               _register_gamma, _register_sweep]


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with every subcommand of :data:`SUBCOMMANDS`."""
    parser = argparse.ArgumentParser(
        prog=PROG,
        description="Thermal multimode noise of micro- and nanobeams in viscous fluids.")
    parser.add_argument("--version", action="version", version=f"{PROG} {__version__}")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND")
    subparsers.required = True
    for register in SUBCOMMANDS:
        register(subparsers)
    return parser


def _one_line(exc: BaseException) -> str:
    text = " ".join(str(exc).split())
    return text or type(exc).__name__


def main(argv: list[str] | None = None) -> int:
    """Run the command line; return the exit status (0 ok, 2 bad input, 130 interrupted).

    Parameters
    ----------
    argv : list of str, optional
        Arguments without the program name (default: ``sys.argv[1:]``).
    """
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help, --version, usage errors (argparse prints them)
        return exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 2)
    try:
        return int(args.func(args) or 0)
    except (ValueError, OSError) as exc:  # CaseError, CommandError, validation, I/O
        print(f"{PROG}: error: {_one_line(exc)}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"{PROG}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
