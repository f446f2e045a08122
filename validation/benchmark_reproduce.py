"""Benchmark: the wall-time budgets of ``hydrofem run`` and ``hydrofem reproduce`` (2 cores).

Run: ``python validation/benchmark_reproduce.py [--workers N] [--repeat N] [--tree DIR]``.
Every run is a subprocess of the real command (``python -m hydrofem.cli``, what the
``hydrofem`` script runs). A cold run has ``HYDROFEM_CACHE_DIR`` set to a fresh, empty
directory, so it builds every FEM table; the warm run of ``reproduce`` follows the cold one
on its cache, so it finds them all. Budgets (:data:`BUDGETS`, on 2 cores, judged on the
median of ``--repeat`` runs each):

* ``hydrofem run`` (the default case, 2D), cold: <= 15 s;
* ``hydrofem reproduce`` (with the FEM + axial flow column, the default), cold: <= 75 s;
* ``hydrofem reproduce``, warm: <= 10 s.

Then where the time goes: the report's stage timings (tables, spectra, transforms per run; the
rest of the wall time is start-up, figures and files) of the cold and the warm reproduce.
The exit status is 1 if a budget is missed.

``--warm-only``: only the warm ``reproduce``, against the user's default Gamma cache, which
must already hold the paper's tables (run ``hydrofem reproduce`` once). A run whose table
stages take longer than :data:`WARM_TABLE_STAGES` built a table: it is reported as not warm.

``--tree DIR``: time the ``hydrofem`` of another source tree (e.g. an earlier commit checked
out with ``git worktree add``); run the script once per tree to compare a change side by side.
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

#: Wall-time budgets in s on 2 cores (issue 19).
BUDGETS = {"run, cold": 15.0, "reproduce, cold": 75.0, "reproduce, warm": 10.0}
#: A warm run reads every table: its table stages stay below this (s); a build takes minutes.
WARM_TABLE_STAGES = 10.0


def command(name: str, out: Path, workers: int | None) -> list[str]:
    """The command line of ``hydrofem <name>`` (``run`` or ``reproduce``) writing to ``out``."""
    extra = ["--out", str(out), "--quiet"]
    extra += [] if workers is None else ["--workers", str(workers)]
    return [sys.executable, "-m", "hydrofem.cli", name, *extra]


def environment(tree: Path, cache: Path | None) -> dict:
    """The commands' environment: ``tree``'s hydrofem first on the path, the Agg backend, and
    ``cache`` as the Gamma cache (None: the user's default)."""
    env = dict(os.environ, MPLBACKEND="Agg",
               PYTHONPATH=os.pathsep.join([str(tree), os.environ.get("PYTHONPATH", "")]))
    env.pop("HYDROFEM_CACHE_DIR", None)
    if cache is not None:
        env["HYDROFEM_CACHE_DIR"] = str(cache)
    return env


def timed_run(cmd: list[str], env: dict, cwd: Path) -> float:
    """Wall seconds of one run of ``cmd`` (exits with its error output if it fails)."""
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, env=env, cwd=cwd, capture_output=True, text=True)
    elapsed = time.perf_counter() - t0
    if proc.returncode != 0:
        sys.exit(f"{' '.join(cmd[2:4])} failed ({proc.returncode}):\n{proc.stderr[-4000:]}")
    return elapsed


def report_timings(out: Path) -> dict:
    """The stage timings (s) of the report ``reproduce`` wrote into ``out``."""
    return json.loads((out / "report.json").read_text())["timings_s"]


def table_seconds(timings: dict) -> float:
    """The report's table stages (s): a warm run only reads the tables."""
    return sum(v for k, v in timings.items() if k.endswith(".table"))


def verdicts(samples: dict) -> tuple[str, bool]:
    """The table of median, best and budget per measurement; True if every budget holds."""
    lines = [f"{'measurement':<18} {'median (s)':>10} {'best':>6} {'budget':>7}  verdict"]
    ok = True
    for name, walls in samples.items():
        median = float(np.median(walls))
        held = median <= BUDGETS[name]
        ok &= held
        lines.append(f"{name:<18} {median:>10.1f} {min(walls):>6.1f} {BUDGETS[name]:>7.0f}  "
                     f"{'ok' if held else 'MISSED'}")
    return "\n".join(lines), ok


