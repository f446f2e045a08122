"""Reduced model of Gamma(Re) (hydrofem.fem.reduced) against direct solves on a coarse mesh."""

import numpy as np
import pytest

pytest.importorskip("ngsolve")

from hydrofem.fem import Box, FEMModel, Rectangle  # noqa: E402
from hydrofem.fem.stokes import StokesSolver  # noqa: E402

B = 1e-6
COARSE = dict(order=3, max_reynolds=100.0, section_h=0.2, stokes_layer_resolution=2.0)
RE = np.geomspace(1e-1, 1e2, 10)


def _componentwise(a, b):
    return np.maximum(np.abs((a - b).real) / np.abs(b.real), np.abs((a - b).imag) / np.abs(b.imag))


@pytest.fixture(scope="module")
def model():
    return FEMModel(Rectangle(B, 0.1 * B), Box(2 * B, 1 * B), **COARSE)


@pytest.mark.parametrize("kappa", [0.0, pytest.param(0.8, marks=pytest.mark.slow)])
def test_reduced_matches_exact_discrete_solves(model, kappa):
    # reference: uncondensed umfpack solves with refinement, the exact discrete Gamma to ~1e-12
    ref_solver = StokesSolver(model.mesh, model.half_width, order=3, condense=False,
                              inverse="umfpack", refinement=2)
    probe = np.sqrt(RE[1:] * RE[:-1])[::3]  # between the table points: not snapshot shifts
    ref = ref_solver.gamma(probe, kappa)
    reduced = model.reduced_model(RE, axial_wavenumber=kappa)
    # greedy tolerance 1e-8 on Gamma' and Gamma''; the reduced output error is quadratic in
    # the snapshot error, so 1e-7 (the tables' target) leaves a margin of 10 for the estimate
    # being a change between successive models and not a bound
    assert _componentwise(reduced.gamma(probe), ref).max() < 1e-7
    assert len(reduced.shifts) < RE.size  # fewer factorisations than table points
    # the default (condensed LDL^T) direct solve agrees to its round-off
    direct = model.gamma(probe, kappa)
    assert _componentwise(model.gamma_table(probe, axial_wavenumber=kappa), direct).max() < 1e-5


def test_reduced_model_rejects_bad_input(model):
    with pytest.raises(ValueError, match="axial_wavenumber"):
        model.reduced_model(RE, axial_wavenumber=[0.0, 1.0])
    with pytest.raises(ValueError, match="axial_wavenumber"):
        model.reduced_model(RE, axial_wavenumber=-1.0)
    with pytest.raises(ValueError, match="reynolds"):
        model.gamma_table([-1.0, 1.0])


def test_opt_in_table_build_with_the_reduced_model(tmp_path, monkeypatch):
    # GammaTable.build(model_factory=ReducedTableFEMModel) tabulates each gap from one reduced
    # model; it agrees with the default (direct) build to the direct solve's round-off (1e-5,
    # as above), and its cache entries are its own (another factory identity in the key)
    from hydrofem.fem.reduced import ReducedTableFEMModel
    from hydrofem.tables import GammaTable

    monkeypatch.setenv("HYDROFEM_CACHE_DIR", str(tmp_path))
    section, re = Rectangle(B, 0.1 * B), np.geomspace(1e-1, 1e2, 6)
    common = dict(workers=1, progress=False, **COARSE)
    reduced = GammaTable.build(section, 2 * B, [1 * B], re,
                               model_factory=ReducedTableFEMModel, **common)
    direct = GammaTable.build(section, 2 * B, [1 * B], re, **common)
    assert _componentwise(reduced.values, direct.values).max() < 1e-5
    assert reduced.model.endswith("ReducedTableFEMModel") and direct.model == "hydrofem.fem.FEMModel"
    assert len(list(tmp_path.glob("gamma_*.nc"))) == 2
