# ---
# jupyter:
#   jupytext:
#     formats: py:percent
#     text_representation:
#       extension: .py
#       format_name: percent
#   kernelspec:
#     display_name: Python 3
#     language: python
#     name: python3
# ---

# %% [markdown]
# # Axial flow: Gamma(Re, kappa), the modal matrix Gamma_nm and the paper's peaks
#
# A flexural mode varies along the beam with a wavenumber k_n; part of the fluid then escapes
# axially, which lowers the added mass and the damping (van Eysden & Sader, J. Appl. Phys. 101,
# 044908 (2007)). hydrofem's 2.5D cross-section FEM (`FEMModel.gamma(re, axial_wavenumber)`,
# kappa = k b) computes Gamma(Re, kappa); `hydrofem.physics.modal` expands the modes in the axial
# harmonics sin(j pi x) of the closed domain and builds Gamma_nm (eq. M3) and the coupled
# spectrum (eq. M5). One claim per section, each asserted against an independent reference:
#
# 1. the FEM converges to the exact concentric-cylinder solution with axial flow;
# 2. the FEM of a thin plate agrees with van Eysden & Sader's blade table;
# 3. the paper's beam: kappa_n and the sine coefficients c_nj (Parseval);
# 4. Gamma_nm: diagonally dominant, weak couplings, J convergence;
# 5. the paper's air peaks with and without axial flow.
#
# Reduced mode (`HYDROFEM_QUICK=1`, what CI runs): fewer orders, points and harmonics.
# Longer studies: validation/fem_convergence.py (`--only axial`), validation/van_eysden_sader.py,
# validation/modal_matrix.py.

# %%
import time

import matplotlib.pyplot as plt
import numpy as np
from _common import QUICK, save_figure
from fem_convergence import RATIO, annulus_model, rel
from van_eysden_sader import THICKNESS, plate_model

from hydrofem import AIR, noise_spectrum
from hydrofem.fem import exact
from hydrofem.hydrodynamics import SaderBlade, VanEysdenSader
from hydrofem.physics.modal import (
    compare_diagonal,
    coupled_spectrum,
    coupling_strengths,
    harmonics_convergence,
    modal_gamma,
    mode_wavenumbers,
    sine_coefficients,
)
from hydrofem.report.paper import AIR_QUARTER_PEAK_MHZ, AIR_QUARTER_PEAK_PSD_NM2_PER_GHZ
from hydrofem.report.paper import PAPER_BEAM as BEAM

T_START = time.perf_counter()
VES = VanEysdenSader()

# %% [markdown]
# ## 1. The 2.5D FEM converges exponentially in p to the exact cylinder with axial flow
#
# A cylinder of radius a translating as e_y e^{ikx} inside a fixed concentric cylinder R = 4a
# has a closed-form Gamma(Re, kappa) (pressure ~ K1, I1(kr); vortical part ~ K1, I1(sr),
# s^2 = k^2 - i omega rho / mu; a 6x6 system: `hydrofem.fem.exact.concentric_cylinder_axial_gamma`).
# On a fixed curved mesh (cells 0.12 b, curve order k) the error should fall geometrically with
# the order k, for every kappa. Re = 1e3 is left to fem_convergence.py: its Stokes layer
# (0.016 b) is thinner than these cells, so it is pre-asymptotic here.

# %%
re_a = np.array([1e-2, 1e2]) if QUICK else np.array([1e-2, 1.0, 1e2])
kappa_a = np.array([0.0, 3.0]) if QUICK else np.array([0.0, 0.5, 1.0, 2.0, 3.0])
orders = (2, 3, 4) if QUICK else (2, 3, 4, 5)
exact_a = exact.concentric_cylinder_axial_gamma(re_a[:, None], RATIO, kappa_a)
err_a = {}
for k in orders:
    model = annulus_model(k, 0.12)
    err_a[k] = rel(model.gamma(re_a[:, None], axial_wavenumber=kappa_a), exact_a)
