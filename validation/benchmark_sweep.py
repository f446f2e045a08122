"""Benchmark floor-gap sweeps: 1 core vs 2 local processes vs a dask LocalCluster(1 -> 2).

Usage::

    python validation/benchmark_sweep.py [--gaps 20] [--n-re 12] [--order 3]
                                                      [--synthetic] [--cost 0.15]

Sweeps the built-in ``paper-air`` case (beam of the paper in air, wall gap 10 um, x0 = 0.5 and
0.25, 11 modes) over ``--gaps`` log-spaced floor gaps from 1 um to 20 um, three times:

1. ``Execution(workers=1)``   - in-process, no pool (the serial reference);
2. ``Execution(workers=2)``   - ``ProcessPoolExecutor`` with 2 spawned processes;
3. ``Execution(dask_local=2)`` - a fresh ``dask.distributed.LocalCluster`` of 2 single-threaded
   worker processes (its start-up is included in the time).

Each gap is one task: a Gamma table of ``--n-re`` Reynolds numbers on the Re range of the case
(real FEM, coarse-ish P3 mesh, unless ``--synthetic`` or the FEM is unusable; then the
synthetic squeeze-film model with ``--cost`` s of busy CPU per Reynolds number), then the
spectrum and peaks at both positions. The disk cache is off, so every run computes everything.
Prints wall times, the summed wall and CPU time of the tasks, CPU/wall (the number of cores
the run actually got: on a shared machine other jobs take their share, so check it and the
load average before reading a speed-up), speed-ups against the serial run, and how far the
results differ between backends (bit-identical with the synthetic model; the FEM itself
reproduces only to ~1e-14 between fresh processes). Target: near-linear speed-up (-> 2) on
2 idle cores.
"""

from __future__ import annotations

import os
import sys
import time

# One OpenMP/BLAS thread in every process, set before numpy/NGSolve load, so that the serial
# reference is single-threaded like the workers (hydrofem.utils.parallel.WORKER_ENVIRONMENT, dask's
# nanny) and 1 -> 2 workers measures process parallelism only.
for _name in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_name, "1")

import numpy as np  # noqa: E402
from _common import fem_available, script_parser  # noqa: E402  (puts the repo on sys.path)

from hydrofem import Execution, sweep_floor_gaps  # noqa: E402
from hydrofem.study.case import load_case  # noqa: E402
from hydrofem.testing import SyntheticSqueezeFilmFactory  # noqa: E402

COARSE_FEM = dict(order=4, max_reynolds=100.0, section_h=0.1, stokes_layer_resolution=2.0)


def parse(argv):
    p = script_parser(__doc__, quick=False)
    p.add_argument("--gaps", type=int, default=20, help="number of floor gaps (default 20)")
    p.add_argument("--n-re", type=int, default=12, help="Re points per table (default 12)")
    p.add_argument("--order", type=int, default=COARSE_FEM["order"], help="FEM order")
    p.add_argument("--synthetic", action="store_true", help="synthetic model instead of FEM")
    p.add_argument("--cost", type=float, default=0.15,
                   help="synthetic: busy CPU seconds per Reynolds number (default 0.15)")
    return p.parse_args(argv)


def run(label, case, gaps, common, pin=False, **backend):
    """One sweep; prints wall time, summed task wall and CPU time and the CPU parallelism.

    ``pin=True`` restricts this process (and the worker processes it starts) to one core with
    ``os.sched_setaffinity``: NGSolve's sparse factorisation uses a second core part of the
    time even with one OpenMP/BLAS thread (measured: 12 solves take 2.4 s unpinned, 3.9 s on
    one core), so "1 worker" unpinned is not a one-core reference.
    """
    cores = os.sched_getaffinity(0)
    if pin:
        os.sched_setaffinity(0, {min(cores)})
    try:
        t0 = time.perf_counter()
        ds = sweep_floor_gaps(case, gaps, execution=Execution(progress=False, **backend),
                              cache=False, **common)
        wall = time.perf_counter() - t0
    finally:
        os.sched_setaffinity(0, cores)
    task_wall = float(np.nansum(ds.attrs["task_seconds"]))
    task_cpu = float(np.nansum(ds.attrs["task_cpu_seconds"]))
    print(f"  {label:<36} wall {wall:7.2f} s | tasks: wall sum {task_wall:7.2f} s, CPU sum "
          f"{task_cpu:7.2f} s, CPU/wall {task_cpu / wall:4.2f} | failures "
          f"{ds.attrs['n_failures']} | load {os.getloadavg()[0]:.1f}", flush=True)
    return ds, wall


