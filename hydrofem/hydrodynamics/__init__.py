"""Hydrodynamic models: ``gamma(reynolds) -> complex`` (Sader convention) and a ``width``.

The contract is :class:`HydrodynamicModel` (module :mod:`.base`). Implementations:

* :class:`SaderCylinder`, :class:`SaderBlade` — analytic, unbounded fluid (Sader 1998);
  scale-free (``width`` None).
* :class:`VanEysdenSader` — the blade with axial flow, Gamma(Re, kappa), from van Eysden &
  Sader's (2007) table (``axial_flow``; scale-free).
* ``hydrofem.fem.FEMModel`` — the cross-section in a bounded box, by FEM (``width`` = b in m;
  ``axial_flow``: 2.5D for kappa > 0).
* ``hydrofem.tables.GammaTable.at_floor_gap`` — interpolated FEM tables (``width`` = b in m,
  plus ``reynolds_range``).
"""

from .base import (
    WIDTH_RTOL,
    HydrodynamicModel,
    as_axial_wavenumber,
    as_reynolds,
    broadcast_axial,
    check_width,
    gamma_at,
    shaped_like,
    supports_axial_flow,
)
from .sader import (
    BLADE_FIT_RANGE,
    SaderBlade,
    SaderCylinder,
    gamma_blade,
    gamma_cylinder,
    gamma_cylinder_exact,
    omega_blade,
)
from .ves import VanEysdenSader

__all__ = [
    "HydrodynamicModel",
    "WIDTH_RTOL",
    "as_axial_wavenumber",
    "as_reynolds",
    "broadcast_axial",
    "gamma_at",
    "supports_axial_flow",
    "check_width",
    "shaped_like",
    "SaderBlade",
    "VanEysdenSader",
    "SaderCylinder",
    "gamma_blade",
    "gamma_cylinder",
    "gamma_cylinder_exact",
    "omega_blade",
    "BLADE_FIT_RANGE",
]
