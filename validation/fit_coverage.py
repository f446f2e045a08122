"""Full-size coverage study of hydrofem.fit_spectrum (the CI test is a reduced version).

Run: ``python validation/fit_coverage.py [--quick]``. The paper's beam in air at x0 = 1/4,
K = 32, free tension, scale, background (Sader blade, 1000 draws on 4000 bins) and with the
floor gap free through a synthetic squeeze-film table (400 draws). Prints the 1-sigma coverage
of each parameter, its binomial standard error sqrt(p (1 - p) / N), and the mean pull (bias in
units of sigma, SE 1/sqrt(N)).
"""

from __future__ import annotations

import warnings

import numpy as np
from _common import is_quick, script_parser

from hydrofem import AIR
from hydrofem.hydrodynamics import SaderBlade
from hydrofem.report.paper import PAPER_BEAM
from hydrofem.testing import fit_pulls, synthetic_gamma_table


def _report(title, pulls):
    print(title)
    for n, v in pulls.items():
        c = float(np.mean(np.abs(v) <= 1.0))
        print(f"  {n:<12} coverage {100 * c:5.1f} % +- {100 * np.sqrt(c * (1 - c) / v.size):.1f}"
              f"  bias {np.mean(v):+.3f} +- {1 / np.sqrt(v.size):.3f} sigma  "
              f"pull sd {np.std(v, ddof=1):.3f}")


def main():
    quick = is_quick(script_parser(__doc__).parse_args())
    warnings.simplefilter("ignore")
    n_air, n_gap = (100, 40) if quick else (1000, 400)
    f = np.linspace(2e5, 2.5e7, 1000 if quick else 4000)
    truth = {"scale": 2.0, "background": 2e-28}
    _report(f"air, Sader blade, {n_air} draws, {f.size} bins",
            fit_pulls(PAPER_BEAM, AIR, SaderBlade(), 0.25, f, truth,
                      ("tension", "scale", "background"), n_air))
    table = synthetic_gamma_table(PAPER_BEAM.width, PAPER_BEAM.thickness, 10e-6,
                                  np.geomspace(1e-6, 8e-6, 5))
    _report(f"air, synthetic table, floor gap 1.2 um free, {n_gap} draws",
            fit_pulls(PAPER_BEAM, AIR, table, 0.25, f, dict(truth, floor_gap=1.2e-6),
                      ("tension", "floor_gap", "scale", "background"), n_gap))


if __name__ == "__main__":
    main()
