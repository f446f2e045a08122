"""The one-line physical explanations of the reproduction report, with computed numbers.

Every number a note quotes is computed here from the results (or from the paper's own printed
columns, :mod:`hydrofem.report.paper`), so a note cannot go stale when the model or the
discretisation changes.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..hydrodynamics import SaderBlade
from ..spectrum import mass_loading
from ..units import HZ_TO_MHZ, M_TO_NM, M_TO_UM
from . import paper
from .summary import first_minimum, rel_percent

#: Time step of the paper's simulation in units of tau_1 (Sec. III: Delta t = tau_1 / 320).
PAPER_STEPS_PER_TAU1 = 320

TAIL = ("Ring-down tail: in an unbounded 2D fluid Gamma'' ~ 1/(Re ln Re) as Re -> 0 (Stokes "
        "paradox), giving a slow algebraic tail; a bounded box has a finite zero-frequency "
        "drag, so the FEM ring-down decays exponentially at long times.")
TUNG = ("l_f = 2 um: the paper's theory column uses the near-wall fit of Tung et al. (2008), "
        "whose coefficients we do not have; it is shown as published and not recomputed.")
FLOOR = ("A closer floor adds squeeze-film damping at low frequency (Gamma'' grows "
         "~ (b/l_f)^3 / Re); the higher modes, with thinner Stokes layers, hardly feel it.")


def _span(values, spec: str = "{:+.1f}") -> str:
    values = [v for v in values if v is not None and np.isfinite(v)]
    lo, hi = min(values), max(values)
    return spec.format(lo) if spec.format(lo) == spec.format(hi) else \
        f"{spec.format(lo)} ... {spec.format(hi)}"


@dataclass(frozen=True)
class Notes:
    """The notes of the report (plain strings), computed from the air and water results."""

    thickness: str
    high_modes: str
    window: str
    fluid_peak: str
    fluid_fem: str
    fn_kn: str
    minimum: str
    tung: str = TUNG
    floor: str = FLOOR
    tail: str = TAIL

    @classmethod
    def compute(cls, air, water) -> Notes:
        """The notes for the paper's air (x0 = 1/4) and water (x0 = 1/2, 1/4) results."""
        return cls(thickness=_thickness(air), high_modes=_high_modes(air), window=_window(),
                   fluid_peak=_fluid_peak(water), fluid_fem=_fluid_fem(air, water),
                   fn_kn=_fn_kn(), minimum=_minimum(water))


def _thickness(air) -> str:
    """Gamma of the real section in the box against the h = 0 blade at the air peaks."""
    case, far = air.case, max(air.floor_gaps)
    blade_peaks = air.blade[0.25].peaks
    f = np.array([p.frequency for p in blade_peaks])
    re = case.fluid.reynolds(2 * np.pi * f, case.beam.width)
    fem, blade = air.table.gamma(re, far), SaderBlade().gamma(re)
    d_real = 100 * (fem.real / blade.real - 1)
    d_imag = 100 * (fem.imag / blade.imag - 1)
    fem_peaks = air.fem[(far, 0.25)].peaks
    d_psd = [rel_percent(p.psd, q.psd) for p, q in zip(fem_peaks, blade_peaks, strict=True)]
    d_f = [rel_percent(p.frequency, q.frequency) for p, q in zip(fem_peaks, blade_peaks,
                                                                 strict=True)]
    return (f"FEM vs blade: the real section (h/b = {case.beam.thickness / case.beam.width:.3f}) "
            f"in the box changes Gamma' by {_span(d_real)} % and Gamma'' by {_span(d_imag)} % "
            f"at the Re of the {f.size} air peaks (l_f = {far * M_TO_UM:g} um; "
            f"validation/nb_fem_convergence.py), so the FEM peaks differ from the "
            f"zero-thickness blade's by {_span(d_psd)} % in G_W,p and by "
            f"{_span(d_f, '{:+.2f}')} % in f_p.")


