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
# # Sader's hydrodynamic functions and their asymptotes
#
# The fluid enters the noise spectrum (paper eq. `eq:gx`) only through the complex
# hydrodynamic function Gamma(Re) = Gamma' + i Gamma'' of the cross-section, with
# Re = rho_f omega b^2 / (4 mu_f). For an unbounded fluid Sader (1998) gives it in closed form
# for a circular cylinder, Gamma_c, and as a fitted correction Omega for a zero-thickness
# blade, Gamma = Omega Gamma_c (paper eq. `eq:blade`). This tutorial checks both against
# their limits. One claim per section, each asserted.

# %%
import matplotlib.pyplot as plt
import numpy as np
from _common import QUICK, save_figure
from scipy.special import kv

from hydrofem import AIR, WATER, noise_spectrum
from hydrofem.hydrodynamics import SaderBlade, SaderCylinder
from hydrofem.hydrodynamics.sader import (
    BLADE_FIT_RANGE,
    gamma_cylinder,
    gamma_cylinder_exact,
    omega_blade,
)
from hydrofem.report.paper import AIR_Q1, PAPER_BEAM

re = np.geomspace(1e-6, 1e6, 200 if QUICK else 2000)

# %% [markdown]
# ## 1. The fast cylinder function is the Bessel-function formula to 1e-13
#
# Gamma_c = 1 + 4 i K_1(-i sqrt(i Re)) / (sqrt(i Re) K_0(-i sqrt(i Re))). hydrofem
# evaluates it from per-decade Chebyshev series of log Gamma_c (8x faster); compare with the
# exponentially scaled Bessel functions.

# %%
err = np.max(np.abs(gamma_cylinder(re) / gamma_cylinder_exact(re) - 1))
print(f"max relative difference, Re 1e-6 .. 1e6: {err:.1e}")
assert err < 1e-12

# %% [markdown]
# ## 2. At high Re the cylinder sees potential flow plus a Stokes layer
#
# For |k| = sqrt(Re) -> infinity, K_1/K_0 -> 1 + 1/(2k), so
# Gamma_c -> 1 + 2 sqrt(2) (1 + i) / sqrt(Re) + O(1/Re): added mass 1 (potential flow) and
# equal boundary-layer mass and damping.

# %%
re_hi = np.array([1e2, 1e3, 1e4, 1e5])
g = SaderCylinder().gamma(re_hi)
asym = 1 + 2 * np.sqrt(2) * (1 + 1j) / np.sqrt(re_hi)
err_hi = np.abs(g - asym) / np.abs(g - 1)
print("relative error of the boundary-layer term:", np.array2string(err_hi, precision=2))
assert np.all(np.diff(err_hi) < 0) and err_hi[-1] < 1e-2
# the error of the O(Re^-1/2) term falls like Re^-1/2
assert 0.4 < np.log(err_hi[0] / err_hi[-1]) / np.log(re_hi[-1] / re_hi[0]) < 0.6

# %% [markdown]
# ## 3. At low Re the damping has Stokes' logarithm (the 2D Stokes paradox)
#
# With K_0(z) ~ -ln(z/2) - gamma_E and K_1(z) ~ 1/z, Gamma_c -> 1 + 4 i / (Re K_0(k)):
# Gamma'' Re ~ 4 / ln(1/sqrt(Re)) tends to zero only logarithmically, and there is no finite
# zero-frequency drag coefficient in an unbounded 2D fluid. (A bounded box changes this; see
# `nb_floor_effect.py`.)

# %%
re_lo = np.array([1e-4, 1e-6, 1e-8])
k = -1j * np.sqrt(1j * re_lo)
g = SaderCylinder().gamma(re_lo)
leading = 1 + 4j / (re_lo * kv(0, k))
rel_lo = np.abs(g / leading - 1)
print("relative deviation from 1 + 4i/(Re K0):", np.array2string(rel_lo, precision=2))
assert np.all(np.diff(rel_lo) < 0) and rel_lo[-1] < 1e-6
print("Gamma'' Re at Re = 1e-4, 1e-6, 1e-8:", np.round(g.imag * re_lo, 3), "(falls ~ 1/ln)")
assert np.all(np.diff(g.imag * re_lo) < 0)

# %% [markdown]
# ## 4. The blade is a corrected cylinder, continuous beyond the fit's range
#
# Sader's Omega(Re) is a fit for 1e-6 <= Re <= 1e4. Above, hydrofem continues the blade with
# the same boundary-layer form A + B (1 + i) / sqrt(Re) matched at Re = 1e4; the blade's
# potential-flow added mass is that of the circle of diameter b, so A -> 1 (1.0065: the fit's
# 0.1 % accuracy plus its residual curvature at the matching point).

# %%
blade = SaderBlade()
edge = BLADE_FIT_RANGE[1]
jump = abs(blade.gamma(edge * (1 + 1e-12)) / blade.gamma(edge * (1 - 1e-12)) - 1)
print(f"relative jump at Re = 1e4: {jump:.1e}")
assert jump < 1e-9
a_inf = blade.gamma(1e12).real
print(f"Gamma'(Re = 1e12) = {a_inf:.4f}")
assert abs(a_inf - 1) < 0.01
om = omega_blade(np.array([1e-2, 1.0, 1e2]))
print("Omega(1e-2, 1, 1e2) =", np.round(om, 4))
assert np.all((om.real > 0.9) & (om.real < 1.1))

fig, axes = plt.subplots(1, 2, figsize=(9, 3.6))
for model, name in ((SaderCylinder(), "cylinder"), (blade, "blade")):
    gg = model.gamma(re)
    axes[0].loglog(re, gg.real, label=name)
    axes[1].loglog(re, gg.imag, label=name)
axes[0].loglog(re[re > 10], 1 + 2 * np.sqrt(2) / np.sqrt(re[re > 10]), "k:", label="asymptote")
axes[1].loglog(re[re > 10], 2 * np.sqrt(2) / np.sqrt(re[re > 10]), "k:")
axes[0].set(xlabel="Re", ylabel="Gamma'")
axes[1].set(xlabel="Re", ylabel="Gamma''")
axes[0].legend()
save_figure(fig, "sader_gamma.png")

# %% [markdown]
# ## 5. The blade gives the paper's quality factor of the fundamental in air and water
#
# Q = (1/T0 + Gamma'(omega_p)) / Gamma''(omega_p) (Sader 1998 eq. 24). The paper quotes
# Q_1 = 26.5 in air (from its ring-down) and Q_1 ~ 1 in water.

# %%
q = {}
for fluid in (AIR, WATER):
    s = noise_spectrum(PAPER_BEAM, fluid, blade, 0.25, [1e6])
    q[fluid.name] = s.peaks()[0].quality_factor
    print(f"{fluid.name}: Q_1 = {q[fluid.name]:.2f}")
assert abs(q["air"] / AIR_Q1 - 1) < 0.011
assert 0.5 < q["water"] < 1.5