def stage_table(runs: dict) -> str:
    """The report's stage timings of ``runs`` ({name: timings}) side by side (the stages of
    the first)."""
    lines = [f"{'stage (report timings, s)':<28}" + "".join(f" {n:>8}" for n in runs)]
    for k in next(iter(runs.values())):
        lines.append(f"{k:<28}" + "".join(f" {t[k]:>8.2f}" if k in t else f" {'-':>8}"
                                          for t in runs.values()))
    return "\n".join(lines)


def warm_only(tree: Path, workers: int | None, repeat: int) -> int:
    """Time the warm ``reproduce`` against the user's default Gamma cache."""
    env = environment(tree, None)
    walls, not_warm = [], []
    with tempfile.TemporaryDirectory(prefix="hydrofem-bench-") as tmp:
        for i in range(repeat):
            out = Path(tmp) / f"warm-{i}"
            walls.append(timed_run(command("reproduce", out, workers), env, tree))
            timings = report_timings(out)
            if table_seconds(timings) > WARM_TABLE_STAGES:
                not_warm.append(f"run {i + 1}: table stages {table_seconds(timings):.0f} s")
    text, ok = verdicts({"reproduce, warm": walls})
    print(f"\n{text}\n({repeat} run(s); on a shared machine the wall time also holds the "
          f"waits for a core)\n")
    print(stage_table({"warm": timings}))
    if not_warm:
        print("\nNOT WARM (a table was built, the default cache lacks it):", "; ".join(not_warm))
        return 1
    return 0 if ok else 1


def budgets(tree: Path, workers: int | None, repeat: int) -> int:
    """Time the cold ``run``, the cold and the warm ``reproduce``, ``repeat`` times each."""
    samples = {name: [] for name in BUDGETS}
    with tempfile.TemporaryDirectory(prefix="hydrofem-bench-") as tmp:
        tmp = Path(tmp)
        for i in range(repeat):  # a fresh cache for every cold run
            env = environment(tree, tmp / f"cache-run-{i}")
            samples["run, cold"].append(
                timed_run(command("run", tmp / f"run-{i}", workers), env, tree))
            env = environment(tree, tmp / f"cache-reproduce-{i}")
            for state in ("cold", "warm"):
                samples[f"reproduce, {state}"].append(timed_run(
                    command("reproduce", tmp / f"{state}-{i}", workers), env, tree))
        cold, warm = report_timings(tmp / f"cold-{repeat - 1}"), report_timings(
            tmp / f"warm-{repeat - 1}")
    text, ok = verdicts(samples)
    print(f"\nhydrofem of {tree}\n{text}\n({repeat} run(s) each; the wall time includes the "
          f"interpreter's start, the imports, the figures and files: "
          f"{samples['reproduce, warm'][-1] - warm['compute']:.1f} s of the last warm "
          f"reproduce)\n")
    print(stage_table({"cold": cold, "warm": warm}))
    return 0 if ok else 1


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
    parser.add_argument("--repeat", type=_positive_int, default=1,
                        help="runs per measurement (the verdict is the median's)")
    parser.add_argument("--warm-only", action="store_true",
                        help="time only the warm reproduce, against the default Gamma cache")
    parser.add_argument("--tree", type=Path, default=ROOT,
                        help="the hydrofem source tree to time (default: this checkout)")
    args = parser.parse_args(argv)
    tree = args.tree.expanduser().resolve()
    if not (tree / "hydrofem" / "__init__.py").is_file():
        parser.error(f"--tree: no hydrofem package in {str(tree)!r}")
    if args.warm_only:
        return warm_only(tree, args.workers, args.repeat)
    return budgets(tree, args.workers, args.repeat)


if __name__ == "__main__":
    sys.exit(main())
