"""Benchmark: ``hydrofem reproduce`` from a cold and a warm Gamma cache, side by side.

Run: ``python validation/benchmark_reproduce.py [--workers N]``. Both runs are subprocesses of
the real command (``python -m hydrofem.cli reproduce``, what the ``hydrofem`` script runs) with
``HYDROFEM_CACHE_DIR`` set to a fresh temporary directory, so the first run builds every FEM
table and the second finds them all. Then: where the time goes, from the report's stage
timings (table, spectra, transforms per fluid; the rest of the wall time is start-up, figures
and files) and an in-process profile of one FEM table row (meshing, assembly, factorisation,
solve). Targets (with the axial column, the default): cold < 60 s, warm < 3 s (2 cores).

``--warm-only``: no cold run and no temporary cache. The command runs against the user's
default Gamma cache, which must already hold the paper's tables (run ``hydrofem reproduce``
once); a run that finds a table missing would build it (minutes), so the script checks the
report's table stages and calls such a run not warm. It times the warm command with the
axial column (the default) and with ``--no-axial``, ``--repeat`` runs each (alternating),
and prints the median and best wall and the median CPU seconds (the command's process and
its file processes) beside the warm target (< 3 s, issue 8 item 5, judged on the median),
what of the environment moves them (dask installed, bytecode caching off), and the report's
stage timings.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from _common import ROOT, script_parser

#: Warm target of ``--warm-only`` (s, 2 cores), with and without the axial column.
WARM_TARGET = 3.0
#: Targets of the cold and the warm run with the axial column (s, 2 cores; issue 8 item 5:
#: cold < 60 s, warm < 3 s; the first round's were 180 s and 10 s without it).
TARGETS = {"cold": 60.0, "warm": WARM_TARGET}
#: A warm run reads every table: its table stages stay below this (s); a build takes minutes.
WARM_TABLE_STAGES = 10.0


def command(out: Path, workers: int | None) -> list[str]:
    """The ``hydrofem reproduce`` command line."""
    extra = ["--out", str(out)] + ([] if workers is None else ["--workers", str(workers)])
    return [sys.executable, "-m", "hydrofem.cli", "reproduce", *extra]


def timed_run(cmd: list[str], env: dict) -> tuple[float, subprocess.CompletedProcess]:
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, env=env, cwd=ROOT, capture_output=True, text=True)
    elapsed = time.perf_counter() - t0
    if proc.returncode != 0:
        sys.exit(f"reproduce failed ({proc.returncode}):\n{proc.stderr[-4000:]}")
    return elapsed, proc


def timed_cpu_run(cmd: list[str], env: dict) -> tuple[float, float]:
    """(wall, CPU) seconds of one run of ``cmd``; CPU includes its child processes."""
    import resource

    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    wall, _ = timed_run(cmd, env)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def warm_only(workers: int | None, repeat: int) -> int:
    """Time the warm command with and without the axial column against the default cache."""
    env = dict(os.environ, MPLBACKEND="Agg",
               PYTHONPATH=os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]))
    env.pop("HYDROFEM_CACHE_DIR", None)
    variants = (("axial (default)", []), ("--no-axial", ["--no-axial"]))
    runs = {label: [] for label, _ in variants}
    stages, cold = {}, []
    with tempfile.TemporaryDirectory(prefix="hydrofem-bench-") as tmp:
        for i in range(repeat):  # the variants alternate: both see the same machine load
            for label, extra in variants:
                out = Path(tmp) / f"{label[:5]}-{i}"
                runs[label].append(timed_cpu_run(command(out, workers) + extra, env))
                timings = json.loads((out / "report.json").read_text())["timings_s"]
                tables = sum(v for k, v in timings.items() if k.endswith(".table"))
                if tables > WARM_TABLE_STAGES:
                    cold.append(f"{label} run {i + 1}: table stages {tables:.0f} s")
                stages[label] = timings
    print(f"\n{'warm hydrofem reproduce':<24} {'median wall':>11} {'best':>6} {'CPU':>6} "
          f"{'target':>7}  verdict (median)")
    for label, samples in runs.items():
        walls, cpus = np.array(samples).T
        ok = "ok" if np.median(walls) < WARM_TARGET else "MISSED"
        print(f"{label:<24} {np.median(walls):>11.2f} {walls.min():>6.2f} "
              f"{np.median(cpus):>6.2f} {WARM_TARGET:>7.0f}  {ok}")
    print(f"(s, {repeat} run(s) each; CPU: the command and its file processes, median; on a "
          f"shared machine the wall time also holds the waits for a core)")
    print(environment_note(env) + "\n")
    print(stage_table(stages["axial (default)"], stages["--no-axial"], ("axial", "2D only")))
    if cold:
        print("\nNOT WARM (a table was built, the default cache lacks it):", "; ".join(cold))
        return 1
    return 0


def environment_note(env: dict) -> str:
    """What of the environment moves the warm time: dask installed (xarray then imports it
    on its first variable, ~0.3 s), bytecode caching off (every run compiles hydrofem)."""
    from importlib.util import find_spec

    dask = ("installed (xarray imports it: ~0.3 s)" if find_spec("dask") is not None
            else "absent")
    bytecode = ("OFF (PYTHONDONTWRITEBYTECODE: every run compiles hydrofem, ~0.1 s)"
                if env.get("PYTHONDONTWRITEBYTECODE") else "on")
    return f"environment: dask {dask}; bytecode caching {bytecode}"


def stage_table(cold: dict, warm: dict, names=("cold", "warm")) -> str:
    """The report's stage timings of two runs side by side (every stage of the first)."""
    lines = [f"{'stage (report timings, s)':<28} {names[0]:>8} {names[1]:>8}"]
    lines += [f"{k:<28} {cold[k]:>8.2f} " + (f"{warm[k]:>8.2f}" if k in warm else f"{'-':>8}")
              for k in cold]
    return "\n".join(lines)


