"""Benchmark: fitting the 11-mode paper spectrum (2e4 bins) with hydrofem.fit_spectrum.

Run: ``python validation/benchmark_fit.py [--quick]``. Targets (issue): 4 free parameters with
an analytic model < 2 s; the floor gap free through a cached Gamma table < 10 s. The full run
uses the paper's FEM table (built once, then loaded from the disk cache); ``--quick`` (and CI)
uses the synthetic squeeze-film table of :mod:`hydrofem.testing`. Best of 3 wall times.
"""

from __future__ import annotations

import time
import warnings

import numpy as np
from _common import is_quick, script_parser

from hydrofem import AIR, FitOptions, fit_spectrum
from hydrofem.fit.model import SpectrumModel
from hydrofem.hydrodynamics import SaderBlade
from hydrofem.report.paper import PAPER_BEAM
from hydrofem.testing import synthetic_gamma_table

K = 32
N_BINS = 20_000


def _draw(model, floor_gap, f, seed=1, flicker=1e-23):
    sm = SpectrumModel(PAPER_BEAM, AIR, model, f, 11, 298.0)
    s = sm({"tension": PAPER_BEAM.tension, "youngs_modulus": PAPER_BEAM.youngs_modulus,
            "x0": 0.25, "scale": 2.0, "background": 2e-28, "flicker": flicker,
            "intrinsic_quality_factor": np.inf, "floor_gap": floor_gap})
    return s * np.random.default_rng(seed).gamma(K, 1.0 / K, size=f.size)


def _time(fn, repeat=3):
    best, out = np.inf, None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def _table(quick):
    if quick:
        return synthetic_gamma_table(PAPER_BEAM.width, PAPER_BEAM.thickness, 10e-6,
                                     np.geomspace(1e-6, 10e-6, 6)), "synthetic table"
    from hydrofem.fem import Rectangle
    from hydrofem.tables import GammaTable, reynolds_grid

    t0 = time.perf_counter()
    table = GammaTable.build(Rectangle(PAPER_BEAM.width, PAPER_BEAM.thickness), 10e-6,
                             [1e-6, 2e-6, 5e-6, 10e-6], reynolds_grid(1e-3, 1e2, 41))
    return table, f"FEM table (build/load {time.perf_counter() - t0:.1f} s)"

FLOOR_GAP_FREE = ("tension", "floor_gap", "scale", "background")


def main():
    args = script_parser(__doc__).parse_args()
    f = np.linspace(1e5, 6e7, N_BINS)
    beam = PAPER_BEAM.__class__(**{**PAPER_BEAM.__dict__, "tension": 5e-6})  # off start
    warnings.simplefilter("ignore")
    p = _draw(SaderBlade(), None, f)
    t, r = _time(lambda: fit_spectrum(f, p, beam, AIR, SaderBlade(), 0.25, n_averages=K,
                                      options=FitOptions(free=("tension", "scale", "background",
                                                               "flicker"))))
    print(f"analytic (Sader blade), 4 free, {N_BINS} bins: {t:.2f} s "
          f"(target < 2 s); tension {r.values['tension']:.5g} +- {r.errors['tension']:.2g} N")
    table, label = _table(is_quick(args))
    p = _draw(table, 2e-6, f, flicker=0.0)
    t, r = _time(lambda: fit_spectrum(f, p, beam, AIR, table, 0.25, n_averages=K,
                                      options=FitOptions(free=FLOOR_GAP_FREE, profile=())))
    print(f"{label}, floor gap free, 4 free, {N_BINS} bins: {t:.2f} s (target < 10 s); "
          f"floor gap {r.values['floor_gap'] * 1e6:.4g} +- {r.errors['floor_gap'] * 1e6:.2g} um")
    t, r = _time(lambda: fit_spectrum(f, p, beam, AIR, table, 0.25, n_averages=K,
                                      options=FitOptions(free=FLOOR_GAP_FREE)), 1)
    print(f"  ... with the floor-gap profile likelihood (13 refits): {t:.2f} s")


if __name__ == "__main__":
    main()
