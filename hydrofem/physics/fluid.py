"""The viscous fluid around the beam.

Values of the presets are those of the paper (Barbish & Paul, Table ``tab:fluid-prop`` and
Sec. II for the molecular scales).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..utils.validation import require_positive, require_positive_array


@dataclass(frozen=True)
class Fluid:
    """A Newtonian, incompressible fluid.

    Parameters
    ----------
    density : float
        Mass density rho_f in kg/m^3 (> 0).
    viscosity : float
        Dynamic viscosity mu_f in Pa s = kg/(m s) (> 0).
    name : str, optional
        Label used in reports and plots.
    mean_free_path : float, optional
        Molecular mean free path lambda_f in m, used only by the continuum-validity diagnostics
        (Knudsen number, paper Sec. II). ``None`` if unknown.
    relaxation_time : float, optional
        Molecular relaxation time tau_f in s, used only by the diagnostics (Weissenberg number,
        paper Sec. II). ``None`` if unknown.
    """

    density: float
    viscosity: float
    name: str = ""
    mean_free_path: float | None = None
    relaxation_time: float | None = None

    def __post_init__(self):
        object.__setattr__(self, "density", require_positive("density", self.density, "kg/m^3"))
        object.__setattr__(self, "viscosity", require_positive("viscosity", self.viscosity, "Pa s"))
        if self.mean_free_path is not None:
            object.__setattr__(
                self, "mean_free_path", require_positive("mean_free_path", self.mean_free_path, "m")
            )
        if self.relaxation_time is not None:
            object.__setattr__(
                self,
                "relaxation_time",
                require_positive("relaxation_time", self.relaxation_time, "s"),
            )

    @property
    def kinematic_viscosity(self) -> float:
        """nu_f = mu_f / rho_f in m^2/s."""
        return self.viscosity / self.density

    def reynolds(self, omega, width):
        """Frequency Reynolds number Re = rho_f omega b^2 / (4 mu_f) (Sader 1998; paper Sec. III).

        Parameters
        ----------
        omega : float or array_like
            Angular frequency in rad/s (> 0).
        width : float
            Beam width b in m (> 0).
        """
        w = require_positive("width", width, "m")
        om = require_positive_array("omega", omega, "rad/s")
        re = self.density * om * w**2 / (4.0 * self.viscosity)
        return re if np.ndim(omega) else float(re[0])

    def omega_from_reynolds(self, reynolds, width):
        """Inverse of :meth:`reynolds`: omega = 4 mu_f Re / (rho_f b^2) in rad/s."""
        w = require_positive("width", width, "m")
        re = require_positive_array("reynolds", reynolds)
        om = 4.0 * self.viscosity * re / (self.density * w**2)
        return om if np.ndim(reynolds) else float(om[0])

    def stokes_length(self, omega):
        """Stokes (unsteady boundary-layer) length delta_s = sqrt(nu_f / omega) in m (paper II).

        Parameters
        ----------
        omega : float or array_like
            Angular frequency in rad/s (> 0).
        """
        om = require_positive_array("omega", omega, "rad/s")
        d = np.sqrt(self.kinematic_viscosity / om)
        return d if np.ndim(omega) else float(d[0])


#: Air at room conditions, paper Table ``tab:fluid-prop``; lambda_f ~ 100 nm and
#: tau_f ~ 0.8 ns from paper Sec. II.
AIR = Fluid(density=1.23, viscosity=1.79e-5, name="air", mean_free_path=100e-9,
            relaxation_time=0.8e-9)

#: Water at room temperature, paper Table ``tab:fluid-prop``; lambda_f ~ 0.3 nm (molecular
#: diameter) and tau_f ~ 1 ps from paper Sec. II.
WATER = Fluid(density=997.8, viscosity=9.53e-4, name="water", mean_free_path=0.3e-9,
              relaxation_time=1e-12)
