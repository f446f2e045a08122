"""DOFs, seconds per Gamma(Re) solve and accuracy of the cross-section FEM, per element order.

Each case also times the 2.5D solve (axial flow, kappa = k b = 0.5: three velocity components)
beside the 2D one (kappa = 0), on the same mesh, in the same run.

Case: the paper's section (b = 0.9 um, h/b = 0.103) in a box with wall and floor gaps of 10 um.
The reference is a P5 solve on a mesh twice as fine at the section (eq. N3 force).

Run:  python validation/benchmark_fem.py   [--quick]   (or HYDROFEM_QUICK=1)
"""

from __future__ import annotations

import time

import numpy as np
from _common import is_quick, script_parser

from hydrofem.fem import Box, FEMModel, Rectangle

B = 0.9e-6
SECTION = Rectangle(B, 0.103 * B)
BOX = Box(10e-6, 10e-6)
REYNOLDS = np.array([1.0, 10.0, 100.0, 1000.0])

CASES = [
    ("P2 (umfpack fallback)", dict(order=2, stokes_layer_resolution=1.0, section_h=0.05)),
    ("P3", dict(order=3, stokes_layer_resolution=1.0, section_h=0.05)),
    ("P3 uncondensed", dict(order=3, stokes_layer_resolution=1.0, section_h=0.05,
                            condense=False)),
    ("P4 (default)", dict()),
    ("P4 fine", dict(stokes_layer_resolution=1.5, section_h=0.05)),
    ("P5", dict(order=5)),
]
REFERENCE = dict(order=5, stokes_layer_resolution=1.5, section_h=0.05)


def time_model(kw, reynolds):
    """Return (model, Gamma, setup seconds, mean seconds per Re after the first)."""
    model = FEMModel(SECTION, BOX, **kw)
    t0 = time.perf_counter()
    _ = model.solver  # mesh + assembly
    first = model.gamma(reynolds[:1])
    t1 = time.perf_counter()
    rest = model.gamma(reynolds[1:])
    t2 = time.perf_counter()
    return model, np.concatenate([first, rest]), t1 - t0, (t2 - t1) / max(len(reynolds) - 1, 1)


AXIAL_KAPPA = 0.5


def time_axial(model, reynolds):
    """(2.5D ndof, setup seconds of the 2.5D operator, mean seconds per 2.5D solve after the
    first) at kappa = :data:`AXIAL_KAPPA`."""
    t0 = time.perf_counter()
    ndof, _ = model.solver.ndof_axial()  # builds the 2.5D operator
    model.gamma(reynolds[:1], AXIAL_KAPPA)
    t1 = time.perf_counter()
    model.gamma(reynolds[1:], AXIAL_KAPPA)
    t2 = time.perf_counter()
    return ndof, t1 - t0, (t2 - t1) / max(len(reynolds) - 1, 1)


def main(argv=None):
    quick = is_quick(script_parser(__doc__).parse_args(argv))
    cases = CASES[1:4] if quick else CASES
    _, ref, _, _ = time_model(REFERENCE, REYNOLDS)
    print(f"reference {REFERENCE}: Gamma = {np.array2string(ref, precision=6)}")
    print(f"{'case':24s} {'ndof':>7s} {'factorised':>10s} {'setup s':>8s} {'s/solve':>8s} "
          f"{'2.5D ndof':>9s} {'2.5D s/solve':>12s} {'ratio':>6s}  "
          + "  ".join(f"err@Re={r:g}" for r in REYNOLDS))
    for name, kw in cases:
        model, g, setup, per = time_model(kw, REYNOLDS)
        ndof3, _, per3 = time_axial(model, REYNOLDS)
        err = np.abs(g / ref - 1)
        s = model.solver
        print(f"{name:24s} {s.ndof:7d} {s.nfree:10d} {setup:8.2f} {per:8.3f} {ndof3:9d} "
              f"{per3:12.3f} {per3 / per:6.2f}  "
              + "  ".join(f"{e:10.1e}" for e in err) + f"   [{s.inverse}]")


if __name__ == "__main__":
    main()
