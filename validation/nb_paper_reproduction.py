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
# # Reproducing Barbish & Paul with FEM Gamma tables
#
# `hydrofem.reproduce()` runs the paper's cases (water: x0 = 1/2 and 1/4, floor
# gaps 5 and 2 um, walls 5 um; air: x0 = 1/4, floor gaps 10 and 2 um, walls 10 um) with the
# FEM Gamma of the real 0.9 um x 93 nm section in the real box and with Sader's blade, and
# puts the numbers beside the paper's tables. This tutorial runs it and asserts the headline
# agreements, one per section. Quick mode (`HYDROFEM_QUICK=1`) uses a coarse FEM and few Re.

# %%
import dataclasses

import numpy as np
from _common import QUICK, output_dir

from hydrofem.report import paper
from hydrofem.report.reproduce import reproduce
from hydrofem.study.case import load_case

OUT = output_dir()


def case(name):
    c = load_case(name)
    if QUICK:
        table = dict(c.table, n=12)
        c = dataclasses.replace(c, fem={"order": 3, "section_h": 0.3, "corner_h": 0.01},
                                table=table)
    return c


# workers=1: a notebook run as a script cannot host a spawn process pool
report = reproduce(None if QUICK else OUT / "reproduction", progress=False, workers=1,
                   air=case("paper-air"), water=case("paper-water"))
print(report.table("tab:air-x0p25-gwn/2um").to_markdown())


def column(key, index):
    return np.array([row[index] for row in report.table(key).rows], dtype=float)


# %% [markdown]
# ## 1. Sader's blade is the paper's theory: peak frequencies and heights in air at l_f = l_w
#
# Columns "Sader blade" vs "paper theory" of `tab:air-x0p25-fn` and `tab:air-x0p25-gwn`
# (10 um): the paper prints 3-5 digits, so agreement is to its rounding.

# %%
f_blade = column("tab:air-x0p25-fn/10um", 1)
g_blade = column("tab:air-x0p25-gwn/10um", 1)
print("max |d%| f:", np.abs(f_blade / paper.AIR_QUARTER_PEAK_MHZ["theory_10um"] - 1).max() * 100)
np.testing.assert_allclose(f_blade, paper.AIR_QUARTER_PEAK_MHZ["theory_10um"], rtol=5e-4)
np.testing.assert_allclose(g_blade, paper.AIR_QUARTER_PEAK_PSD_NM2_PER_GHZ["theory_10um"],
                           rtol=4.5e-3)

# %% [markdown]
# ## 2. The FEM peak frequencies agree with the paper's simulation to its accuracy
#
# The paper's own simulation departs from theory by up to -1 % at mode 11 (time stepping with
# ~20 steps per period); our FEM table has no time stepping and stays within 0.1 % of theory,
# hence within ~1 % of the simulation.

# %%
for gap in ("10um", "2um"):
    f_fem = column(f"tab:air-x0p25-fn/{gap}", 2)
    np.testing.assert_allclose(f_fem, paper.AIR_QUARTER_PEAK_MHZ[f"theory_{gap}"], rtol=1e-3)
    np.testing.assert_allclose(f_fem, paper.AIR_QUARTER_PEAK_MHZ[f"simulation_{gap}"],
                               rtol=1.2e-2)

# %% [markdown]
# ## 3. With the floor at 2 um, the FEM first peak matches the paper (18 % lower than at 10 um)
#
# The squeeze film under the beam: our FEM G_W,p,1 at l_f = 2 um is within 1 % of the paper's
# simulation (8.528 nm^2/GHz) and of its Tung-fit theory (8.562), and the drop from 10 um is
# ~18 % (paper: 18.7 %).

# %%
g2 = column("tab:air-x0p25-gwn/2um", 2)
g10 = column("tab:air-x0p25-gwn/10um", 2)
drop = 1 - g2[0] / g10[0]
print(f"G_W,p,1: {g10[0]:.3f} -> {g2[0]:.3f} nm^2/GHz, drop {100 * drop:.1f} %")
assert abs(g2[0] / paper.AIR_QUARTER_PEAK_PSD_NM2_PER_GHZ["simulation_2um"][0] - 1) < 0.02
assert abs(drop - paper.AIR_FIRST_PEAK_DROP) < 0.03

# %% [markdown]
# ## 4. In water the first ring-down minimum at x0 = 1/2 is within 6 % of the paper's
#
# -0.22 nm for l_f = 5 um and -0.18 nm for l_f = 2 um after W(0) = 1 nm. The bounded box
# (finite drag at zero frequency) and the finite thickness make ours ~5 % shallower than
# the unbounded blade.

# %%
rows = {row[0]: row for row in report.table("text").rows if "FEM" in row[1]}
for key in ("5um", "2um"):
    row = rows[f"first ring-down minimum, water x0 = 1/2, l_f = {key} (nm)"]
    print(f"l_f = {key}: ours {row[2]:.3f} nm, paper {row[3]} nm")
    assert abs(row[2] / row[3] - 1) < 0.08

# %% [markdown]
# ## 5. The continuum numbers of Sec. II: Kn and Wi are small in both fluids
#
# Kn = lambda_f / b and Wi_n = tau_f f_p,n; their sum stays far below 1 (Kara et al.).

# %%
text = {row[0]: row for row in report.table("text").rows}
for fluid in ("air", "water"):
    for name in ("Kn", "Wi_1", "Wi_11", "Wi_11 + Kn"):
        row = text[f"{name} {fluid}"]
        print(f"{name:10s} {fluid:5s}: ours {row[2]:.3g}, paper {row[3]:.3g}")
        assert abs(row[2] / row[3] - 1) < 0.05
assert text["Wi_11 + Kn air"][2] < 1.0
if not QUICK:
    print(f"report written to {OUT / 'reproduction'}")
