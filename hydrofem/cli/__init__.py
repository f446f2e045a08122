"""The ``hydrofem`` command line: the top layer, which nothing in the package imports.

Usage::

    hydrofem --version
    hydrofem run [CASE] [--out DIR] [--workers N]          (the main job)
    hydrofem reproduce [--out DIR]                         (every case of the paper, report)
    hydrofem spectrum [CASE] [--x0 X ...] [--model sader-blade|sader-cylinder] [--out DIR]
    hydrofem gamma [CASE] [--floor-gap M ...] [--re-min RE --re-max RE --n N] [--out DIR]
    hydrofem sweep [CASE] --floor-gaps START:STOP:N [--log] [--workers N | --scheduler ADDR
                   | --dask-local N] [--out DIR]

``CASE`` is a TOML case file or the name of a built-in case (see :mod:`hydrofem.study.case`; default
``paper-air``). Every command writes into its own folder by default, ``hydrofem-out/<command>``.
Lengths and frequencies on the command line take units (``--floor-gap 2um``, ``--floor-gaps
0.5um:10um:20``); a plain number is SI. Every command takes ``--quiet`` (no progress bars).

Exit status: 0 success; 1 the computation failed (a mesh or solve of a geometry, or some points
of a sweep: what was computed is written, see the message); 2 bad input of any kind (a
``ValueError`` from anywhere, a missing case file, an unknown key), one line ``hydrofem: error:
...`` on stderr; 130 interrupted (SIGINT, Ctrl-C), 143 terminated (SIGTERM): every worker
process is stopped and no partial output or cache file is left.

Adding a command
----------------
Add a module ``hydrofem/cli/<name>.py`` with ``register(subparsers)``, which adds the parser
(with the shared :func:`add_case_argument`, :func:`add_out_argument`) and sets
``func=<handler>``, and the handler ``(args) -> int``; list the module in :data:`COMMANDS`.
Compute everything first, then write the files inside
``with hydrofem.utils.io.atomic_output_dir(args.out) as tmp:`` so that a failure leaves nothing
half-written. Raise ``ValueError`` (or :class:`CommandError`) for bad input.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import re
import signal
import sys
import warnings
from pathlib import Path

from ..errors import GeometryError, SolverError
from ..study.case import DEFAULT_CASE
from ..version import __version__

PROG = "hydrofem"
#: Parent of the default output directories: command ``C`` writes into ``hydrofem-out/C``.
DEFAULT_OUT = "hydrofem-out"
#: Exit status of a computation that failed (in part), of bad input, of SIGINT and SIGTERM.
EXIT_FAILED, EXIT_USAGE = 1, 2
EXIT_SIGNAL = {signal.SIGINT: 130, signal.SIGTERM: 143}
#: What argparse must read as a (negative) value, not as an option: -1e-6, -2um, -1um:2um:3
_NEGATIVE_VALUE = re.compile(r"^-(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?[\sA-Za-z_/^.:\d+-]*$")
#: The command modules, in the order shown by ``--help``.
COMMANDS = ("run", "reproduce", "spectrum", "gamma", "sweep", "fit")


class CommandError(ValueError):
    """Bad command-line input; reported as ``hydrofem: error: <message>`` with exit status 2."""


class ComputationFailed(RuntimeError):
    """Some (or all) of a command's computation failed; exit status 1 with the message."""


class Terminated(KeyboardInterrupt):
    """Raised in the main process by SIGTERM and SIGINT (a ``KeyboardInterrupt``, so that no
    ``except Exception`` stops it); ``signum`` is the signal."""

    def __init__(self, signum: int):
        super().__init__(signal.Signals(signum).name)
        self.signum = signum


