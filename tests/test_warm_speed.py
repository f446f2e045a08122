"""The fast paths of the warm report: parity blocks and shared H of the coupled spectrum, lazy
imports, figures drawn in worker processes (each against the plain computation)."""

import dataclasses
import subprocess
import sys

import numpy as np

from hydrofem import AIR, WATER
from hydrofem.hydrodynamics import VanEysdenSader
from hydrofem.physics.modal import _coupled_response, coupled_spectrum, modal_gamma, response_matrix
from hydrofem.report.paper import PAPER_BEAM as BEAM

F = np.geomspace(1e5, 6e7, 1500)


def test_parity_blocks_give_the_full_response():
    # H from the two parity blocks against the inverse of the whole (N, N) matrix of eq. M4 with
    # Gamma_nm of eq. M3 (whose cross-parity entries are round-off, ~1e-15 of the diagonal)
    for fluid in (AIR, WATER):
        full = response_matrix(BEAM, fluid, F, modal_gamma(BEAM, fluid, VanEysdenSader(), F,
                                                           11, 64))
        blocks = _coupled_response(BEAM, fluid, VanEysdenSader(), F, 11, 64)
        scale = np.abs(full).max(axis=(1, 2))[:, None, None]
        assert np.max(np.abs(blocks - full) / scale) < 1e-13
        n = np.arange(11)
        cross = (n[:, None] + n[None, :]) % 2 == 1
        assert np.all(blocks[:, cross] == 0.0)  # the parities do not couple


@dataclasses.dataclass(frozen=True, eq=False)
class FrozenVES:
    """An immutable axial model (as the tables): its H on a large grid may be shared."""

    axial_flow = True
    width = None

    def gamma(self, reynolds, axial_wavenumber=0.0):
        return VanEysdenSader().gamma(reynolds, axial_wavenumber=axial_wavenumber)


class MutableVES:
    """The same model as a plain class (its Gamma could change between calls)."""

    axial_flow = True
    width = None

    def gamma(self, reynolds, axial_wavenumber=0.0):
        return VanEysdenSader().gamma(reynolds, axial_wavenumber=axial_wavenumber)


def test_response_shared_between_positions_only_for_immutable_models():
    frozen = FrozenVES()
    a = coupled_spectrum(BEAM, AIR, frozen, 0.25, F, 11, 64)
    b = coupled_spectrum(BEAM, AIR, frozen, 0.5, F, 11, 64)
    assert a._response(F) is b._response(F)  # one H for both positions
    assert not a._response(F).flags.writeable
    mutable = MutableVES()  # not a frozen dataclass: computed each time
    c = coupled_spectrum(BEAM, AIR, mutable, 0.25, F, 11, 64)
    assert c._response(F) is not c._response(F)
    # and the shared H gives the spectrum of the unshared computation
    assert np.array_equal(a.psd, coupled_spectrum(BEAM, AIR, mutable, 0.25, F, 11, 64).psd)


def test_package_import_leaves_the_fit_stack_unloaded():
    code = ("import sys, hydrofem; assert 'hydrofem.fit' not in sys.modules; "
            "assert 'scipy.stats' not in sys.modules; f = hydrofem.fit_spectrum; "
            "assert 'hydrofem.fit' in sys.modules and callable(f)")
    subprocess.run([sys.executable, "-c", code], check=True)