def _high_modes(air) -> str:
    theory = paper.AIR_QUARTER_PEAK_MHZ["theory_10um"]
    sim = paper.AIR_QUARTER_PEAK_MHZ["simulation_10um"]
    d = [rel_percent(s, t) for s, t in zip(sim[7:], theory[7:], strict=True)]
    fn = air.case.beam.natural_frequencies(11)
    steps = PAPER_STEPS_PER_TAU1 * fn[0] / fn[10]
    return (f"Modes 8-11: the paper's 3D simulation lies {_span(d, '{:+.2f}')} % off its theory "
            f"in f_p (its time step tau_1/{PAPER_STEPS_PER_TAU1} gives {steps:.0f} steps per "
            f"period of mode 11); our spectra have no time stepping, so they follow theory there "
            f"and the difference to the simulation column is numerical, not physical.")


def _window() -> str:
    theory = paper.AIR_QUARTER_PEAK_PSD_NM2_PER_GHZ["theory_10um"][0]
    sim = paper.AIR_QUARTER_PEAK_PSD_NM2_PER_GHZ["simulation_10um"][0]
    return (f"The paper's simulation ran for 40 tau_1 only; its first-mode G_W,p is "
            f"{rel_percent(sim, theory):+.1f} % off its theory for that reason (stated in the "
            f"paper), which our closed-form spectrum does not share.")


def _fluid_peak(water) -> str:
    blade = water.blade[0.25]
    own = blade.spectrum._own_peak(0)[0]
    return (f"f_p,1 is the first maximum of the total spectrum at x0 = 1/4 (in water the "
            f"overlapping mode 2 pulls it up from {own * HZ_TO_MHZ:.3f} MHz, the maximum of mode "
            f"1's own term, to {blade.peaks[0].frequency * HZ_TO_MHZ:.3f} MHz); delta_s,1 = "
            f"sqrt(nu / omega_p,1) at the blade's f_p,1.")


def _fluid_fem(air, water) -> str:
    d = {}
    for name, res in (("air", air), ("water", water)):
        far = max(res.floor_gaps)
        d[name] = rel_percent(res.peak(far, 0.25, 1).frequency, res.peak(None, 0.25, 1).frequency)
    t0_air = mass_loading(air.case.beam, air.case.fluid)
    t0_water = mass_loading(water.case.beam, water.case.fluid)
    return (f"FEM vs blade, f_p,1: the real thickness and the walls add mass loading (Gamma' up), "
            f"which moves f_p,1 by {d['water']:+.2f} % in water (T0 = {t0_water:.3g}) but only by "
            f"{d['air']:+.3f} % in air (T0 = {t0_air:.2g}).")


def _fn_kn() -> str:
    d = [rel_percent(s, t) for s, t in zip(paper.NATURAL_FREQUENCIES_SIMULATION_MHZ,
                                           paper.NATURAL_FREQUENCIES_MHZ, strict=True)]
    return (f"inf: x0 is a node of the mode. The paper's 3D solid-mechanics column (s) lies "
            f"{_span(d, '{:+.2f}')} % off its theory (its beam mesh); ours is the exact "
            f"Euler-Bernoulli theory.")


def _minimum(water) -> str:
    far = max(water.floor_gaps)
    _, w_blade = first_minimum(water.times, water.blade[0.5].ringdown)
    _, w_fem = first_minimum(water.times, water.fem[(far, 0.5)].ringdown)
    ref = paper.WATER_FIRST_MINIMUM_NM[f"{far * M_TO_UM:g}um"]
    if w_blade is None or w_fem is None:
        return "No negative first minimum in one of the ring-downs. " + TAIL
    return (f"The unbounded blade's first minimum is {w_blade * M_TO_NM:.3f} nm "
            f"({rel_percent(w_blade * M_TO_NM, ref):+.0f} % off the paper's {ref} nm); the real "
            f"section in the closed box (l_f = {far * M_TO_UM:g} um) has more added mass and "
            f"damping, so its first minimum, {w_fem * M_TO_NM:.3f} nm, is "
            f"{100 * (1 - w_fem / w_blade):.0f} % shallower. " + TAIL)
