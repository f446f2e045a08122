"""Benchmark the axial Gamma table of one floor gap: one reduced model per kappa vs one joint model.

Usage::

    python validation/benchmark_axial_reduced.py [--quick] [--gaps 2e-6 10e-6] [--checks 8]

The paper's air box (0.9 um x 93 nm rectangle, wall gap 10 um), Re 1e-3 ... 1e2 x 41, the
kappa > 0 nodes of ``hydrofem.tables.grid.axial_wavenumber_grid`` for the paper's beam with
J = 128 harmonics, default discretisation (P4). For the first floor gap both ways of reducing
the kappa > 0 rows of :meth:`hydrofem.fem.FEMModel.gamma_table`, side by side in one run:

- per kappa: one :class:`hydrofem.fem.reduced.ReducedModel` per kappa node;
- joint: one :class:`hydrofem.fem.reduced_joint.JointReducedModel` (field-split basis with
  supremizers) for all of them;

each with its wall time (both with one BLAS thread; the joint one without the time of its
per-snapshot condition numbers, which only monitor it), number of factorisations and the
largest relative error (Gamma' and Gamma'' separately) against direct 2.5D solves (the
solver's LDL^T with 2 refinement steps, residual ~1e-14) at ``--checks`` table points that
are snapshots of neither model. Further floor gaps: the joint model only, with the same
check. The joint model's stability history (reduced inf-sup constant, eq. J1, and the
condition number of the reduced matrix) is printed as it grew. Accuracy contract:
AXIAL_TABLE_TOL = 1e-6 (hydrofem.tables.axial).

``--quick`` (CI): a coarse P3 mesh, Re 1e-1 ... 1e2 x 10, 7 kappa nodes, 3 checks.
"""

from __future__ import annotations

import math
import time

import numpy as np
from _common import is_quick, script_parser

from hydrofem.fem import Box, FEMModel, Rectangle
from hydrofem.fem.reduced import ReducedModel
from hydrofem.fem.reduced_joint import JointReducedModel
from hydrofem.report.paper import PAPER_BEAM
from hydrofem.tables import reynolds_grid
from hydrofem.tables.axial import AXIAL_TABLE_TOL
from hydrofem.tables.grid import axial_wavenumber_grid

WALL = 10e-6
QUICK_FEM = dict(order=3, max_reynolds=100.0, section_h=0.2, stokes_layer_resolution=2.0)


def componentwise(a, b) -> np.ndarray:
    """max(|d Gamma'| / |Gamma'|, |d Gamma''| / |Gamma''|), elementwise."""
    d = a - b
    return np.maximum(np.abs(d.real) / np.abs(b.real), np.abs(d.imag) / np.abs(b.imag))


def check_points(re, kappas, snapshots, n, seed=0):
    """n table points (kappa, Re) that are snapshots of no model, spread over the grid."""
    taken = {(float(r), float(k)) for r, k in snapshots}
    pool = [(i, j) for i in range(kappas.size) for j in range(re.size)
            if (float(re[j]), float(kappas[i])) not in taken]
    rng = np.random.default_rng(seed)
    return [pool[int(t)] for t in rng.choice(len(pool), size=min(n, len(pool)), replace=False)]


def direct_errors(model, re, kappas, table, points):
    """Largest componentwise error of ``table`` at ``points`` against direct solves."""
    errs = [componentwise(np.array([table[i, j]]), np.atleast_1d(
        model.gamma(np.array([re[j]]), axial_wavenumber=kappas[i])))[0] for i, j in points]
    return max(errs)


def per_kappa(model, re, kappas):
    from threadpoolctl import threadpool_limits

    t0 = time.perf_counter()
    with threadpool_limits(limits=1, user_api="blas"):  # as the joint model (fair comparison)
        models = [ReducedModel(model.solver, re, [k], tol=AXIAL_TABLE_TOL) for k in kappas]
        table = np.array([m.gamma(re, k) for m, k in zip(models, kappas, strict=True)])
    seconds = time.perf_counter() - t0
    snaps = [s for m in models for s in m.snapshots]
    return table, seconds, snaps


