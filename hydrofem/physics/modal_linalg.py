"""Linear algebra of :mod:`hydrofem.physics.modal`: the sine coefficients of eq. (M1), the modal
sums of eq. (M3) as matrix products, and the two parity blocks.

Private (no public API): :mod:`hydrofem.physics.modal` documents the equations.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from .beam import Beam, mode_quadrature


def quadrature(beam: Beam, n_modes: int, n_harmonics: int):
    """Nodes and weights on [0, 1] for eq. (M1): :func:`hydrofem.physics.beam.mode_quadrature`
    with uniform panels of at most half a period of the fastest oscillation (sin(J pi x) times
    phi_N) and the clamps' panels graded for the widest boundary layer (the smallest alpha_n).
    """
    alpha, beta = beam.wavenumbers(n_modes)
    n_uniform = int(np.ceil((n_harmonics * np.pi + beta[-1]) / np.pi)) + 4
    return mode_quadrature(n_uniform, alpha.min())


@lru_cache(maxsize=64)
def sine_coefficients(beam: Beam, n_modes: int, n_harmonics: int) -> np.ndarray:
    """Eq. (M1) for validated arguments, cached (read-only: callers copy or only read)."""
    x, w = quadrature(beam, n_modes, n_harmonics)
    phi = beam.mode_shapes(x, n_modes)
    sines = np.sin(np.pi * np.arange(1, n_harmonics + 1)[:, None] * x[None, :])
    c = 2.0 * (phi * w) @ sines.T
    c.flags.writeable = False
    return c


@lru_cache(maxsize=64)
def pair_coefficients(beam: Beam, n_modes: int, n_harmonics: int) -> np.ndarray:
    """P_j,(nm) = c_nj c_mj / 2 of eq. (M3), shape (J, N^2) (read-only): Gamma_nm = Gamma P."""
    c = sine_coefficients(beam, n_modes, n_harmonics)
    p = np.ascontiguousarray((0.5 * c[:, None, :] * c[None, :, :]).reshape(-1, c.shape[1]).T)
    p.flags.writeable = False
    return p


def modal_sum(g: np.ndarray, pairs: np.ndarray) -> np.ndarray:
    """sum_j P_j,(nm) Gamma(f, kappa_j): Gamma (len(f), J) times P (J, N^2) as two real matrix
    products (BLAS), reshaped to (len(f), N, N)."""
    n = int(round(np.sqrt(pairs.shape[1])))
    out = np.empty((g.shape[0], pairs.shape[1]), dtype=complex)
    out.real = np.ascontiguousarray(g.real) @ pairs
    out.imag = np.ascontiguousarray(g.imag) @ pairs
    return out.reshape(g.shape[0], n, n)


@lru_cache(maxsize=64)
def parity_blocks(beam: Beam, n_modes: int, n_harmonics: int):
    """The two parity classes of eq. (M3), or None if the coefficients do not separate.

    Modes symmetric (odd n) or antisymmetric (even n) about x = 1/2 contain only the harmonics
    of their own parity (c_nj = 0 to round-off otherwise), so Gamma_nm, H^{-1} and H are
    block-diagonal in the two classes. Returns ((mode indices, harmonic indices, P of the
    block), ...) with P as :func:`pair_coefficients`.
    """
    c = sine_coefficients(beam, n_modes, n_harmonics)
    blocks = []
    for parity in (0, 1):
        modes, harmonics = slice(parity, n_modes, 2), slice(parity, n_harmonics, 2)
        others = slice(1 - parity, n_harmonics, 2)
        if parity >= n_modes:
            continue
        if np.abs(c[modes, others]).max(initial=0.0) > 1e-12 * np.abs(c).max():
            return None
        cb = c[modes, harmonics]
        p = np.ascontiguousarray((0.5 * cb[:, None, :] * cb[None, :, :]).reshape(-1,
                                                                                 cb.shape[1]).T)
        p.flags.writeable = False
        blocks.append((modes, harmonics, p))
    return tuple(blocks)


#: Off-parity entries of H^{-1} below this fraction of its largest entry (per frequency) are
#: round-off: :func:`inverse` then inverts the two parity blocks.
_PARITY_RTOL = 1e-12


def inverse(a: np.ndarray) -> np.ndarray:
    """inv of a batch of (N, N) matrices, by parity blocks where the modes decouple.

    Modes of opposite symmetry about x = 1/2 (n odd / even: indices 0, 2, ... / 1, 3, ...) do
    not couple (c_nj = 0 for j of the other parity, eq. M1): their entries of H^{-1} are
    round-off (~1e-15 of the diagonal). Inverting the two blocks then gives H to round-off
    (the neglected entries change H_nn at second order, ~1e-30, and H_nm across the
    parities, itself round-off, becomes 0) for ~1/3 of the flops of the full inverse.
    """
    n = a.shape[-1]
    if n < 2 or a.shape[0] == 0:
        return np.linalg.inv(a)
    odd, even = slice(0, None, 2), slice(1, None, 2)
    scale = np.abs(a).max(axis=(1, 2))
    cross = np.maximum(np.abs(a[:, odd, even]).max(axis=(1, 2)),
                       np.abs(a[:, even, odd]).max(axis=(1, 2)))
    if not np.all(cross <= _PARITY_RTOL * scale):
        return np.linalg.inv(a)
    h = np.zeros_like(a)
    h[:, odd, odd] = np.linalg.inv(a[:, odd, odd])
    h[:, even, even] = np.linalg.inv(a[:, even, even])
    return h
