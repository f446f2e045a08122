"""Tabulated hydrodynamic functions Gamma(Re, floor gap) of a beam cross-section in a box.

A FEM solve of the 2D unsteady Stokes problem is a sparse factorisation per Reynolds number,
while a noise spectrum needs Gamma at thousands of frequencies. :class:`GammaTable` therefore
solves once on a grid of Re (and of floor gaps), caches the result on disk and interpolates;
``GammaTable.at_floor_gap`` gives a :class:`GammaTableModel`, a hydrodynamic model for one
floor gap.

Fluid independence
------------------
In Sader's (1998) normalisation (see :mod:`hydrofem.hydrodynamics.base`),
Gamma = Gamma' + i Gamma'' depends only on the frequency Reynolds number
Re = rho_f omega b^2 / (4 mu_f) and on the *shape* of the geometry, i.e. the ratios
thickness / width, wall_gap / width and floor_gap / width. A table is therefore valid for any
Newtonian fluid (air, water, ...): the fluid only decides which Re a frequency maps to.

Modules
-------
* :mod:`~hydrofem.tables.grid` -- Re grids (:func:`reynolds_grid`, :func:`reynolds_grid_for`)
  and their checks;
* :mod:`~hydrofem.tables.table` -- the tables and the interpolation inside the grid;
* :mod:`~hydrofem.tables.asymptotes` -- the physical extrapolation beyond the Re grid;
* :mod:`~hydrofem.tables.build` -- solving a table in parallel (behind :meth:`GammaTable.build`
  and :meth:`GammaTable.build_gaps`);
* :mod:`~hydrofem.tables.axial` -- Gamma(Re, kappa) over axial wavenumbers
  (:class:`AxialGammaTable`, :meth:`AxialGammaTable.build`) for axial flow;
* :mod:`~hydrofem.tables.prefetch` -- the missing tables of several studies in one pool
  (:func:`prefetch`, :class:`TableRequest`);
* :mod:`~hydrofem.tables.store` -- the stored section description (:class:`SectionInfo`),
  file formats and the per-gap disk cache.
"""

from .asymptotes import ExtrapolationRange, HighReAsymptote, LowReAsymptote
from .axial import AxialGammaTable, AxialGammaTableModel
from .build import BuildResult
from .grid import reynolds_grid, reynolds_grid_for
from .prefetch import TableRequest, prefetch
from .table import GammaTable, GammaTableModel, SectionInfo

__all__ = [
    "TableRequest",
    "prefetch",
    "AxialGammaTable",
    "AxialGammaTableModel",
    "BuildResult",
    "ExtrapolationRange",
    "GammaTable",
    "GammaTableModel",
    "HighReAsymptote",
    "LowReAsymptote",
    "SectionInfo",
    "reynolds_grid",
    "reynolds_grid_for",
]
