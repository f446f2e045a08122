"""The ``hydrofem`` command line: the top layer, which nothing in the package imports.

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

Adding a command
----------------
Add a module ``hydrofem/cli/<name>.py`` with ``register(subparsers)``, which adds the parser
(with the shared :func:`add_case_argument`, :func:`add_out_argument`) and sets
``func=<handler>``, and the handler ``(args) -> int``; list the module in :data:`COMMANDS`.
Compute everything first, then write the files inside
``with hydrofem.io.atomic_output_dir(args.out) as tmp:`` so that a failure leaves nothing
half-written. Raise ``ValueError`` (or :class:`CommandError`) for bad input.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from pathlib import Path

from .. import __version__
from ..case import DEFAULT_CASE

PROG = "hydrofem"
#: Default output directory of every command.
DEFAULT_OUT = "hydrofem-out"
#: The command modules, in the order shown by ``--help``.
COMMANDS = ("run", "reproduce", "spectrum", "gamma", "sweep", "fit")


class CommandError(ValueError):
    """Bad command-line input; reported as ``hydrofem: error: <message>`` with exit status 2."""


def add_case_argument(parser: argparse.ArgumentParser) -> None:
    """The optional positional ``CASE`` (a TOML file or a built-in case name)."""
    parser.add_argument("case", nargs="?", default=None, metavar="CASE",
                        help=f"TOML case file or built-in case name (default: {DEFAULT_CASE})")


def add_out_argument(parser: argparse.ArgumentParser, default: str = DEFAULT_OUT) -> None:
    """``--out DIR``."""
    parser.add_argument("--out", default=Path(default), metavar="DIR", type=Path,
                        help=f"output directory (default: ./{default})")


def add_workers_argument(parser, help_text="processes for the FEM table (default: all cores)"):
    """``--workers N`` (validated by the execution layer: N >= 1)."""
    parser.add_argument("--workers", type=int, default=None, metavar="N", help=help_text)


def check_workers(workers) -> None:
    """``--workers`` must be >= 1 (checked before any work)."""
    if workers is not None and workers < 1:
        raise CommandError(f"--workers must be >= 1, got {workers}")


def warn(message: str) -> None:
    """``hydrofem: warning: ...`` on stderr."""
    print(f"{PROG}: warning: {message}", file=sys.stderr)


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with every command of :data:`COMMANDS`."""
    parser = argparse.ArgumentParser(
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
