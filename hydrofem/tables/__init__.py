"""Tabulated hydrodynamic functions Gamma(Re, floor gap): :mod:`hydrofem.tables.table`
(tables, interpolation, extrapolation, builds) and :mod:`hydrofem.tables.store` (disk cache)."""

from .table import (
    ExtrapolationRange,
    GammaTable,
    GammaTableModel,
    HighReAsymptote,
    LowReAsymptote,
    SectionInfo,
    reynolds_grid,
    reynolds_grid_for,
)

__all__ = [
    "ExtrapolationRange",
    "GammaTable",
    "GammaTableModel",
    "HighReAsymptote",
    "LowReAsymptote",
    "SectionInfo",
    "reynolds_grid",
    "reynolds_grid_for",
]