print("max over kappa of |Gamma_FEM / Gamma_exact - 1|; kappa =", kappa_a)
print(f"{'order':>6s} " + " ".join(f"Re={r:<8g}" for r in re_a))
for k in orders:
    print(f"{'P' + str(k):>6s} " + " ".join(f"{e:<11.2e}" for e in err_a[k].max(axis=1)))
worst_a = np.array([err_a[k].max() for k in orders])
# p-convergence: each order at least 5x more accurate (measured 20-100x; nb_fem_convergence.py
# asserts the same rate for kappa = 0), for every (Re, kappa) alike
assert np.all(np.diff(np.log10(worst_a)) < -0.7), worst_a
# P4 on these cells: the 2D solver's accuracy (1e-5 at Re <= 1e2, README table) also with kappa
assert err_a[4].max() < 2e-5, err_a[4]
# and kappa matters: the exact Gamma itself changes by far more than the FEM error
relief = np.abs(exact_a[:, -1] / exact_a[:, 0] - 1)
print("exact |Gamma(kappa = 3) / Gamma(0) - 1| per Re:", relief)
assert np.all(relief > 100 * err_a[4].max())

fig, ax = plt.subplots(figsize=(5, 3.5))
for i, r in enumerate(re_a):
    for j, kappa in enumerate(kappa_a):
        ax.semilogy(orders, [err_a[k][i, j] for k in orders], "o-",
                    label=f"Re = {r:g}, kappa = {kappa:g}")
ax.set(xlabel="order k", ylabel="|Gamma_FEM / Gamma_exact - 1|",
       title=f"2.5D FEM, concentric cylinders R = {RATIO:g}a")
ax.legend(fontsize=7)
save_figure(fig, "nb_axial_annulus_p.png")

# %% [markdown]
# ## 2. A thin plate agrees with van Eysden & Sader's blade to the thickness effect
#
# The table (`VanEysdenSader`, zero-thickness blade, unbounded fluid) against the FEM of a
# plate h/b = 0.005 with walls and floor 20 b away. Finite thickness raises Gamma by ~0.2 %
# at h/b = 0.005 (linear in h/b: 0.4 % at 0.01 for kappa = 0, fem_convergence.py section 2),
# so that is the expected difference. The table's kappa = 0 column must be Sader's blade.

# %%
points = [(1.0, 0.5), (10.0, 1.0)] if QUICK else [(1.0, 0.5), (1.0, 1.0), (10.0, 0.5),
                                                   (10.0, 1.0), (100.0, 0.5), (1.0, 2.0)]
plate = plate_model()
rows_b = []
for r, kappa in points:
    fem_g, ves_g = complex(plate.gamma(r, kappa)), complex(VES.gamma(r, kappa))
    rows_b.append((r, kappa, fem_g, ves_g, fem_g.real / ves_g.real - 1,
                   fem_g.imag / ves_g.imag - 1))
print(f"plate h/b = {THICKNESS}: FEM / table - 1")
print(f"{'Re':>6s} {'kappa':>6s} {'Gamma_FEM':>22s} {'Gamma_VES':>22s} {'Re part':>9s} "
      f"{'Im part':>9s}")
for r, kappa, f, t, dr, di in rows_b:
    print(f"{r:6g} {kappa:6g} {f:22.5f} {t:22.5f} {dr:+9.2e} {di:+9.2e}")
d_b = np.array([[dr, di] for *_, dr, di in rows_b])
# the thickness effect (~2e-3, positive) plus the table's interpolation (a few 1e-3 for
# kappa >= 0.5, ves.py docstring): 0.6 % bounds both; the plate has more fluid to push
assert np.all(np.abs(d_b) < 6e-3), d_b
assert np.mean(d_b) > 0

re_grid = np.geomspace(1e-2, 1e3, 25)
blade0 = rel(VES.gamma(re_grid, 0.0), SaderBlade().gamma(re_grid))
print(f"table kappa = 0 vs Sader's blade, Re 1e-2 ... 1e3: max {blade0.max():.1e}")
assert blade0.max() < 1e-3  # the table's 5-6 digits and the spline; ves.py: ~1e-4 at nodes

