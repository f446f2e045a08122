"""Hydrodynamic models: anything with ``gamma(reynolds) -> complex ndarray`` (Sader convention).

* :class:`SaderCylinder`, :class:`SaderBlade` — analytic, unbounded fluid (Sader 1998).
* ``hydrofem.fem.FEMModel`` — the cross-section in a bounded box, by FEM.
* ``hydrofem.tables.GammaTable.at_floor_gap`` — interpolated FEM tables.
"""

from .base import HydrodynamicModel, as_reynolds
from .sader import (
    BLADE_FIT_RANGE,
    SaderBlade,
    SaderCylinder,
    gamma_blade,
    gamma_cylinder,
    omega_blade,
)

__all__ = [
    "HydrodynamicModel",
    "as_reynolds",
    "SaderBlade",
    "SaderCylinder",
    "gamma_blade",
    "gamma_cylinder",
    "omega_blade",
    "BLADE_FIT_RANGE",
]
