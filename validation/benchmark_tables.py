"""Benchmark GammaTable: cold build (all FEM solves) vs warm build (disk-cache hit).

Usage::

    python validation/benchmark_tables.py [--n-re 40] [--re-max 1e3] [--order 3] [--workers 2]
                                          [--method direct|reduced|both] [--synthetic]

Builds a table for a 0.9 um x 93 nm rectangle, wall gap 10 um, floor gaps 2 and 10 um, on a
log grid of ``--n-re`` Reynolds numbers in [``--re-min``, ``--re-max``] (default [1e-3, 1e3];
the paper's air table is ``--n-re 41 --re-max 1e2``), twice, in a fresh temporary cache
directory: the first build solves (cold), the second loads the cache (warm).

``--method`` selects how the FEM table is solved: ``direct`` (one factorisation per Re, the Re
split into chunks over the workers, ``model_factory=hydrofem.fem.FEMModel``), ``reduced`` (the
default build: one reduced model of Gamma(Re) per floor gap,
``model_factory=hydrofem.fem.ReducedTableFEMModel``) or
``both``: two cold builds, each in its own fresh cache, with their time ratio and the largest
difference between the two tables. A third, warm, build runs in a fresh interpreter to
include the import cost. Then the interpolated table is compared with direct solves at a few
off-grid Re. Uses the real ``hydrofem.fem.FEMModel`` when importable and working, else (or
with ``--synthetic``) a synthetic bounded-box model.

Targets: cold < 60 s, warm < 1 s; reduced cold build <= 1/3 of the direct one, the two tables
within 1e-7 (relative, Gamma' and Gamma'' separately).
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from _common import fem_available, script_parser

from hydrofem.fem import FEMModel, ReducedTableFEMModel
from hydrofem.tables import GammaTable, reynolds_grid

WIDTH, THICKNESS, WALL = 0.9e-6, 93e-9, 10e-6
FLOOR_GAPS = (2e-6, 10e-6)


@dataclass(frozen=True)
class SyntheticSection:
    """Stand-in for hydrofem.fem.Rectangle."""

    width: float
    thickness: float


class SyntheticBoxModel:
    """Shear-wave (Couette) response of floor and walls: bounded-box asymptotics, ~1 ms/solve."""

    def __init__(self, section, box, **_):
        self.h1 = 2 * box.floor_gap / section.width
        self.h2 = 2 * box.wall_gap / section.width

    def gamma(self, reynolds):
        q2 = -1j * np.atleast_1d(np.asarray(reynolds, dtype=float))
        q = np.sqrt(q2)
        out = 1.0 + 0.8 / (q2 + 3.0)
        for h in (self.h1, self.h2):
            e = np.exp(-2 * q * h)
            out = out + (1 + e) / (1 - e) / q
        return out


def build(section, reynolds, workers, factory, disc):
    return GammaTable.build(section, WALL, FLOOR_GAPS, reynolds, workers=workers, cache=True,
                            progress=False, model_factory=factory, **disc)


def warm_in_fresh_process(args) -> float:
    """Wall time of a fresh interpreter that imports hydrofem and loads the table from cache."""
    cmd = [sys.executable, __file__, "--warm-only", *args]
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, env=os.environ)
    return time.perf_counter() - t0


def setup(argv):
    p = script_parser(__doc__, quick=False)
    p.add_argument("--n-re", type=int, default=40)
    p.add_argument("--re-min", type=float, default=1e-3)
    p.add_argument("--re-max", type=float, default=1e3)
    p.add_argument("--method", choices=("direct", "reduced", "both"), default="direct",
                   help="FEM table solves: direct (default), reduced model, or both compared")
    p.add_argument("--order", type=int, default=4, help="FEM velocity order (default 4)")
    p.add_argument("--workers", type=int, default=None)
    p.add_argument("--synthetic", action="store_true", help="skip FEM, use the synthetic model")
    p.add_argument("--reference-every", type=int, default=8,
                   help="--method both: accurate reference (uncondensed umfpack, 2 refinement "
                        "steps) at every N-th Re of the grid, both gaps (default 8; 0: none)")
    p.add_argument("--warm-only", action="store_true", help=argparse.SUPPRESS)
    args = p.parse_args(argv)
    reynolds = reynolds_grid(args.re_min, args.re_max, args.n_re, "log")
    if args.synthetic:
        use_fem, why = False, "--synthetic given"
    elif args.warm_only:
        use_fem, why = True, "warm run"
    else:
        from hydrofem.fem import Box, Rectangle

        use_fem, why = fem_available(Rectangle(WIDTH, THICKNESS), Box(WALL, FLOOR_GAPS[0]),
                                     order=2)
    if use_fem:
        from hydrofem.fem import Rectangle

        factory = ReducedTableFEMModel if args.method == "reduced" else FEMModel
        section, disc = Rectangle(WIDTH, THICKNESS), {"order": args.order}
    else:
        section, factory, disc = SyntheticSection(WIDTH, THICKNESS), SyntheticBoxModel, {}
    return args, reynolds, use_fem, why, section, factory, disc


def _componentwise(a, b) -> float:
    """max over the table of max(|d Gamma'| / |Gamma'|, |d Gamma''| / |Gamma''|)."""
    d = a - b
    return float(np.max(np.maximum(np.abs(d.real) / np.abs(b.real),
                                   np.abs(d.imag) / np.abs(b.imag))))


def compare_methods(section, reynolds, workers, disc, reference_every=0) -> int:
    """Cold direct and reduced builds, each in a fresh cache: times, ratio, difference."""
    times, tables = {}, {}
    for method, factory in (("direct", FEMModel), ("reduced", ReducedTableFEMModel)):
        with tempfile.TemporaryDirectory(prefix="hydrofem-bench-") as d:
            os.environ["HYDROFEM_CACHE_DIR"] = d
            t0 = time.perf_counter()
            tables[method] = build(section, reynolds, workers, factory, disc)
            times[method] = time.perf_counter() - t0
    n = tables["direct"].values.size
    print(f"discretisation {disc}; {os.cpu_count()} cores, workers={workers}")
    print(f"grid: {len(FLOOR_GAPS)} floor gaps x {reynolds.size} Re in "
          f"[{reynolds.min():.3g}, {reynolds.max():.3g}] = {n} values")
    for method, t in times.items():
        print(f"cold build, {method:<8}{t:>10.2f} s")
    ratio = times["reduced"] / times["direct"]
    diff = _componentwise(tables["reduced"].values, tables["direct"].values)
    print(f"reduced / direct time: {ratio:.3f} (target <= 1/3)")
    print(f"max relative difference reduced vs default direct (Gamma', Gamma'' separately): "
          f"{diff:.2e}")
    if reference_every > 0:
        accurate_reference(section, reynolds, tables, disc, reference_every)
    return 0


def accurate_reference(section, reynolds, tables, disc, every: int):
    """Both tables against the accurate discrete Gamma at every ``every``-th Re.

    The default direct 2D solve (condensed pinned LDL^T, one correction) carries errors up to
    ~2e-5 on this section, so the reduced table's 1e-7 target is checked against uncondensed
    umfpack with 2 steps of iterative refinement (residual at round-off).
    """
    from hydrofem.fem import Box
    from hydrofem.fem.stokes import StokesSolver

    pick = np.arange(0, reynolds.size, every)
    print(f"reference: uncondensed umfpack + 2 refinement steps at {pick.size} Re per gap")
    errs = {"reduced": [], "direct": []}
    for gi, g in enumerate(FLOOR_GAPS):
        model = FEMModel(section, Box(WALL, g), **disc)
        solver = StokesSolver(model.mesh, model.half_width, order=disc["order"],
                              condense=False, inverse="umfpack", refinement=2)
        ref = solver.gamma(reynolds[pick])
        for method in errs:
            errs[method].append(_componentwise(tables[method].values[gi, pick], ref))
    for method, e in errs.items():
        print(f"max relative difference {method} vs reference: {max(e):.2e}"
              + (" (target <= 1e-7)" if method == "reduced" else ""))


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    args, reynolds, use_fem, why, section, factory, disc = setup(argv)
    if args.warm_only:
        build(section, reynolds, 1, factory, disc)
        return 0
    if args.method == "both":
        if not use_fem:
            raise SystemExit(f"--method both needs the FEM model ({why})")
        return compare_methods(section, reynolds, args.workers, disc, args.reference_every)
    model_name = f"FEMModel ({args.method})" if use_fem else f"synthetic ({why})"
    workers = args.workers or os.cpu_count()
    with tempfile.TemporaryDirectory(prefix="hydrofem-bench-") as d:
        os.environ["HYDROFEM_CACHE_DIR"] = d
        t0 = time.perf_counter()
        cold = build(section, reynolds, args.workers, factory, disc)
        t_cold = time.perf_counter() - t0
        t0 = time.perf_counter()
        warm = build(section, reynolds, args.workers, factory, disc)
        t_warm = time.perf_counter() - t0
        extra = [a for a in argv if a != "--synthetic"] + ([] if use_fem else ["--synthetic"])
        t_fresh = warm_in_fresh_process(extra)
        files = sorted(p.name for p in Path(d).iterdir())
    assert np.array_equal(cold.values, warm.values)
    n = cold.values.size

    print(f"model: {model_name}; discretisation {disc}; {os.cpu_count()} cores, "
          f"workers={workers}")
    print(f"grid: {len(FLOOR_GAPS)} floor gaps x {reynolds.size} Re = {n} solves")
    print()
    print(f"{'build':<38}{'time [s]':>10}{'target':>10}")
    print(f"{'cold (solve + write cache)':<38}{t_cold:>10.2f}{'< 60':>10}"
          f"   ({t_cold / n * workers:.3f} s per solve per worker)")
    print(f"{'warm (cache hit, same process)':<38}{t_warm:>10.3f}{'< 1':>10}")
    print(f"{'warm (fresh interpreter, incl. imports)':<38}{t_fresh:>10.3f}")
    print()
    print("cache files:")
    for f in files:
        print(f"  {f}")

    # accuracy of the interpolant against direct solves at off-grid Re
    x = np.log(reynolds)
    probe = np.exp(0.5 * (x[1:] + x[:-1]))[:: max(1, reynolds.size // 5)]
    print()
    print(f"{'floor gap':>10} {'Re':>10} {'rel err Gamma_re':>17} {'rel err Gamma_im':>17}")
    for g in FLOOR_GAPS:
        if use_fem:
            from hydrofem.fem import Box

            direct = FEMModel(section, Box(WALL, g), **disc).gamma(probe)
        else:
            from types import SimpleNamespace

            direct = SyntheticBoxModel(section, SimpleNamespace(wall_gap=WALL, floor_gap=g)
                                       ).gamma(probe)
        table = cold.gamma(probe, g)
        for r, a, b in zip(probe, table, direct, strict=True):
            print(f"{g:>10.3g} {r:>10.3g} {abs(a.real / b.real - 1):>17.2e} "
                  f"{abs(a.imag / b.imag - 1):>17.2e}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