def max_relative_difference(a, b) -> float:
    """Largest |a - b| / |a| over the float peak variables (NaN-aware)."""
    worst = 0.0
    for name in ("peak_frequency", "peak_psd", "quality_factor"):
        x, y = a[name].values, b[name].values
        ok = np.isfinite(x) & (x != 0)
        worst = max(worst, float(np.max(np.abs(x[ok] - y[ok]) / np.abs(x[ok]), initial=0.0)))
    return worst


def main(argv=None) -> int:
    args = parse(argv)
    case = load_case("paper-air")
    gaps = np.geomspace(1e-6, 20e-6, args.gaps)  # m, log-spaced
    reynolds = {"re_min": case.table["re_min"], "re_max": case.table["re_max"],
                "n": args.n_re, "kind": "chebyshev"}
    if args.synthetic:
        use_fem, why = False, "--synthetic given"
    else:
        from hydrofem.fem import Box, Rectangle

        use_fem, why = fem_available(Rectangle(case.beam.width, case.beam.thickness),
                                     Box(case.wall_gap, 2e-6), **COARSE_FEM)
    if use_fem:
        disc = {**COARSE_FEM, "order": args.order}
        common = dict(reynolds=reynolds, discretisation=disc, model_factory=None)
        model = f"real FEM ({why}), discretisation {disc}"
    else:
        common = dict(reynolds=reynolds, model_factory=SyntheticSqueezeFilmFactory(args.cost))
        model = (f"SYNTHETIC squeeze-film model with {args.cost} s busy CPU per Re "
                 f"(FEM not used: {why})")
    print(f"floor-gap sweep benchmark: case {case.name}, {gaps.size} gaps "
          f"{gaps[0]:.3g}..{gaps[-1]:.3g} m (log), x0 = {list(case.x0)}, {case.n_modes} modes,"
          f"\n  {args.n_re} Re points per gap ({reynolds['re_min']:g}..{reynolds['re_max']:g}), "
          f"{model}; cache off")

    print(f"  load average before: {os.getloadavg()[0]:.2f} (2 cores; other jobs compete)")
    serial, t1 = run("1 worker (in-process, 1 core)", case, gaps, common, pin=True, workers=1)
    _, t1u = run("1 worker (in-process, 2 cores free)", case, gaps, common, workers=1)
    procs, t2 = run("2 workers (ProcessPoolExecutor)", case, gaps, common, workers=2)
    try:
        _, t3a = run("dask LocalCluster(1) incl. start-up", case, gaps, common, pin=True,
                     dask_local=1)
        dask, t3 = run("dask LocalCluster(2) incl. start-up", case, gaps, common,
                       dask_local=2)
    except ImportError as exc:
        dask, t3, t3a = None, float("nan"), float("nan")
        print(f"  dask LocalCluster skipped: {exc}")

    print(f"  load average after: {os.getloadavg()[0]:.2f}")
    print("\nspeed-up from 1 to 2 cores (ideal 2.00):")
    print(f"  2 local processes vs 1 worker on 1 core      {t1 / t2:5.2f}x")
    if dask is not None:
        print(f"  LocalCluster(2) vs LocalCluster(1) on 1 core  {t3a / t3:5.2f}x")
    print(f"  (1 worker with both cores free: {t1u:.1f} s, i.e. {t1 / t1u:.2f}x from the "
          f"factorisation's own use of the second core)")
    others = [("2 local processes", procs)] + ([("LocalCluster(2)", dask)] if dask else [])
    diffs = {label: max_relative_difference(serial, ds) for label, ds in others}
    for label, ds in others:
        same = serial.drop_attrs().identical(ds.drop_attrs())
        print(f"{label} vs 1 worker: bit-identical {same}, max relative difference "
              f"{diffs[label]:.1e}")
    mode1 = serial.sel(x0=0.25, mode=1)
    print(f"mode 1 at x0 = 0.25: Q from {float(mode1.quality_factor[0]):.3g} "
          f"(l_f = {gaps[0] * 1e6:.3g} um) to {float(mode1.quality_factor[-1]):.3g} "
          f"(l_f = {gaps[-1] * 1e6:.3g} um); unbounded {float(mode1.unbounded_quality_factor):.3g}")
    return 0 if max(diffs.values()) < 1e-9 else 1


if __name__ == "__main__":
    sys.exit(main())
