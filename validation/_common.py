"""Helpers shared by the benchmark scripts in this folder (not part of the package)."""

from __future__ import annotations

import numpy as np


def fem_available(section, box, **discretisation) -> tuple[bool, str]:
    """(usable, reason): does hydrofem.fem solve one small problem with positive Gamma?"""
    try:
        from hydrofem.fem import FEMModel

        g = FEMModel(section, box, **discretisation).gamma(np.array([1.0]))
        if not (np.isfinite(g).all() and g.real[0] > 0 and g.imag[0] > 0):
            return False, f"FEMModel returned {g}"
        return True, "hydrofem.fem.FEMModel"
    except Exception as exc:  # noqa: BLE001 - report why and fall back
        return False, f"{type(exc).__name__}: {exc}"
