"""Accuracy study of the cross-section FEM (hydrofem.fem).

1. Concentric cylinders: FEM (user annulus mesh via FEMModel.from_mesh) vs the exact solution,
   p-convergence (orders 2-5) and h-convergence (P3), Re = 1e-2 ... 1e3.
2. Unbounded limits: circle in a growing box vs Sader's Gamma_c; thin rectangle (h/b = 0.02)
   vs Sader's blade for 0.1 <= Re <= 1e3.
3. Floor proximity: Gamma'' vs the squeeze-film limit 8/(pi Re H^3), H = 2 l_f/b.
4. Finite thickness: Gamma(h/b)/Gamma_blade - 1 for h/b -> 0 and for the paper's h/b = 0.103.
5. Box sensitivity of the paper's case (b = 0.9 um, wall/floor gap 10 um) when doubled.

Run:  python validation/fem_convergence.py [--quick]   (or HYDROFEM_QUICK=1)
Plots are written to validation/output/.
"""

from __future__ import annotations

import argparse
import os
import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from hydrofem.fem import (  # noqa: E402
    Box,
    Circle,
    FEMModel,
    Rectangle,
    box_sensitivity,
    concentric_annulus_mesh,
    concentric_cylinder_gamma,
    squeeze_film_damping,
    unbounded_cylinder_gamma,
)

OUT = pathlib.Path(__file__).parent / "output"
B = 1e-3  # m; Gamma depends only on Re and the shape ratios


def rel(a, b):
    return np.abs(np.asarray(a) / np.asarray(b) - 1)


def row(label, values, fmt="{:10.2e}"):
    print(f"{label:>22s} " + " ".join(fmt.format(v) for v in values))


def study_annulus(quick):
    print("\n== 1. concentric cylinders, R/a = 4: |Gamma_FEM/Gamma_exact - 1| ==")
    ratio = 4.0
    re = np.array([1e-2, 1.0, 1e2, 1e3])
    exact = concentric_cylinder_gamma(re, ratio)
    row("Re", re, "{:10.0e}")
    # Stokes layer 1/sqrt(1e3) a = 0.016 b at both walls: cells 0.03 b (quick) or 0.06 b
    orders, hp = ((2, 3, 4), 0.03) if quick else ((2, 3, 4, 5), 0.06)
    p_err = {}
    for k in orders:
        mesh = concentric_annulus_mesh(B, ratio * B, maxh=hp * B, curve_order=k)
        model = FEMModel.from_mesh(mesh, B, order=k)
        p_err[k] = rel(model.gamma(re), exact)
        row(f"P{k} ndof={model.solver.ndof}", p_err[k])
    print("-- h-convergence, P3 (cells h on both circles) --")
    hs = (0.12, 0.06, 0.03) if quick else (0.24, 0.12, 0.06, 0.03)
    h_err = []
    for h in hs:
        mesh = concentric_annulus_mesh(B, ratio * B, maxh=h * B, curve_order=3)
        h_err.append(rel(FEMModel.from_mesh(mesh, B, order=3).gamma(re), exact))
        row(f"h = {h} b", h_err[-1])
    h_err = np.array(h_err)
    rates = np.log(h_err[:-1] / h_err[1:]) / np.log(np.array(hs[:-1]) / np.array(hs[1:]))[:, None]
    for i in range(len(rates)):
        row(f"rate {hs[i]}->{hs[i + 1]}", rates[i], "{:10.2f}")
    fig, ax = plt.subplots(1, 2, figsize=(9, 3.5))
    for j, r in enumerate(re):
        ax[0].semilogy(orders, [p_err[k][j] for k in orders], "o-", label=f"Re={r:g}")
        ax[1].loglog(hs, h_err[:, j], "o-", label=f"Re={r:g}")
    ax[0].set(xlabel="order k", ylabel="relative error", title=f"p-convergence (h = {hp} b)")
    ax[1].set(xlabel="h / b", title="h-convergence, P3")
    ax[1].loglog(hs, h_err[0, 0] * (np.array(hs) / hs[0]) ** 6, "k--", label="h^6")
    ax[0].legend(fontsize=7)
    ax[1].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(OUT / "fem_annulus_convergence.png", dpi=120)


