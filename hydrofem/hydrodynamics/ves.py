"""van Eysden & Sader (2007): Gamma(Re, kappa) of the blade with axial flow, from their table.

J. W. M. van Eysden and J. E. Sader, "Frequency response of cantilever beams immersed in
viscous fluids with applications to the atomic force microscope: Arbitrary mode order",
J. Appl. Phys. 101, 044908 (2007), tabulated the hydrodynamic function of a zero-thickness
blade of width b in unbounded fluid deflecting as W e^{ikx} along its axis, for
kappa = k b = 0 ... 20 and log10 Re_ves = -4 ... 4, with **Re_ves = rho omega b^2 / mu = 4 Re**
(Re = rho omega b^2 / (4 mu) is Sader's and this package's). Their kappa = 0 column is Sader's
(1998) blade (agreement ~1e-4 in ``|Gamma|``, tests/test_hydrodynamics.py).

Data: ``data/van_eysden_sader_2007.csv``, copied unchanged from the transcription in the public
repository MicrosystemsLab/PiezoD (``matlab/PiezoD/cantileverPiezoelectric.m``, arrays
``tau_lookup_real``/``tau_lookup_imag``; MIT or Apache-2.0). One entry is corrected here:
Gamma'' at log10 Re_ves = 2.5, kappa = 0.25 reads 1.32283 where its neighbours in kappa read
0.3293 and 0.3053; the kappa-ratio of the rows above and below (0.9787, 0.9815) predicts
0.3227, i.e. 0.32283 with a spurious leading "1" (a transcription slip), and an independent 2.5D
FEM of a thin plate gives 0.323 there (validation/van_eysden_sader.py). The model uses 0.32283
(:data:`CORRECTIONS`).

Interpolation: tensor-product cubic splines of log Gamma' and log Gamma'' in (log10 Re,
t = log(kappa + 1/8)). Accuracy: the table's own ~1e-4 (its kappa = 0 column vs Sader's blade)
plus interpolation; removing every other point (leave-one-out, i.e. twice the spacing) gives
<= 3 % in Re and <= 1 % in kappa for kappa >= 0.5, so the full-grid interpolant is expected
within a few 1e-3 there (cubic: error / 16 at half the spacing); for 0 < kappa < 0.5 at
Re_ves < 1, where Gamma varies logarithmically with kappa (the Stokes paradox of kappa = 0),
expect up to a few %. Outside the table (Re_ves < 1e-4 or > 1e4, kappa > 20) it raises.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from pathlib import Path
from typing import ClassVar

import numpy as np

from .base import broadcast_axial

DATA_FILE = Path(__file__).resolve().parent / "data" / "van_eysden_sader_2007.csv"
#: (log10 Re_ves, kappa) -> corrected Gamma'' (see the module docstring).
CORRECTIONS = {(2.5, 0.25): 0.32283}
#: Offset of the interpolation coordinate t = log(kappa + KAPPA_OFFSET).
KAPPA_OFFSET = 0.125


def load_table(corrected: bool = True):
    """The table as (log10 Re_ves (17,), kappa (12,), Gamma (17, 12) complex).

    Parameters
    ----------
    corrected : bool
        Apply :data:`CORRECTIONS` (default True); False returns the source's values unchanged.
    """
    data = np.loadtxt(DATA_FILE, delimiter=",", comments="#", skiprows=_header_rows())
    lre, kappa = np.unique(data[:, 0]), np.unique(data[:, 1])
    gamma = (data[:, 2] + 1j * data[:, 3]).reshape(len(lre), len(kappa))
    if corrected:
        for (x, k), value in CORRECTIONS.items():
            i, j = int(np.flatnonzero(lre == x)[0]), int(np.flatnonzero(kappa == k)[0])
            gamma[i, j] = gamma[i, j].real + 1j * value
    return lre, kappa, gamma


def _header_rows() -> int:
    with open(DATA_FILE) as fh:
        return sum(1 for line in fh if line.startswith("#")) + 1  # comments + column names


@functools.cache
def _splines():
    from scipy.interpolate import RectBivariateSpline

    lre, kappa, gamma = load_table()
    t = np.log(kappa + KAPPA_OFFSET)
    return tuple(RectBivariateSpline(lre, t, np.log(part), kx=3, ky=3, s=0)
                 for part in (gamma.real, gamma.imag)), (lre[0], lre[-1], kappa[-1])


@dataclass(frozen=True)
class VanEysdenSader:
    """Blade of width b in unbounded fluid with axial flow: van Eysden & Sader (2007), table.

    A hydrodynamic model (:mod:`.base`) with the ``axial_flow`` capability; scale-free
    (``width`` None). Accuracy and the data's source: module docstring.
    """

    name: str = "van-eysden-sader"
    width: ClassVar[None] = None
    axial_flow: ClassVar[bool] = True
    #: Sader's Re covered by the table (Re_ves = 4 Re from 1e-4 to 1e4).
    reynolds_range: ClassVar[tuple[float, float]] = (0.25e-4, 0.25e4)
    #: kappa covered by the table.
    axial_wavenumber_range: ClassVar[tuple[float, float]] = (0.0, 20.0)

    def gamma(self, reynolds, axial_wavenumber=0.0):
        """Gamma(Re, kappa), interpolated in the table.

        Parameters
        ----------
        reynolds : float or array_like
            Sader's Re = rho omega b^2 / (4 mu), 2.5e-5 <= Re <= 2.5e3.
        axial_wavenumber : float or array_like
            kappa = k b, 0 <= kappa <= 20 (default 0: Sader's blade); broadcast against
            ``reynolds``.

        Returns
        -------
        complex or ndarray of complex
            Of the broadcast shape.

        Raises
        ------
        ValueError
            Re or kappa invalid or outside the table (naming ``reynolds`` or
            ``axial_wavenumber``).
        """
        re, kappa, shape = broadcast_axial(reynolds, axial_wavenumber)
        (sr, si), (lo, hi, kmax) = _splines()
        x = np.log10(4.0 * re)
        eps = 1e-12
        if np.any((x < lo - eps) | (x > hi + eps)):
            raise ValueError(
                f"reynolds must lie in {self.reynolds_range} (Sader's Re; the table's "
                f"Re_ves = 4 Re spans 1e-4 ... 1e4), got {re.min():.3g} ... {re.max():.3g}")
        if np.any(kappa > kmax):
            raise ValueError(
                f"axial_wavenumber must lie in [0, {kmax:g}] (the table), got {kappa.max():g}")
        t = np.log(kappa + KAPPA_OFFSET)
        out = np.exp(sr(x, t, grid=False)) + 1j * np.exp(si(x, t, grid=False))
        return out.reshape(shape)[()] if shape == () else out.reshape(shape)