class _Parser(argparse.ArgumentParser):
    """ArgumentParser that reads ``-1e-6`` and ``-2um`` as values (argparse alone takes them
    for options and says "expected one argument"), so that they reach the range checks."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = _NEGATIVE_VALUE


def quantity(unit: str, name: str):
    """An argparse ``type``: a number in the SI ``unit`` or a quantity (``2um``, ``10 MHz``)."""
    from ..utils.units import to_si

    def convert(text: str) -> float:
        try:
            return float(to_si(name, text, unit))
        except ValueError as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None
    convert.__name__ = f"quantity in {unit}"
    return convert


def default_out(command: str) -> Path:
    """The default output directory of ``command``: ``hydrofem-out/<command>``."""
    return Path(DEFAULT_OUT) / command


def add_quiet_argument(parser: argparse.ArgumentParser) -> None:
    """``--quiet``: no progress bars (warnings and the summary are still printed)."""
    parser.add_argument("--quiet", action="store_true", help="no progress bars")


def progress_wanted(args) -> bool:
    """Progress bars unless ``--quiet``; tqdm itself stays silent when stderr is no terminal."""
    return not getattr(args, "quiet", False)


def add_case_argument(parser: argparse.ArgumentParser) -> None:
    """The optional positional ``CASE`` (a TOML file or a built-in case name)."""
    parser.add_argument("case", nargs="?", default=None, metavar="CASE",
                        help=f"TOML case file or built-in case name (default: {DEFAULT_CASE})")


def add_out_argument(parser: argparse.ArgumentParser, command: str) -> None:
    """``--out DIR`` (default :func:`default_out` of ``command``) and ``--quiet``."""
    default = default_out(command)
    parser.add_argument("--out", default=default, metavar="DIR", type=Path,
                        help=f"output directory (default: ./{default.as_posix()})")
    add_quiet_argument(parser)


def add_workers_argument(parser, help_text="processes for the FEM table (default: all cores)"):
    """``--workers N`` (validated by the execution layer: N >= 1)."""
    parser.add_argument("--workers", type=int, default=None, metavar="N", help=help_text)


def add_hydrodynamics_arguments(parser: argparse.ArgumentParser) -> None:
    """``--hydrodynamics {2d,diagonal,full}`` and ``--harmonics J`` (override the case's
    ``[spectrum] hydrodynamics`` and ``n_harmonics``)."""
    from ..study.case import HYDRODYNAMICS_CHOICES

    parser.add_argument("--hydrodynamics", choices=HYDRODYNAMICS_CHOICES, default=None,
                        help="2d: one Gamma(Re) per floor gap; diagonal: axial flow, "
                             "Gamma(omega, kappa_n) per mode; full: the modal matrix "
                             "Gamma_nm and the coupled spectrum (default: the case's)")
    parser.add_argument("--harmonics", type=int, default=None, metavar="J",
                        help="axial harmonics J of --hydrodynamics full (>= the number of "
                             "modes; default: the case's, else 128)")


def with_hydrodynamics(case, args):
    """The case with the ``--hydrodynamics`` / ``--harmonics`` options applied (validated)."""
    import dataclasses

    changes = {}
    if getattr(args, "hydrodynamics", None) is not None:
        changes["hydrodynamics"] = args.hydrodynamics
    if getattr(args, "harmonics", None) is not None:
        changes["n_harmonics"] = args.harmonics
    if not changes:
        return case
    try:
        out = dataclasses.replace(case, **changes)
    except ValueError as exc:
        text = str(exc).replace("n_harmonics (J)", "--harmonics J")
        raise CommandError(text) from None
    if "n_harmonics" in changes and out.hydrodynamics != "full":
        raise CommandError(f"--harmonics J is used only with --hydrodynamics full (the case's "
                           f"hydrodynamics is {out.hydrodynamics!r})")
    return out


def check_workers(workers) -> None:
    """``--workers`` must be >= 1 (checked before any work)."""
    if workers is not None and workers < 1:
        raise CommandError(f"--workers must be >= 1, got {workers}")


def warn(message: str) -> None:
    """``hydrofem: warning: ...`` on stderr."""
    print(f"{PROG}: warning: {message}", file=sys.stderr)


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with every command of :data:`COMMANDS`."""
    parser = _Parser(
        prog=PROG,
        description="Thermal multimode noise of micro- and nanobeams in viscous fluids.")
    parser.add_argument("--version", action="version", version=f"{PROG} {__version__}")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND")
    subparsers.required = True
    for name in COMMANDS:
        importlib.import_module(f"{__name__}.{name}").register(subparsers)
    return parser


def _one_line(exc: BaseException) -> str:
    text = " ".join(str(exc).split())
    return text or type(exc).__name__


def _raise_terminated(signum, _frame):
    raise Terminated(signum)


@contextlib.contextmanager
def _command_environment():
    """SIGTERM and SIGINT raise :class:`Terminated` (the execution layer then stops its
    workers, the atomic writers remove their temporary files); warnings print as
    ``hydrofem: warning: ...``. Restored on exit."""
    previous = {s: signal.getsignal(s) for s in EXIT_SIGNAL}
    show = warnings.showwarning

    def showwarning(message, category, filename, lineno, file=None, line=None):
        print(f"{PROG}: warning: {_one_line(message)}", file=sys.stderr)

    try:
        for s in EXIT_SIGNAL:
            signal.signal(s, _raise_terminated)
    except ValueError:  # not the main thread: leave the signals alone
        previous = {}
    warnings.showwarning = showwarning
    try:
        yield
    finally:
        warnings.showwarning = show
        for s, handler in previous.items():
            signal.signal(s, handler)


def execute(func, args) -> int:
    """Run a command handler ``func(args)`` the way :func:`main` does; return the exit status.

    (Tests call it with a handler bound to a synthetic model.)
    """
    with _command_environment():
        try:
            return int(func(args) or 0)
        except (GeometryError, ComputationFailed, SolverError, FloatingPointError) as exc:
            print(f"{PROG}: error: {_one_line(exc)}", file=sys.stderr)
            return EXIT_FAILED
        except (ValueError, OSError) as exc:  # CaseError, CommandError, validation, I/O
            print(f"{PROG}: error: {_one_line(exc)}", file=sys.stderr)
            return EXIT_USAGE
        except KeyboardInterrupt as exc:
            signum = getattr(exc, "signum", signal.SIGINT)
            what = "terminated" if signum == signal.SIGTERM else "interrupted"
            print(f"{PROG}: {what}; workers stopped, nothing written", file=sys.stderr)
            return EXIT_SIGNAL[signum]


def main(argv: list[str] | None = None) -> int:
    """Run the command line; return the exit status (0 ok, 1 computation failed, 2 bad input,
    130 interrupted, 143 terminated).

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
    return execute(args.func, args)


def run() -> None:
    """The ``hydrofem`` script (and ``python -m hydrofem.cli``): :func:`main`, then exit."""
    sys.exit(main())


if __name__ == "__main__":  # pragma: no cover
    run()