def fem_profile(n_solves: int = 5) -> dict:
    """Meshing, assembly, factorisation and solve times of one paper box (air, l_f = 2 um)."""
    from hydrofem.study.case import load_case

    from hydrofem.fem import Box, FEMModel

    case = load_case("paper-air")
    model = FEMModel(case.fem_section(), Box(case.wall_gap, 2e-6), **dict(case.fem))
    out = {}
    t = time.perf_counter()
    _ = model.mesh
    out["meshing"] = time.perf_counter() - t
    t = time.perf_counter()
    solver = model.solver
    out["spaces + forms"] = time.perf_counter() - t
    grid = case.reynolds_grid()
    re = grid[:: max(1, len(grid) // n_solves)][:n_solves]
    assembly = factor = solve = 0.0
    op = solver._operator(False)  # the 2D operator
    for r in re:  # the steps of StokesSolver.force, timed one by one (private API: profiling)
        t = time.perf_counter()
        op.set(float(r), 0.0)
        t1 = time.perf_counter()
        op.factor(True, solver.inverse)
        t2 = time.perf_counter()
        solver._solve_force(op, True)  # refactorises (Update) and back-substitutes
        t3 = time.perf_counter()
        assembly, factor = assembly + t1 - t, factor + t2 - t1
        solve += max((t3 - t2) - (t2 - t1), 0.0)  # minus the second factorisation
    out["assembly per Re"] = assembly / len(re)
    out["factorisation per Re"] = factor / len(re)
    out["solve per Re"] = solve / len(re)
    out["ndof"] = solver.ndof
    out["elements"] = model.mesh.ne
    return out


def _positive_int(text: str) -> int:
    """An argparse type: an integer >= 1, by hydrofem's check (else a usage error, exit 2)."""
    from hydrofem.utils.validation import require_count

    value = text  # refused below, with the text in the message, unless a number
    for number in (int, float):
        try:
            value = number(text)
            break
        except ValueError:
            continue
    try:
        return require_count("--repeat", value)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def main(argv=None) -> int:
    parser = script_parser(__doc__, quick=False)
    parser.add_argument("--workers", type=int, default=None)
    parser.add_argument("--warm-only", action="store_true",
                        help="time only warm runs, against the default Gamma cache")
    parser.add_argument("--repeat", type=_positive_int, default=1,
                        help="runs per variant with --warm-only, alternating (median and best "
                             "shown; the verdict is the median's)")
    args = parser.parse_args(argv)
    if args.warm_only:
        return warm_only(args.workers, args.repeat)
    with tempfile.TemporaryDirectory(prefix="hydrofem-bench-") as tmp:
        tmp = Path(tmp)
        env = dict(os.environ, HYDROFEM_CACHE_DIR=str(tmp / "cache"), MPLBACKEND="Agg",
                   PYTHONPATH=os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]))
        cmd_cold, cmd_warm = command(tmp / "cold", args.workers), command(tmp / "warm",
                                                                         args.workers)
        print("command:", " ".join(cmd_cold[:1] + ["..."] + cmd_cold[-4:]))
        t_cold, _ = timed_run(cmd_cold, env)
        t_warm, _ = timed_run(cmd_warm, env)
        cold = json.loads((tmp / "cold" / "report.json").read_text())["timings_s"]
        warm = json.loads((tmp / "warm" / "report.json").read_text())["timings_s"]
        n_cache = len(list((tmp / "cache").glob("*.nc")))
    print(f"\n{'run':<6} {'wall (s)':>9} {'target':>8}  verdict")
    for name, t in (("cold", t_cold), ("warm", t_warm)):
        ok = "ok" if t < TARGETS[name] else "MISSED"
        print(f"{name:<6} {t:>9.1f} {TARGETS[name]:>8.0f}  {ok}")
    print(f"({n_cache} cached Gamma rows; the wall time includes interpreter start, imports, "
          f"figures and files: ~{t_warm - warm['compute']:.1f} s warm)\n")
    print(stage_table(cold, warm))
    print("\nFEM, one table row (paper air box, l_f = 2 um, order 4), in-process:")
    prof = fem_profile()
    for k, v in prof.items():
        print(f"  {k:<26} {v:.3f} s" if isinstance(v, float) else f"  {k:<26} {v}")
    n_rows = 4
    n_re = 41
    est = n_rows * (prof["meshing"] + prof["spaces + forms"]) + n_rows * n_re * (
        prof["assembly per Re"] + prof["factorisation per Re"] + prof["solve per Re"])
    table = cold.get("water.table", np.nan) + cold.get("air.table", np.nan)
    print(f"  => serial estimate for {n_rows} rows x {n_re} Re: {est:.0f} s "
          f"(cold table stage: {table:.0f} s on the pool)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