fig, axes = plt.subplots(1, 2, figsize=(8, 3.5))
kappa_line = np.linspace(0.0, 3.0, 61)
for r, colour in ((1.0, "C0"), (10.0, "C1"), (100.0, "C2")):
    g = VES.gamma(r, kappa_line)
    axes[0].plot(kappa_line, g.real, color=colour, label=f"table, Re = {r:g}")
    axes[1].plot(kappa_line, g.imag, color=colour)
    pts = [(kappa, f) for rr, kappa, f, *_ in rows_b if rr == r]
    if pts:
        axes[0].plot(*zip(*[(k, f.real) for k, f in pts], strict=True), "o", color=colour)
        axes[1].plot(*zip(*[(k, f.imag) for k, f in pts], strict=True), "o", color=colour)
axes[0].set(xlabel="kappa = k b", ylabel="Gamma'", title="van Eysden & Sader (lines), FEM (o)")
axes[1].set(xlabel="kappa = k b", ylabel="Gamma''", yscale="log")
axes[0].legend(fontsize=7)
save_figure(fig, "nb_axial_ves_blade.png")

# %% [markdown]
# ## 3. The paper's beam: kappa_n ~ 0.076 n and sine coefficients with Parseval's sum -> 1
#
# Mode n's own wavenumber kappa_n = beta_n b / L (eq. M6) is ~0.0707 (n + 1/16) for the paper's
# tensioned beam (b / L = 0.0225); the harmonics sin(j pi x) carry kappa_j = j pi b / L. The
# coefficients c_nj = 2 int phi_n sin(j pi x) dx must satisfy sum_j c_nj c_mj / 2 -> delta_nm,
# with a deficit decaying like J^-5 (c_nj ~ j^-3: the jump of phi'' at the clamps).

# %%
kappa_n = mode_wavenumbers(BEAM, 11)
print("kappa_n:", np.round(kappa_n, 4))
# bounded by the harmonics: n pi b/L < kappa_n < (n + 1) pi b/L (the clamps add less than
# one half-wave), and close to n pi b/L for a string-like tensioned beam (U = 376)
harmonic = np.arange(1, 12) * np.pi * BEAM.width / BEAM.length
assert np.all((kappa_n > harmonic) & (kappa_n < harmonic + np.pi * BEAM.width / BEAM.length))
assert np.all(kappa_n / harmonic - 1 < 0.1)
js = (16, 32, 64, 128)
deficit = []
for j in js:
    c = sine_coefficients(BEAM, 11, j)
    gram = 0.5 * c @ c.T
    deficit.append(np.abs(gram - np.eye(11)).max())
    print(f"J = {j:4d}: max |sum_j c_nj c_mj / 2 - delta_nm| = {deficit[-1]:.2e}")
deficit = np.array(deficit)
rate = -np.diff(np.log(deficit)) / np.log(2)
print("decay exponent per doubling of J:", np.round(rate, 2))
# c_nj ~ j^-3 gives a deficit ~ J^-5; 4.5 allows for the pre-asymptotic J = 16
assert np.all(rate > 4.5) and deficit[-1] < 1e-6
c = sine_coefficients(BEAM, 11, 128)
dominant = np.argmax(np.abs(c), axis=1) + 1
assert np.all(dominant == np.arange(1, 12))  # mode n is mostly harmonic j = n
# symmetry: modes of opposite parity about x = 1/2 share no harmonic
assert np.all(np.abs(c[0, 1::2]) < 1e-12) and np.all(np.abs(c[1, 0::2]) < 1e-12)

fig, ax = plt.subplots(figsize=(5, 3.5))
jj = np.arange(1, 129)
for n in (1, 2, 5, 11):
    ax.loglog(jj, np.abs(c[n - 1]) + 1e-18, ".", label=f"mode {n}")
ax.loglog(jj[20:], 3e2 * jj[20:] ** -3.0, "k--", label="j^-3")
ax.set(xlabel="harmonic j", ylabel="|c_nj|", ylim=(1e-9, 2), title="sine coefficients")
ax.legend(fontsize=7)
save_figure(fig, "nb_axial_sine_coefficients.png")

