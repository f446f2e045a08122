"""Benchmark: the 11-mode noise spectrum on 1e5 frequencies, peaks, and the time domain.

Run: ``python validation/benchmark_spectrum.py``. Prints best-of-N wall times measured side by side
in one run (the machines are noisy; compare ratios, not absolute numbers across runs).
"""

from __future__ import annotations

import time

import numpy as np

from hydrofem import AIR, WATER, autocorrelation, noise_spectrum
from hydrofem.hydrodynamics import SaderBlade
from hydrofem.hydrodynamics.sader import gamma_cylinder, gamma_cylinder_exact
from hydrofem.report.paper import PAPER_BEAM


def best_of(fn, repeat=7):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def main():
    f = np.geomspace(1e5, 6e7, 100_000)
    re = AIR.reynolds(2 * np.pi * f, PAPER_BEAM.width)
    model = SaderBlade()
    rows = [
        ("Gamma_c, Bessel kve, 1e5 Re", best_of(lambda: gamma_cylinder_exact(re))),
        ("Gamma_c, Chebyshev fast path, 1e5 Re", best_of(lambda: gamma_cylinder(re))),
        ("noise_spectrum, 11 modes x 1e5 f (air)",
         best_of(lambda: noise_spectrum(PAPER_BEAM, AIR, model, 0.25, f))),
        ("Spectrum.peaks(), 11 modes (air)",
         best_of(lambda: noise_spectrum(PAPER_BEAM, AIR, model, 0.25, f[:10]).peaks(), 3)),
    ]
    t = np.linspace(0, 40 / PAPER_BEAM.natural_frequencies(1)[0], 2001)
    for fluid in (AIR, WATER):
        rows.append((f"autocorrelation, 2001 times ({fluid.name})",
                     best_of(lambda fluid=fluid: autocorrelation(PAPER_BEAM, fluid, model, 0.25, t),
                             3)))
    width = max(len(r[0]) for r in rows)
    print(f"{'task':<{width}}  best time")
    for name, seconds in rows:
        print(f"{name:<{width}}  {seconds * 1e3:9.1f} ms")


if __name__ == "__main__":
    main()