def study_unbounded(quick):
    from hydrofem.hydrodynamics import SaderBlade

    print("\n== 2a. circle in a box (wall = floor gap G) vs Gamma_c: relative difference ==")
    re = np.array([1.0, 10.0, 100.0])
    gaps = (5, 10, 20) if quick else (5, 10, 20, 40)
    row("Re", re, "{:10.0e}")
    for g in gaps:
        model = FEMModel(Circle(B), Box(g * B, g * B), max_reynolds=re.max())
        row(f"G = {g} b", rel(model.gamma(re), unbounded_cylinder_gamma(re)))
    print("\n== 2b. thin rectangle h/b = 0.02 vs Sader's blade: relative difference ==")
    re = np.array([0.1, 1.0, 10.0, 100.0, 1000.0])
    blade = SaderBlade().gamma(re)
    row("Re", re, "{:10.0e}")
    row("Stokes length/b", 0.5 / np.sqrt(re), "{:10.3f}")
    gaps = (10, 40) if quick else (5, 10, 20, 40)
    curves = {}
    for g in gaps:
        model = FEMModel(Rectangle(B, 0.02 * B), Box(g * B, g * B), max_reynolds=re.max())
        curves[g] = model.gamma(re)
        row(f"G = {g} b", rel(curves[g], blade))
        row("  (G / Stokes length)", g / (0.5 / np.sqrt(re)), "{:10.1f}")
    fig, ax = plt.subplots(figsize=(5, 3.5))
    for g, c in curves.items():
        ax.loglog(re, rel(c, blade), "o-", label=f"gap {g} b")
    ax.axhline(0.01, color="k", ls=":")
    ax.set(xlabel="Re", ylabel="|Gamma/Gamma_blade - 1|", title="h/b = 0.02 vs blade")
    ax.legend()
    fig.tight_layout()
    fig.savefig(OUT / "fem_thin_rectangle_vs_blade.png", dpi=120)


def study_floor(quick):
    print("\n== 3. floor proximity, h/b = 0.02, walls 10 b: Gamma'' / (8/(pi Re H^3)) ==")
    sec = Rectangle(B, 0.02 * B)
    hs = (0.4, 0.2, 0.1) if quick else (0.8, 0.4, 0.2, 0.1, 0.05)
    res = (0.1, 1.0)
    print(f"{'H = 2 l_f / b':>22s} " + " ".join(f"{h:10.3f}" for h in hs))
    ratios = {}
    for re in res:
        ratios[re] = [FEMModel(sec, Box(10 * B, h * B / 2)).gamma(re).imag
                      / squeeze_film_damping(re, h) for h in hs]
        row(f"Re = {re}", ratios[re], "{:10.4f}")
    print("-- large floor gap -> box-only value (Re = 1) --")
    far = FEMModel(sec, Box(10 * B, 10 * B)).gamma(1.0)
    for lf in (1.0, 4.0, 8.0):
        g = FEMModel(sec, Box(10 * B, lf * B)).gamma(1.0)
        print(f"{'l_f = ' + str(lf) + ' b':>22s} Gamma = {complex(g):.5f}  "
              f"rel. diff to l_f = 10 b: {abs(g / far - 1):.2e}")
    fig, ax = plt.subplots(figsize=(5, 3.5))
    for re, r in ratios.items():
        ax.semilogx(hs, r, "o-", label=f"Re = {re}")
    ax.axhline(1.0, color="k", ls=":")
    ax.set(xlabel="H = 2 l_f / b", ylabel="Gamma'' / squeeze-film", title="approach to lubrication")
    ax.legend()
    fig.tight_layout()
    fig.savefig(OUT / "fem_squeeze_film.png", dpi=120)


def study_thickness(quick):
    from hydrofem.hydrodynamics import SaderBlade

    print("\n== 4. thickness effect, walls 20 b: Gamma/Gamma_blade - 1 (real; imag parts) ==")
    re = np.array([1.0, 10.0, 100.0])
    blade = SaderBlade().gamma(re)
    ratios = (0.103, 0.02) if quick else (0.103, 0.05, 0.02, 0.01)
    row("Re", re, "{:10.0e}")
    for hb in ratios:
        g = FEMModel(Rectangle(B, hb * B), Box(20 * B, 20 * B), max_reynolds=re.max()).gamma(re)
        row(f"h/b = {hb}: Re part", g.real / blade.real - 1, "{:10.4f}")
        row("Im part", g.imag / blade.imag - 1, "{:10.4f}")


def study_box_paper(quick):
    print("\n== 5. paper section (b = 0.9 um, h/b = 0.103), gaps 10 um: doubling the box ==")
    re = np.array([1.0, 10.0]) if quick else np.array([0.3, 1.0, 3.0, 10.0, 100.0])
    sens = box_sensitivity(Rectangle(0.9e-6, 0.103 * 0.9e-6), Box(10e-6, 10e-6), re)
    row("Re", re, "{:10.1e}")
    row("rel. change", sens.relative_change)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="reduced CI mode")
    args = parser.parse_args(argv)
    quick = args.quick or os.environ.get("HYDROFEM_QUICK") == "1"
    OUT.mkdir(parents=True, exist_ok=True)
    study_annulus(quick)
    study_unbounded(quick)
    study_floor(quick)
    study_thickness(quick)
    study_box_paper(quick)
    print(f"\nplots in {OUT}")


if __name__ == "__main__":
    main()
