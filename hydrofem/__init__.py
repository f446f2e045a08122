"""hydrofem: thermal (Brownian) multimode dynamics of micro- and nanobeams in viscous fluids.

The public API, in one place (SI units throughout; Sader's e^{-i omega t} convention):

* :class:`Beam` — doubly-clamped tensioned Euler-Bernoulli beam (modes, spring constants).
* :class:`Fluid`, :data:`AIR`, :data:`WATER` — the fluid.
* :mod:`hydrofem.hydrodynamics` — ``SaderCylinder``, ``SaderBlade`` (analytic Gamma).
* :mod:`hydrofem.fem` — cross-section FEM Gamma in a bounded box (NGSolve, imported lazily).
* :func:`noise_spectrum` — eq. ``eq:gx``; :func:`autocorrelation`, :func:`ringdown` — eqs.
  ``eq:noise``, ``eq:auto``.
"""

from importlib.metadata import PackageNotFoundError, version

from .beam import Beam
from .constants import BOLTZMANN
from .fluid import AIR, WATER, Fluid
from .spectrum import Peak, Spectrum, mass_loading, noise_spectrum
from .timedomain import autocorrelation, ringdown, static_compliance

try:
    __version__ = version("hydrofem")
except PackageNotFoundError:  # running from a source tree that is not installed
    __version__ = "0+unknown"

__all__ = [
    "AIR",
    "BOLTZMANN",
    "Beam",
    "Fluid",
    "Peak",
    "Spectrum",
    "WATER",
    "autocorrelation",
    "mass_loading",
    "noise_spectrum",
    "ringdown",
    "static_compliance",
]
