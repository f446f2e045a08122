"""The parametrised multimode PSD that :func:`hydrofem.fit_spectrum` fits.

    S(f) = scale * G_W(x0, f; tension, floor_gap, intrinsic_quality_factor, youngs_modulus)
           + background + flicker / f,

with G_W the noise spectrum of paper eq. ``eq:gx`` (:func:`hydrofem.physics.spectrum.modal_psd`):
the
responsivity^2 ``scale`` (1 for a PSD in m^2/Hz; (V/m)^2 for detector volts), a white
detection floor ``background`` and a 1/f background ``flicker`` (PSD x Hz) in the data's units.
Gamma(Re) is evaluated once per floor gap and the beam's modes once per (tension, E, x0), so a
new scale/background/flicker costs one multiply-add over the bins.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

from ..physics.beam import Beam
from ..physics.fluid import Fluid
from ..physics.spectrum import mass_loading, modal_psd
from ..tables import GammaTable
from .parameters import PARAMETERS

__all__ = ["PARAMETERS", "SpectrumModel"]


class SpectrumModel:
    """S(f; parameters) on fixed frequencies (Hz); see the module docstring.

    Parameters
    ----------
    beam, fluid : Beam, Fluid
        Fixed beam and fluid; their values are the defaults of tension and youngs_modulus.
    model : hydrodynamic model or GammaTable
        A model with ``gamma(reynolds)``, or a table: then ``floor_gap`` is a parameter.
    frequencies : ndarray
        f in Hz.
    n_modes : int
        Modes in the sum.
    temperature : float
        K.
    """

    def __init__(self, beam: Beam, fluid: Fluid, model, frequencies, n_modes: int,
                 temperature: float):
        self.beam, self.fluid, self.model = beam, fluid, model
        self.frequencies = np.asarray(frequencies, dtype=float)
        self.omega = 2.0 * np.pi * self.frequencies
        self.n_modes, self.temperature = int(n_modes), float(temperature)
        self.reynolds = fluid.reynolds(self.omega, beam.width)
        self.mass_loading = mass_loading(beam, fluid)
        self.is_table = isinstance(model, GammaTable)
        self._gamma_cache: tuple | None = None
        self._beam_cache: dict = {}

    # ---------------------------------------------------------------- parameter legality
    def legal_names(self) -> tuple[str, ...]:
        """Parameters identifiable with this model (floor_gap only with a table, tension not
        for a cantilever)."""
        names = [n for n in PARAMETERS if n != "floor_gap" or self.is_table]
        if self.beam.is_cantilever:
            names.remove("tension")
        return tuple(names)

    def floor_gap_range(self) -> tuple[float, float]:
        gaps = np.asarray(self.model.floor_gaps)
        return float(gaps.min()), float(gaps.max())

    # ---------------------------------------------------------------- evaluation
    def gamma(self, floor_gap):
        key = floor_gap if self.is_table else None
        if self._gamma_cache is None or self._gamma_cache[0] != key:
            if self.is_table:
                g = self.model.gamma(self.reynolds, floor_gap)
            else:
                g = self.model.gamma(self.reynolds)
            g = np.atleast_1d(np.asarray(g, dtype=complex))
            if not np.all(np.isfinite(g)):
                raise ValueError(f"hydrodynamic model {self.model!r} returned non-finite Gamma")
            self._gamma_cache = (key, g)
        return self._gamma_cache[1]

    def modes(self, tension: float, youngs_modulus: float, x0: float):
        """(omega_n in rad/s, k_n(x0) in N/m, beam) for these values (cached)."""
        key = (tension, youngs_modulus, x0)
        hit = self._beam_cache.get(key)
        if hit is None:
            beam = self.beam_with(tension, youngs_modulus)
            hit = (beam.angular_frequencies(self.n_modes),
                   beam.spring_constants(x0, self.n_modes), beam)
            if len(self._beam_cache) > 64:
                self._beam_cache.clear()
            self._beam_cache[key] = hit
        return hit

    def beam_with(self, tension: float, youngs_modulus: float) -> Beam:
        import dataclasses

        return dataclasses.replace(self.beam, tension=float(tension),
                                   youngs_modulus=float(youngs_modulus))

    def modal_terms(self, values: Mapping) -> np.ndarray:
        """scale * G_W,n(f), shape (n_modes, len(f)), in the data's units."""
        omega_n, k_n, _ = self.modes(values["tension"], values["youngs_modulus"], values["x0"])
        q = values.get("intrinsic_quality_factor")
        terms = modal_psd(self.omega, self.gamma(values.get("floor_gap")), omega_n, k_n,
                          self.mass_loading, self.temperature,
                          intrinsic_quality_factor=None if q is None or math.isinf(q) else q)
        return terms * values["scale"]

    def beam_psd(self, values: Mapping) -> np.ndarray:
        """G_W(f) summed over modes (m^2/Hz), without scale and backgrounds."""
        scale = dict(values, scale=1.0)
        return self.modal_terms(scale).sum(axis=0)

    def background(self, values: Mapping) -> np.ndarray:
        return values["background"] + values["flicker"] / self.frequencies

    def __call__(self, values: Mapping) -> np.ndarray:
        """S(f) in the data's units."""
        return values["scale"] * self.beam_psd(values) + self.background(values)
