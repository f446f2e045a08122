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
# # The modes of a tensioned doubly-clamped nanobeam
#
# The nanobeam of Barbish & Paul (Table `tab:beam`) is a silicon-nitride beam, 40 um long,
# 0.9 um wide and 93 nm thick, under an axial tension of 8.5 uN. This tutorial computes its
# flexural modes with `hydrofem.Beam` and checks them against the paper's Table `tab:fn-kn`.
# Each section makes one physical claim and asserts it.
#
# Run headless with `python validation/nb_beam_modes.py` (`HYDROFEM_QUICK=1`: reduced mode).

# %%
import matplotlib.pyplot as plt
import numpy as np
from _common import QUICK, save_figure

from hydrofem import static_compliance
from hydrofem.report.paper import (
    NATURAL_FREQUENCIES_MHZ,
    PAPER_BEAM,
    PAPER_TENSION_PARAMETER,
    SPRING_CONSTANTS_MID,
    SPRING_CONSTANTS_QUARTER,
)

beam = PAPER_BEAM
N = 11

# %% [markdown]
# ## 1. The beam is under high tension: U = F_T L^2 / (2 E I) = 375.7 >> 12
#
# Bokaian's criterion: for U >~ 12 the tension, not the bending stiffness, sets the
# frequencies.

# %%
U = beam.tension_parameter
print(f"U = {U:.1f} (paper: {PAPER_TENSION_PARAMETER})")
assert abs(U - PAPER_TENSION_PARAMETER) < 0.05
assert U > 12

# %% [markdown]
# ## 2. The natural frequencies reproduce Table `tab:fn-kn` to its printed digits
#
# f_n = alpha_n beta_n sqrt(E I / (rho_s A L^4)) / (2 pi), with beta_n the unique root of
# the clamped-clamped frequency equation in (n pi, (n + 1) pi).

# %%
fn = beam.natural_frequencies(N) / 1e6
print(" n   f_n (MHz)   paper    rel. diff")
for n in range(N):
    print(f"{n + 1:2d}  {fn[n]:9.4f}  {NATURAL_FREQUENCIES_MHZ[n]:7.3f}  "
          f"{fn[n] / NATURAL_FREQUENCIES_MHZ[n] - 1:+.1e}")
# the paper prints 4 significant digits (truncated or rounded): one unit of the last digit
ulp = 10.0 ** (np.floor(np.log10(NATURAL_FREQUENCIES_MHZ)) - 3)
assert np.all(np.abs(fn - NATURAL_FREQUENCIES_MHZ) < ulp)

# %% [markdown]
# ## 3. High tension makes the beam almost a string, stiffened by bending near the clamps
#
# A string has f_n = n / (2 L) sqrt(F_T / (rho_s A)). The fundamental is only 9 % above it;
# the excess grows with n (bending energy ~ n^4 against tension energy ~ n^2), to 70 % at
# n = 11, which is why the beam theory with tension (Bokaian) is needed for the higher modes.

# %%
f_string = np.arange(1, N + 1) / (2 * beam.length) * np.sqrt(
    beam.tension / (beam.density * beam.cross_section_area)) / 1e6
ratio = fn / f_string
print("f_n / f_n(string):", np.round(ratio, 4))
assert 1.0 < ratio[0] < 1.15
assert np.all(np.diff(ratio) > 0)

fig, ax = plt.subplots(figsize=(5, 3.5))
ax.plot(np.arange(1, N + 1), ratio, "o-")
ax.set(xlabel="mode n", ylabel="f_n / f_n (string)", title="tension-dominated beam")
save_figure(fig, "beam_string_ratio.png")

# %% [markdown]
# ## 4. The mode shapes are orthonormal
#
# With int_0^1 phi_n^2 dx = 1 the modes diagonalise the kinetic energy; the exponentially
# stable evaluation in `hydrofem.physics.beam` keeps this true up to n = 11 (alpha_n ~ 40).

# %%
x = np.linspace(0.0, 1.0, 4001 if QUICK else 20001)
phi = beam.mode_shapes(x, N)
w = np.full(x.size, x[1] - x[0])
w[0] = w[-1] = 0.5 * w[1]  # trapezoid weights
gram = (phi * w) @ phi.T
err = np.max(np.abs(gram - np.eye(N)))
print(f"max |<phi_m, phi_n> - delta_mn| = {err:.1e}")
assert err < 1e-5

fig, ax = plt.subplots(figsize=(6, 3.5))
for n in (1, 2, 3, 11):
    ax.plot(x, phi[n - 1], label=f"n = {n}")
ax.axvline(0.25, color="k", ls=":", lw=0.8)
ax.axvline(0.5, color="k", ls=":", lw=0.8)
ax.set(xlabel="x / L", ylabel="phi_n", title="mode shapes (dotted: x0 = 1/4, 1/2)")
ax.legend(fontsize=8)
save_figure(fig, "beam_mode_shapes.png")

# %% [markdown]
# ## 5. The modal spring constants reproduce Table `tab:fn-kn`; even modes have a node at 1/2
#
# k_n(x0) = m omega_n^2 / phi_n(x0)^2; at a node of mode n, k_n is infinite and the mode is
# neither driven nor seen at x0.

# %%
k_mid = beam.spring_constants(0.5, N)
k_quarter = beam.spring_constants(0.25, N)
for n in range(N):
    print(f"{n + 1:2d}  k(1/2) = {k_mid[n]:9.4g} ({SPRING_CONSTANTS_MID[n]:7.4g})   "
          f"k(1/4) = {k_quarter[n]:9.4g} ({SPRING_CONSTANTS_QUARTER[n]:7.4g})")
assert np.all(np.isinf(k_mid[1::2])) and np.all(np.isinf(SPRING_CONSTANTS_MID[1::2]))
np.testing.assert_allclose(k_mid[::2], SPRING_CONSTANTS_MID[::2], rtol=1e-3)
np.testing.assert_allclose(k_quarter, SPRING_CONSTANTS_QUARTER, rtol=1e-3)

# %% [markdown]
# ## 6. The static deflection at the midpoint is dominated by the fundamental
#
# The static compliance is sum_n 1 / k_n(x0). The paper quotes a ~0.4 % (4 pm per nm) share of
# mode 11 at x0 = 1/2; the spring constants of its own table give 0.27 %.

# %%
compliance = static_compliance(beam, 0.5, N)
share = 1.0 / k_mid[10] / compliance
share_paper_k = 1.0 / SPRING_CONSTANTS_MID[10] / np.sum(1.0 / SPRING_CONSTANTS_MID)
print(f"mode 1 share {1 / k_mid[0] / compliance:.3f}; mode 11 share {100 * share:.2f} % "
      f"(from the paper's k_n: {100 * share_paper_k:.2f} %)")
assert abs(share - share_paper_k) < 1e-4
assert 1 / k_mid[0] / compliance > 0.85