# %% [markdown]
# ## 4. Gamma_nm is diagonally dominant; the diagonal approximation is within 1 %; J = 128 suffices
#
# With the blade table in air, Gamma_nm = sum_j c_nj c_mj Gamma(omega, kappa_j) / 2 (eq. M3).
# The couplings |Gamma_nm| / sqrt(|Gamma_nn Gamma_mm|) are small because Gamma(kappa) varies
# slowly on the scale of one harmonic; the diagonal approximations (the diagonal of M3, or
# Gamma(omega, kappa_n)) must then give the same peaks as the full matrix to a fraction of
# the axial-flow effect itself, and the spectrum must converge in J like the Parseval deficit.

# %%
f_probe = BEAM.natural_frequencies(11)
g_nm = modal_gamma(BEAM, AIR, VES, f_probe, 11, 128)
strength = coupling_strengths(g_nm)
off = strength.copy()
off[:, np.arange(11), np.arange(11)] = 0.0
print(f"largest coupling |Gamma_nm| / sqrt(|Gamma_nn Gamma_mm|) at f_1 ... f_11: "
      f"{off.max():.2e}")
# the symmetry: odd-even pairs vanish to round-off; same-parity couplings are below 1 %
# (measured 2e-3 ... 6e-3)
assert np.all(off[:, 0::2, 1::2] < 1e-12)
assert 1e-4 < off.max() < 1e-2
# diagonal dominance: every row's off-diagonal sum is below its diagonal entry
assert np.all(np.abs(g_nm - g_nm * np.eye(11)).sum(axis=-1)
              < np.abs(np.diagonal(g_nm, axis1=1, axis2=2)))

cmp = compare_diagonal(BEAM, AIR, VES, 0.25)
for kind in ("uncoupled", "diagonal", "diagonal-harmonic"):
    df, dg = cmp["frequency_shift"][kind], cmp["psd_ratio"][kind]
    print(f"{kind:>17s}: max |df/f| {np.nanmax(np.abs(df)):.1e}, max |dG/G| "
          f"{np.nanmax(np.abs(dg)):.1e}")
    # the axial-flow effect on G_W,p is 1-19 % (section 5); the approximations must be far
    # smaller: < 1 % in G_W,p and < 1e-4 in f_p
    assert np.nanmax(np.abs(dg)) < 1e-2 and np.nanmax(np.abs(df)) < 1e-4

candidates = [16, 32, 64, 128] if QUICK else [16, 32, 64, 128, 192, 282]
chosen, conv = harmonics_convergence(BEAM, AIR, VES, 0.25, candidates, rtol=1e-5 if QUICK
                                     else 1e-6)
for j, change, deficit_j in conv:
    print(f"J = {j:4d}: max change of G_W at the peaks {change:.2e}, Parseval {deficit_j:.2e}")
changes = np.array([row[1] for row in conv[:-1]])
# converges (monotonically) and at a rate like the Parseval deficit (J^-4.5 ... J^-5)
assert np.all(np.diff(np.log(changes)) < 0)
assert chosen is not None and chosen <= 128

fig, axes = plt.subplots(1, 2, figsize=(8, 3.5))
im = axes[0].imshow(np.log10(strength[0] + 1e-16), vmin=-4, vmax=0, cmap="viridis")
axes[0].set(xticks=range(0, 11, 2), xticklabels=range(1, 12, 2), yticks=range(0, 11, 2),
            yticklabels=range(1, 12, 2), xlabel="m", ylabel="n",
            title="log10 coupling at f_1 (air)")
fig.colorbar(im, ax=axes[0])
axes[1].loglog([r[0] for r in conv[:-1]], changes, "o-", label="G_W at the peaks")
axes[1].loglog([r[0] for r in conv], [r[2] for r in conv], "s--", label="Parseval deficit")
axes[1].set(xlabel="J", ylabel="relative change", title="J convergence")
axes[1].legend(fontsize=7)
save_figure(fig, "nb_axial_modal_matrix.png")

