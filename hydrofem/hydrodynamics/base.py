"""The one interface every hydrodynamic model answers.

A hydrodynamic model maps the frequency Reynolds number Re = rho_f omega b^2 / (4 mu_f) to the
complex hydrodynamic function Gamma(Re) = Gamma' + i Gamma'' in Sader's (1998) convention:

* time dependence e^{-i omega t};
* hydrodynamic force per unit length on the beam F = (pi/4) rho_f omega^2 b^2 Gamma W, with W the
  displacement amplitude;
* Gamma' is the added-mass factor (Gamma' = 1 for potential flow round a circle of diameter b),
  Gamma'' > 0 is damping.

The spectrum code only ever calls ``model.gamma(reynolds)``, so analytic models (Sader's cylinder
and blade), FEM models and interpolated FEM tables are interchangeable.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np

from .._validation import require_positive_array


@runtime_checkable
class HydrodynamicModel(Protocol):
    """Anything with ``gamma(reynolds) -> complex ndarray`` (same shape as ``reynolds``)."""

    def gamma(self, reynolds) -> np.ndarray:  # pragma: no cover - protocol
        ...


def as_reynolds(reynolds) -> tuple[np.ndarray, bool]:
    """Validate Reynolds numbers (finite, > 0); return (1-D float array, input_was_scalar)."""
    scalar = np.ndim(reynolds) == 0
    return require_positive_array("reynolds", reynolds), scalar
