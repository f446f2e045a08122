"""2.5D FEM of a thin plate in a large box vs van Eysden & Sader's (2007) table Gamma(Re, kappa).

The plate: h/b = 0.005, walls and floor 20 b away (default FEM discretisation, P4). The table
(hydrofem.hydrodynamics.VanEysdenSader; its Re_ves = rho omega b^2/mu = 4 x Sader's Re) is for
the zero-thickness blade in unbounded fluid, so ~0.2 % is the size of the thickness effect
(validation/fem_convergence.py section 2c: linear in h/b, 0.4 % at h/b = 0.01 for kappa = 0).

1. The issue's points, Sader Re = 1 and 10, kappa = 0.5 and 1 (table interpolated).
2. Table nodes themselves (no interpolation), log10 Re_ves = 0.5 ... 2.5, kappa = 0.25 ... 2
   (full mode), including the suspicious entry Gamma''(log10 Re_ves = 2.5, kappa = 0.25) =
   1.32283 of the source (corrected to 0.32283 in the model; the FEM decides).

Run:  python validation/van_eysden_sader.py [--quick]   (or HYDROFEM_QUICK=1); ~1 min quick.
"""

from __future__ import annotations

import time

import numpy as np
from _common import is_quick, script_parser

from hydrofem.fem import Box, FEMModel, Rectangle
from hydrofem.hydrodynamics import VanEysdenSader
from hydrofem.hydrodynamics.ves import load_table

B = 1e-3  # m; Gamma depends only on Re, kappa and the shape ratios
THICKNESS = 0.005
GAP = 20.0


def plate_model(**discretisation) -> FEMModel:
    """The h/b = 0.005 plate with walls and floor 20 b away."""
    return FEMModel(Rectangle(B, THICKNESS * B), Box(GAP * B, GAP * B), **discretisation)


def compare_issue_points(model):
    """(Re, kappa, Gamma_FEM, Gamma_table) at Sader Re 1, 10 and kappa 0.5, 1."""
    re = np.array([[1.0], [10.0]])
    kappa = np.array([0.5, 1.0])
    return re, kappa, model.gamma(re, kappa), VanEysdenSader().gamma(re, kappa)


def main(argv=None):
    quick = is_quick(script_parser(__doc__).parse_args(argv))
    model = plate_model()
    t0 = time.perf_counter()
    re, kappa, fem, table = compare_issue_points(model)
    print(f"plate h/b = {THICKNESS}, walls/floor {GAP:g} b, default discretisation "
          f"(2.5D ndof {model.solver.ndof_axial()[0]})")
    print("== 1. Sader Re 1, 10; kappa 0.5, 1 (table interpolated) ==")
    print(f"{'Re':>6s} {'kappa':>6s} {'Gamma_FEM':>24s} {'Gamma_VES':>24s} {'|rel|':>9s} "
          f"{'Re part':>9s} {'Im part':>9s}")
    for i in range(2):
        for j in range(2):
            f, t = fem[i, j], table[i, j]
            print(f"{re[i, 0]:6g} {kappa[j]:6g} {f:24.6f} {t:24.6f} {abs(f / t - 1):9.2e} "
                  f"{f.real / t.real - 1:9.2e} {f.imag / t.imag - 1:9.2e}")
    lre, kap, raw = load_table(corrected=False)
    rows = (2.5,) if quick else (0.5, 1.0, 1.5, 2.0, 2.5)
    cols = (0.25,) if quick else (0.25, 0.5, 1.0, 2.0)
    print("== 2. table nodes (no interpolation): FEM / table - 1, real; imaginary ==")
    print(f"{'log10 Re_ves':>12s} {'kappa':>6s} {'Gamma_FEM':>24s} {'table (source)':>24s} "
          f"{'Re part':>9s} {'Im part':>9s}")
    for x in rows:
        for k in cols:
            t = raw[int(np.flatnonzero(lre == x)[0]), int(np.flatnonzero(kap == k)[0])]
            f = model.gamma(10**x / 4, k)
            print(f"{x:12g} {k:6g} {f:24.6f} {t:24.6f} {f.real / t.real - 1:9.2e} "
                  f"{f.imag / t.imag - 1:9.2e}")
    corrected = VanEysdenSader().gamma(10**2.5 / 4, 0.25)
    print(f"suspicious entry (2.5, 0.25): source Gamma'' = {raw[13, 2].imag}, corrected "
          f"{corrected.imag:.5f}, FEM {model.gamma(10**2.5 / 4, 0.25).imag:.5f}")
    print(f"{time.perf_counter() - t0:.0f} s")


if __name__ == "__main__":
    main()
