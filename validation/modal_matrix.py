"""Axial flow in modal form for the paper's beam: J convergence, couplings, diagonal vs full.

Model: van Eysden & Sader's blade with axial flow (hydrofem.hydrodynamics.VanEysdenSader,
unbounded fluid), expanded in the axial harmonics sin(j pi x) of the closed domain
(hydrofem.physics.modal, eqs. M1-M6). The paper's frequencies map into the table: f = 0.1 ... 60
MHz is
Sader Re = 0.0087 ... 5.2 in air and 0.13 ... 80 in water (table: 2.5e-5 ... 2.5e3), and
kappa_J = J pi b / L <= 20 for J <= 282.

1. J convergence: max over the peaks of |G_W(J) - G_W(282)| / G_W(282), with the Parseval
   deficit max_n |1 - sum_j c_nj^2 / 2| beside it.
2. Couplings |Gamma_nm| / sqrt(|Gamma_nn Gamma_mm|) at the peak frequencies.
3. Diagonal approximations vs the full matrix (peak frequencies and heights).
4. 2D (the table's kappa = 0 column, i.e. Sader's blade) vs axial flow (full matrix), air,
   x0 = 1/4, beside the paper's (3D simulation - theory) / theory at l_f = 10 um.

Run:  python validation/modal_matrix.py [--quick]   (quick: air only, fewer J; ~30 s)
"""

from __future__ import annotations

import time

import numpy as np
from _common import is_quick, script_parser

from hydrofem import AIR, WATER, noise_spectrum
from hydrofem.hydrodynamics import VanEysdenSader
from hydrofem.physics.modal import compare_diagonal, coupled_spectrum, harmonics_convergence
from hydrofem.report.paper import AIR_QUARTER_PEAK_MHZ, AIR_QUARTER_PEAK_PSD_NM2_PER_GHZ
from hydrofem.report.paper import PAPER_BEAM as BEAM

MODEL = VanEysdenSader()
J_MAX = 282  # kappa_282 = 19.94 <= 20, the table's edge


def convergence(fluids, positions, candidates):
    print(f"\n## 1. J convergence (full matrix, peaks of J = {J_MAX} as reference)\n")
    print("| fluid | x0 | J | max rel. change of G_W at the peaks | Parseval deficit |")
    print("| --- | --- | --- | --- | --- |")
    chosen = {}
    for fluid in fluids:
        for x0 in positions:
            j, rows = harmonics_convergence(BEAM, fluid, MODEL, x0, candidates + [J_MAX])
            chosen[(fluid.name, x0)] = j
            for jj, change, deficit in rows:
                print(f"| {fluid.name} | {x0} | {jj} | {change:.2e} | {deficit:.2e} |")
    print("\nsmallest J with change < 1e-6:", chosen)
    return chosen


def couplings(fluid, x0):
    out = compare_diagonal(BEAM, fluid, MODEL, x0)
    c = out["coupling"].copy()
    np.fill_diagonal(c, 0.0)
    print(f"\n## 2-3. {fluid.name}, x0 = {x0}\n")
    print("| n | strongest coupling m: |G_nm|/sqrt(|G_nn G_mm|) | f_p full (MHz) | "
          "uncoupled df/f | uncoupled dG/G | diagonal (beta_n) df/f | diagonal (beta_n) dG/G | "
          "diagonal (n pi) df/f | diagonal (n pi) dG/G |")
    print("| --- " * 9 + "|")
    for n in range(c.shape[0]):
        if out["peaks"]["full"][n].is_node:
            continue
        m = int(np.argmax(c[n]))
        p = out["peaks"]["full"][n]
        kinds = ("uncoupled", "diagonal", "diagonal-harmonic")
        cells = [f"{out[key][kind][n]:+.2e}" for kind in kinds
                 for key in ("frequency_shift", "psd_ratio")]
        print(f"| {n + 1} | {m + 1}: {c[n, m]:.4f} | {p.frequency / 1e6:.4f} | "
              + " | ".join(cells) + " |")
    return out


def paper_comparison():
    f = np.geomspace(1e5, 6e7, 2000)
    two_d = noise_spectrum(BEAM, AIR, MODEL, 0.25, f).peaks()  # gamma(Re): kappa = 0 column
    axial = coupled_spectrum(BEAM, AIR, MODEL, 0.25, f).peaks()
    ft, fs = AIR_QUARTER_PEAK_MHZ["theory_10um"], AIR_QUARTER_PEAK_MHZ["simulation_10um"]
    gt, gs = (AIR_QUARTER_PEAK_PSD_NM2_PER_GHZ[k] for k in ("theory_10um", "simulation_10um"))
    print("\n## 4. Air, x0 = 1/4: axial flow (unbounded, full matrix) vs 2D, and the paper\n")
    print("| n | df/f axial vs 2D (%) | paper sim vs theory df/f (%) | dG/G axial vs 2D (%) | "
          "paper sim vs theory dG/G (%) | share of the paper's dG explained |")
    print("| --- | --- | --- | --- | --- | --- |")
    for n, (a, b) in enumerate(zip(axial, two_d, strict=True)):
        df, dg = 100 * (a.frequency / b.frequency - 1), 100 * (a.psd / b.psd - 1)
        pf, pg = 100 * (fs[n] / ft[n] - 1), 100 * (gs[n] / gt[n] - 1)
        share = f"{dg / pg:+.2f}" if abs(pg) >= 1.0 else "n/a (paper < 1 %)"
        print(f"| {n + 1} | {df:+.3f} | {pf:+.3f} | {dg:+.2f} | {pg:+.2f} | {share} |")


def main():
    args = script_parser(__doc__).parse_args()
    quick = is_quick(args)
    t0 = time.perf_counter()
    fluids = [AIR] if quick else [AIR, WATER]
    candidates = [16, 32, 64, 128] if quick else [11, 16, 24, 32, 48, 64, 96, 128, 192, 256]
    convergence(fluids, [0.25] if quick else [0.25, 0.5], candidates)
    for fluid in fluids:
        for x0 in (0.25, 0.5):
            couplings(fluid, x0)
    paper_comparison()
    print(f"\n(total {time.perf_counter() - t0:.1f} s)")


if __name__ == "__main__":
    main()