# %% [markdown]
# ## 5. The paper's air peaks with and without axial flow (theory, unbounded fluid)
#
# Sader's 2D blade (the paper's theory) against the blade with axial flow (the table, full
# modal matrix), at x0 = 1/4 in air, beside the paper's Tables IV-V (l_f = 10 um). The 2D
# blade must reproduce the paper's theory columns (the same model); axial flow then relieves
# both added mass and damping, so f_p and G_W,p rise, more for higher modes (kappa_n grows
# with n). The column "share" is (axial - 2D) / (paper sim - paper theory) in G_W,p: the part
# of the paper's simulation-vs-theory difference that axial flow accounts for (blank where the
# paper's difference is below 1 %). `hydrofem reproduce` adds the FEM with axial flow (the
# real section in the real box) beside the 2D FEM.

# %%
f_grid = np.geomspace(1e5, 6e7, 400 if QUICK else 4000)
two_d = noise_spectrum(BEAM, AIR, SaderBlade(), 0.25, f_grid).peaks()
axial = coupled_spectrum(BEAM, AIR, VES, 0.25, f_grid).peaks()
ft, fs = AIR_QUARTER_PEAK_MHZ["theory_10um"], AIR_QUARTER_PEAK_MHZ["simulation_10um"]
gt = AIR_QUARTER_PEAK_PSD_NM2_PER_GHZ["theory_10um"]
gs = AIR_QUARTER_PEAK_PSD_NM2_PER_GHZ["simulation_10um"]
f2 = np.array([p.frequency for p in two_d]) * 1e-6
fa = np.array([p.frequency for p in axial]) * 1e-6
g2 = np.array([p.psd for p in two_d]) * 1e27
ga = np.array([p.psd for p in axial]) * 1e27
share = np.where(np.abs(gs / gt - 1) >= 0.01, (ga - g2) / (gs - gt), np.nan)
print("| n | f_p 2D | f_p axial | f_p paper sim | f_p paper theory | G_W,p 2D | G_W,p axial | "
      "G_W,p paper sim | G_W,p paper theory | dG axial vs 2D (%) | dG sim vs theory (%) | "
      "share |")
print("|---" * 12 + "|")
for n in range(11):
    s = "" if np.isnan(share[n]) else f"{share[n]:+.2f}"
    print(f"| {n + 1} | {f2[n]:.4f} | {fa[n]:.4f} | {fs[n]:.3f} | {ft[n]:.3f} | {g2[n]:.4g} | "
          f"{ga[n]:.4g} | {gs[n]:.4g} | {gt[n]:.4g} | {100 * (ga[n] / g2[n] - 1):+.2f} | "
          f"{100 * (gs[n] / gt[n] - 1):+.2f} | {s} |")
# the 2D blade is the paper's theory: f to its 4-5 printed digits (3e-4), G_W,p to its 3-4
# printed digits (0.116 is +-0.43 %: 5e-3; tests/test_spectrum.py)
assert np.all(np.abs(f2 / ft - 1) < 3e-4) and np.all(np.abs(g2 / gt - 1) < 5e-3)
# axial flow lowers added mass and damping: higher peaks, monotonically more with n
dg = ga / g2 - 1
assert np.all(dg > 0) and np.all(np.diff(dg) > 0)
assert np.all(fa >= f2 * (1 - 1e-6))
# modes 5-8 (where the paper's simulation lies +4 ... +11 % above its theory): axial flow
# raises G_W,p by the same order, between half and twice the paper's difference
assert np.all((share[4:8] > 0.5) & (share[4:8] < 2.0)), share[4:8]

fig, ax = plt.subplots(figsize=(6, 3.5))
n_axis = np.arange(1, 12)
ax.plot(n_axis, 100 * dg, "o-", label="axial flow vs 2D (blade, theory)")
ax.plot(n_axis, 100 * (gs / gt - 1), "s--", color="k", label="paper: 3D sim vs theory")
ax.axhline(0.0, color="0.7", lw=0.8)
ax.set(xlabel="mode n", ylabel="change of G_W,p (%)", title="air, x0 = 1/4, l_f = 10 um")
ax.legend(fontsize=7)
save_figure(fig, "nb_axial_paper_peaks.png")

print(f"notebook ran in {time.perf_counter() - T_START:.0f} s")