def joint(model, re, kappas, monitor=True):
    t0 = time.perf_counter()
    jm = JointReducedModel(model.solver, re, kappas, tol=AXIAL_TABLE_TOL, monitor=monitor)
    table = jm.gamma_grid(re, kappas)
    return table, time.perf_counter() - t0 - jm.monitor_seconds, jm


def main():
    parser = script_parser(__doc__)
    parser.add_argument("--gaps", type=float, nargs="+", default=[2e-6, 10e-6],
                        help="floor gaps in m (the first one is compared per kappa vs joint)")
    parser.add_argument("--checks", type=int, default=8, help="direct solves per model check")
    parser.add_argument("--no-per-kappa", action="store_true", help="joint model only")
    args = parser.parse_args()
    quick = is_quick(args)
    section = Rectangle(PAPER_BEAM.width, PAPER_BEAM.thickness)
    if quick:
        re, disc, checks = np.geomspace(1e-1, 1e2, 10), QUICK_FEM, 3
        kappas = axial_wavenumber_grid(PAPER_BEAM, 128)[1::3]
    else:
        re, disc, checks = reynolds_grid(1e-3, 1e2, 41), {}, args.checks
        kappas = axial_wavenumber_grid(PAPER_BEAM, 128)[1:]
    print(f"Re {re[0]:.3g}..{re[-1]:.3g} x {re.size}, kappa {kappas[0]:.3g}..{kappas[-1]:.3g} "
          f"x {kappas.size}, tol {AXIAL_TABLE_TOL:g}, {'quick' if quick else 'full'}")
    rows = []
    for n, gap in enumerate(args.gaps):
        model = FEMModel(section, Box(WALL, gap), **disc)
        t0 = time.perf_counter()
        total, free = model.solver.ndof_axial()
        setup = time.perf_counter() - t0
        print(f"\nfloor gap {gap * 1e6:g} um: 2.5D dofs {total} ({free} factorised), mesh and "
              f"assembly {setup:.1f} s")
        jt, js, jm = joint(model, re, kappas)
        print(f"joint: {js:.1f} s (+ {jm.monitor_seconds:.1f} s monitoring), "
              f"{jm.factorisations} factorisations", flush=True)
        snaps = list(jm.snapshots)
        compare = n == 0 and not args.no_per_kappa
        if compare:
            pt, ps, psnaps = per_kappa(model, re, kappas)
            print(f"per kappa: {ps:.1f} s, {len(psnaps)} factorisations", flush=True)
            snaps += psnaps
        points = check_points(re, kappas, snaps, checks, seed=n)
        t0 = time.perf_counter()
        je = direct_errors(model, re, kappas, jt, points)
        direct_s = (time.perf_counter() - t0) / max(len(points), 1)
        rows.append((gap, "joint", js, jm.factorisations, je))
        if compare:
            pe = direct_errors(model, re, kappas, pt, points)
            rows.append((gap, "per kappa", ps, len(psnaps), pe))
            print(f"joint vs per-kappa tables: max difference "
                  f"{componentwise(jt, pt).max():.2e}")
        print(f"direct 2.5D solve {direct_s:.2f} s each ({len(points)} checks); joint basis "
              f"dim V_U, V_p = {jm.sizes}, final check {jm.final_check}")
        print(" snapshots  size  beta_r (eq. J1, min over kappa)  cond(A_r)")
        for k, size, beta, cond in jm.stability:
            print(f" {k:9d} {size:5d}  {beta:30.4e}  {cond:9.3e}")
        assert all(math.isfinite(c) for *_, c in jm.stability)
    print("\n floor gap  method      time [s]  factorisations  max error vs direct")
    for gap, name, sec, nf, err in rows:
        print(f" {gap * 1e6:6.3g} um  {name:10s} {sec:9.1f}  {nf:14d}  {err:.2e}")
    for gap, name, _, _, err in rows:
        assert err <= AXIAL_TABLE_TOL, f"{name} table off by {err:.2e} at floor gap {gap}"


if __name__ == "__main__":
    main()
