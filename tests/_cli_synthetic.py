"""Run a ``hydrofem`` command the way ``hydrofem.cli.main`` does, but with the synthetic
squeeze-film model instead of the FEM (for subprocess tests of the CLI's failure and signal
handling). Usage: ``python _cli_synthetic.py COST FAIL_GAPS_UM|- ARGS...``: COST s of CPU per
Re value, FAIL_GAPS_UM a comma list of floor gaps (um) whose model raises, ARGS the command.
"""

import sys

from hydrofem.cli import build_parser, execute
from hydrofem.cli.sweep import sweep_command
from hydrofem.errors import GeometryError
from hydrofem.testing import SyntheticSqueezeFilmFactory
from hydrofem.utils.parallel import Execution


class FailingFactory(SyntheticSqueezeFilmFactory):
    """The synthetic model, raising at the listed floor gaps as a failed FEM mesh does."""

    def __init__(self, cost, fail_um):
        object.__setattr__(self, "cost", cost)
        object.__setattr__(self, "fail_um", fail_um)

    def __call__(self, section, box, **discretisation):
        if any(abs(box.floor_gap * 1e6 - g) < 1e-9 for g in self.fail_um):
            raise GeometryError(f"synthetic mesh failure at floor gap {box.floor_gap:g} m")
        return super().__call__(section, box, **discretisation)


def _run(args, factory) -> int:
    """``hydrofem run`` with the synthetic model (all or nothing, as the real command)."""
    from hydrofem.report.results import run_case

    run_case(args.case, out=args.out, execution=Execution(workers=args.workers, progress=False),
             model_factory=factory)
    return 0


if __name__ == "__main__":
    cost, fail = float(sys.argv[1]), sys.argv[2]
    factory = FailingFactory(cost, [] if fail == "-" else [float(g) for g in fail.split(",")])
    args = build_parser().parse_args(sys.argv[3:])
    if args.command == "sweep":
        sys.exit(execute(lambda a: sweep_command(a, model_factory=factory), args))
    sys.exit(execute(lambda a: _run(a, factory), args))
