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
# # Convergence of the cross-section FEM
#
# `hydrofem.fem.FEMModel` solves the 2D unsteady Stokes equations round the beam's
# cross-section in a closed box (Taylor-Hood P_k/P_{k-1}, NGSolve) and returns Sader's
# Gamma(Re). This tutorial checks it against an exact solution and its limits; the script
# `validation/fem_convergence.py` runs the longer study (h-convergence, more boxes) and defines
# the models used here. One claim per section, each asserted.

# %%
import matplotlib.pyplot as plt
import numpy as np
from _common import QUICK, save_figure
from fem_convergence import RATIO, annulus_errors, circle_model, rel

from hydrofem.fem import Box, FEMModel, Rectangle, box_sensitivity, unbounded_cylinder_gamma
from hydrofem.hydrodynamics import SaderBlade

# %% [markdown]
# ## 1. The FEM converges exponentially in p to the exact concentric-cylinder Gamma
#
# A cylinder of radius a oscillating inside a fixed concentric wall of radius R = 4a has a
# closed-form Gamma (streamfunction with I_1, K_1; `hydrofem.fem.exact`). On a fixed curved
# mesh, raising the polynomial order k should reduce the error geometrically.

# %%
re = np.array([1e-2, 1.0, 1e2])
orders = (2, 3, 4) if QUICK else (2, 3, 4, 5)
errors = {}
for k in orders:  # cells 0.12 b, curve order k (fem_convergence.annulus_model)
    errors[k], _ = annulus_errors(re, k, 0.12)
    print(f"P{k}: max relative error {errors[k].max():.1e}")
worst = np.array([errors[k].max() for k in orders])
assert np.all(np.diff(np.log10(worst)) < -0.7)  # at least 5x per order
assert worst[-1] < 1e-5

fig, ax = plt.subplots(figsize=(5, 3.5))
for j, r in enumerate(re):
    ax.semilogy(orders, [errors[k][j] for k in orders], "o-", label=f"Re = {r:g}")
ax.set(xlabel="order k", ylabel="|Gamma_FEM / Gamma_exact - 1|",
       title=f"concentric cylinders, R = {RATIO:g}a: p-convergence")
ax.legend()
save_figure(fig, "nb_fem_annulus_p.png")

# %% [markdown]
# ## 2. A circle in a growing box tends to Sader's unbounded Gamma_c
#
# Walls at G widths from the section confine the flow; once G exceeds several Stokes
# lengths delta/b = 1/(2 sqrt(Re)) the difference to the unbounded cylinder is small, and it
# decreases with G.

# %%
re = np.array([10.0, 100.0])
gaps = (5, 10) if QUICK else (5, 10, 20)
diff = [rel(circle_model(g, max_reynolds=100.0).gamma(re), unbounded_cylinder_gamma(re))
        for g in gaps]
for g, d in zip(gaps, diff, strict=True):
    print(f"box gap {g} b: relative difference at Re = 10, 100: {d}")
assert np.all(np.diff(np.array(diff), axis=0) < 0)
assert diff[-1][-1] < 0.01

# %% [markdown]
# ## 3. The paper's real section (h/b = 0.103) has a few percent more added mass than the blade
#
# Finite thickness adds fluid to be displaced: Gamma' is 4-8 % above Sader's zero-thickness
# blade for 1 <= Re <= 100, and the damping Gamma'' 2-3 % above it at the Re of the low modes
# in air (Re ~ 1 - 10; box of 20 widths, large enough not to matter at these Re). This is why
# the FEM peaks of `hydrofem reproduce` are a few percent lower than the blade's.

# %%
re = np.array([1.0, 10.0, 100.0])
section = Rectangle(0.9e-6, 93e-9)
disc = {"order": 3, "section_h": 0.3, "corner_h": 0.01} if QUICK else {}
g_fem = FEMModel(section, Box(18e-6, 18e-6), max_reynolds=100.0, **disc).gamma(re)
g_blade = SaderBlade().gamma(re)
excess_mass = g_fem.real / g_blade.real - 1
excess_damping = g_fem.imag / g_blade.imag - 1
print("Gamma'_FEM / Gamma'_blade - 1:  ", np.round(excess_mass, 4))
print("Gamma''_FEM / Gamma''_blade - 1:", np.round(excess_damping, 4))
assert np.all((excess_mass > 0.03) & (excess_mass < 0.1))
assert np.all(excess_damping[:2] > 0.01) and np.all(np.abs(excess_damping) < 0.05)

# %% [markdown]
# ## 4. The paper's box (walls 10 um ~ 10 Stokes lengths in air) is effectively unbounded
#
# Doubling the box of the air case changes Gamma by well under a percent at the Re of the
# modes (Re ~ 0.2 ... 4 for f_1 ... f_11 in air).

# %%
re = np.array([1.0]) if QUICK else np.array([0.3, 1.0, 4.0])
sens = box_sensitivity(section, Box(10e-6, 10e-6), re, **disc)
print("relative change of Gamma when the box is doubled:", sens.relative_change)
assert np.all(np.asarray(sens.relative_change) < 0.02)
