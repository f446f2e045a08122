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
# # The floor: squeeze-film damping of the low modes
#
# Barbish & Paul bring the floor of the fluid domain from l_f = l_w to l_f = 2 um below the
# beam and see the low-frequency peaks drop ("squeeze-film damping"), while the high modes
# are unaffected. This tutorial shows the mechanism in Gamma, its lubrication limit, and its
# effect on the spectrum. One claim per section, each asserted.

# %%
import matplotlib.pyplot as plt
import numpy as np
from _common import QUICK, save_figure
from fem_convergence import squeeze_film_ratio

from hydrofem import AIR, WATER, noise_spectrum, ringdown
from hydrofem.fem import Box, FEMModel, Rectangle
from hydrofem.report.paper import AIR_FIRST_PEAK_DROP, PAPER_BEAM, WATER_FIRST_MINIMUM_NM
from hydrofem.report.summary import first_minimum
from hydrofem.tables import GammaTable, reynolds_grid

DISC = {"order": 3, "section_h": 0.3, "corner_h": 0.01} if QUICK else {"order": 4}
section = Rectangle(PAPER_BEAM.width, PAPER_BEAM.thickness)

# %% [markdown]
# ## 1. A closer floor raises the damping Gamma'' at low Re, not at high Re
#
# The fluid under the beam must be pushed out sideways through the gap l_f. When the gap is
# smaller than the Stokes length delta/b = 1/(2 sqrt(Re)) this costs viscous work; when the
# Stokes layer is thin (high Re) the floor is invisible.

# %%
gaps = (10e-6, 2e-6, 0.5e-6) if QUICK else (10e-6, 5e-6, 2e-6, 1e-6, 0.5e-6)
re = np.array([0.1, 100.0])
g = np.array([FEMModel(section, Box(10e-6, lf), max_reynolds=100.0, **DISC).gamma(re)
              for lf in gaps])
for lf, row in zip(gaps, g, strict=True):
    print(f"l_f = {lf * 1e6:4.1f} um: Gamma''(Re=0.1) = {row[0].imag:8.3f}, "
          f"Gamma''(Re=100) = {row[1].imag:.4f}")
rise_low = g[-1, 0].imag / g[0, 0].imag
rise_high = g[-1, 1].imag / g[0, 1].imag
print(f"l_f 10 -> 0.5 um: Gamma'' x {rise_low:.2f} at Re = 0.1, x {rise_high:.3f} at Re = 100")
assert np.all(np.diff(g[:, 0].imag) > 0)
assert rise_low > 2.0 and rise_high < 1.5 and rise_high - 1 < (rise_low - 1) / 5

# %% [markdown]
# ## 2. For a thin plate close to the floor Gamma'' tends to the squeeze-film limit
#
# Reynolds' lubrication equation for a plate of width b at l_f << b, delta from a wall gives
# Gamma''_sq = 8 / (pi Re H^3), H = 2 l_f / b (`hydrofem.fem.exact`). The ratio of the FEM
# to this limit should approach 1 as H -> 0 (with corrections ~ H from the edges). The plate
# (h/b = 0.02, walls 10 b) is the one of `validation/fem_convergence.py`, section 3.

# %%
hs = (0.4, 0.2, 0.1) if QUICK else (0.8, 0.4, 0.2, 0.1, 0.05)
re_sq = 0.1
ratio = np.array([squeeze_film_ratio(re_sq, h, **DISC) for h in hs])
print("H:", hs)
print("Gamma''_FEM / Gamma''_squeeze:", np.round(ratio, 4))
assert np.all(np.diff(np.abs(ratio - 1)) < 0)
assert abs(ratio[-1] - 1) < 0.5

fig, ax = plt.subplots(figsize=(5, 3.5))
ax.semilogx(hs, ratio, "o-")
ax.axhline(1.0, color="k", ls=":")
ax.set(xlabel="H = 2 l_f / b", ylabel="Gamma'' / squeeze-film limit",
       title=f"thin plate near the floor, Re = {re_sq}")
save_figure(fig, "nb_floor_squeeze_film.png")


# %% [markdown]
# ## 3. In air the first peak drops by ~18 % when the floor comes from 10 to 2 um
#
# The paper's 3D simulation: -18.7 %. The higher modes, whose Stokes layers are thinner,
# change by only a few percent.

# %%
def table(wall_gap, floor_gaps, re_min, re_max):
    n = 10 if QUICK else 30
    return GammaTable.build(section, wall_gap, floor_gaps,
                            reynolds_grid(re_min, re_max, n, "chebyshev"), progress=False,
                            workers=1, **DISC)  # in-process: a script cannot host a spawn pool


air_table = table(10e-6, (2e-6, 10e-6), 1e-2, 1e2)
water_table = table(5e-6, (2e-6, 5e-6), 1e-2, 1e3)
f = np.geomspace(1e5, 6e7, 4000)
air = {lf: noise_spectrum(PAPER_BEAM, AIR, air_table.at_floor_gap(lf), 0.25, f)
       for lf in (10e-6, 2e-6)}
peaks = {lf: s.peaks() for lf, s in air.items()}
drops = np.array([1 - p2.psd / p10.psd for p2, p10 in zip(peaks[2e-6], peaks[10e-6],
                                                          strict=True)])
print("relative drop of G_W,p,n, 10 -> 2 um:", np.round(drops, 3))
print(f"first mode: {100 * drops[0]:.1f} % (paper simulation {100 * AIR_FIRST_PEAK_DROP:.1f} %)")
assert abs(drops[0] - AIR_FIRST_PEAK_DROP) < 0.03
assert np.all(drops[5:] < 0.1) and drops[0] > 2 * drops[-1]

fig, ax = plt.subplots(figsize=(6, 3.8))
for lf, s in air.items():
    ax.loglog(f / 1e6, s.psd * 1e27, label=f"l_f = {lf * 1e6:g} um")
ax.set(xlabel="f (MHz)", ylabel="G_W (nm^2/GHz)", title="air, x0 = 1/4: FEM Gamma tables")
ax.legend()
save_figure(fig, "nb_floor_air_spectrum.png")

# %% [markdown]
# ## 4. In water the floor shows in the ring-down: the first minimum becomes shallower
#
# Water is overdamped (Q_1 ~ 1), so the peak heights change less than in air (added mass and
# damping both grow, partly compensating), but the extra damping is plain in the ring-down
# W(x0 = 1/2, t) after W(0) = 1 nm: the paper's first anti-node goes from -0.22 nm
# (l_f = 5 um) to -0.18 nm (2 um).

# %%
times = np.linspace(0.0, 4.0 / PAPER_BEAM.natural_frequencies(1)[0], 801)
minima = {}
for lf, key in ((5e-6, "5um"), (2e-6, "2um")):
    w = ringdown(PAPER_BEAM, WATER, water_table.at_floor_gap(lf), 0.5, times)
    minima[key] = first_minimum(times, w)[1] * 1e9
    print(f"l_f = {key}: first minimum {minima[key]:.3f} nm "
          f"(paper {WATER_FIRST_MINIMUM_NM[key]} nm)")
for key, value in minima.items():
    assert abs(value / WATER_FIRST_MINIMUM_NM[key] - 1) < 0.1
assert minima["2um"] > minima["5um"]
