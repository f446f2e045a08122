"""Reduced model of Gamma(Re, kappa) (hydrofem.fem.reduced) against direct solves, coarse mesh."""

import numpy as np
import pytest

pytest.importorskip("ngsolve")

from hydrofem.fem import Box, FEMModel, Rectangle  # noqa: E402
from hydrofem.fem.stokes import StokesSolver  # noqa: E402

B = 1e-6
COARSE = dict(order=3, max_reynolds=100.0, section_h=0.2, stokes_layer_resolution=2.0)
RE = np.geomspace(1e-1, 1e2, 10)
PROBE = np.sqrt(RE[1:] * RE[:-1])[::3]  # between the table points: not snapshots


def _componentwise(a, b):
    return np.maximum(np.abs((a - b).real) / np.abs(b.real), np.abs((a - b).imag) / np.abs(b.imag))


@pytest.fixture(scope="module")
def model():
    return FEMModel(Rectangle(B, 0.1 * B), Box(2 * B, 1 * B), **COARSE)


def _reference(model, kappa):
    # kappa > 0: the unpinned 2.5D LDL^T with 2 refinement steps has residual ~1e-15 (measured),
    # i.e. the exact discrete Gamma; kappa = 0: uncondensed umfpack (the pinned 2D LDL^T of this
    # P3 mesh leaves a residual of 1.7e-3 that refinement does not reduce: 8.6e-5 in Gamma)
    if kappa > 0:
        return StokesSolver(model.mesh, model.half_width, order=3, refinement=2)
    return StokesSolver(model.mesh, model.half_width, order=3, condense=False,
                        inverse="umfpack", refinement=2)


@pytest.mark.parametrize("kappa", [0.8, pytest.param(0.0, marks=pytest.mark.slow)])
def test_reduced_matches_exact_discrete_solves(model, kappa):
    ref = _reference(model, kappa).gamma(PROBE, kappa)
    reduced = model.reduced_model(RE, axial_wavenumbers=kappa)
    # greedy tolerance 1e-8 on Gamma' and Gamma''; the reduced output error is quadratic in
    # the snapshot error, so 1e-7 (the tables' target) leaves a margin of 10 for the estimate
    # being a change between successive models and not a bound
    assert _componentwise(reduced.gamma(PROBE, kappa), ref).max() < 1e-7
    assert len(reduced.snapshots) < RE.size  # fewer factorisations than table points
    assert reduced.final_check is not None and reduced.final_check[2] <= 1e-7
    # each greedy step checked the model before the snapshot was added; the last check (the
    # final one, at a point that was not a snapshot) met the greedy tolerance itself
    assert reduced.history[-1][3] <= reduced.tol


def test_gamma_table_shapes_and_values(model):
    kappas = np.array([0.8, 2.0, 0.8])
    table = model.gamma_table(PROBE, axial_wavenumbers=kappas)
    assert table.shape == (3, PROBE.size)
    np.testing.assert_array_equal(table[0], table[2])
    ref = _reference(model, 2.0).gamma(PROBE, 2.0)
    assert _componentwise(table[1], ref).max() < 1e-7  # as above


@pytest.mark.parametrize("kwargs, name", [
    (dict(reynolds=RE, axial_wavenumbers=[-1.0]), "axial_wavenumber"),
    (dict(reynolds=RE, axial_wavenumbers=[np.nan]), "axial_wavenumber"),
    (dict(reynolds=[-1.0, 1.0]), "reynolds"),
    (dict(reynolds=[0.0, 1.0]), "reynolds"),
    (dict(reynolds=[np.nan, 1.0]), "reynolds"),
])
def test_gamma_table_rejects_bad_input(model, kwargs, name):
    with pytest.raises(ValueError, match=name):
        model.gamma_table(**kwargs)


def test_reduced_model_rejects_mixed_spaces(model):
    with pytest.raises(ValueError, match="axial_wavenumber"):
        model.reduced_model(RE, axial_wavenumbers=[0.0, 1.0])


@pytest.mark.slow
def test_default_table_build_is_the_reduced_model(tmp_path, monkeypatch):
    # GammaTable.build (default factory = ReducedTableFEMModel) tabulates each gap from one
    # reduced model. Reference: the direct build (model_factory=FEMModel) with umfpack (the
    # pinned 2D LDL^T of this P3 mesh is off by 8.6e-5 at Re 0.1: residual 1.7e-3, see
    # _reference); tolerance as above.
    from hydrofem.fem import FEMModel, ReducedTableFEMModel
    from hydrofem.tables import GammaTable

    monkeypatch.setenv("HYDROFEM_CACHE_DIR", str(tmp_path))
    section, re = Rectangle(B, 0.1 * B), np.geomspace(1e-1, 1e2, 6)
    common = dict(workers=1, progress=False, **COARSE, inverse="umfpack")
    reduced = GammaTable.build(section, 2 * B, [1 * B], re,
                               model_factory=ReducedTableFEMModel, **common)
    direct = GammaTable.build(section, 2 * B, [1 * B], re, model_factory=FEMModel, **common)
    default = GammaTable.build(section, 2 * B, [1 * B], re, **common)  # a cache hit
    assert _componentwise(reduced.values, direct.values).max() < 1e-7
    assert reduced.model == default.model == "hydrofem.fem.model.ReducedTableFEMModel"
    np.testing.assert_array_equal(default.values, reduced.values)
    assert direct.model == "hydrofem.fem.model.FEMModel"
    assert len(list(tmp_path.glob("gamma_*.nc"))) == 2


def test_reduced_table_falls_back_to_direct_solves(monkeypatch):
    # a 2D greedy that does not converge (SolverError) must not lose the floor gap: the
    # default table factory then solves directly, and says so
    from hydrofem.errors import SolverError
    from hydrofem.fem import ReducedTableFEMModel

    table_model = ReducedTableFEMModel(Rectangle(B, 0.1 * B), Box(2 * B, 1 * B), **COARSE)

    def no_convergence(*args, **kwargs):
        raise SolverError("the reduced model did not reach tol = 1e-08 with 60 snapshots")

    monkeypatch.setattr(table_model._model, "gamma_table", no_convergence)
    re = RE[:3]
    with pytest.warns(RuntimeWarning, match="direct solves"):
        got = table_model.gamma_table(re)
    # the same direct solves again (refactorised: round-off only)
    np.testing.assert_allclose(got, table_model._model.gamma(re), rtol=1e-12)


def test_default_table_factory_has_axial_flow():
    # the default factory serves the axial studies too ("diagonal"/"full" need axial_flow)
    from hydrofem.hydrodynamics.base import supports_axial_flow
    from hydrofem.tables.build import fem_model_factory

    model = fem_model_factory(Rectangle(B, 0.1 * B), Box(2 * B, 1 * B), **COARSE)
    assert supports_axial_flow(model)
    g = model.gamma(RE[:2], axial_wavenumber=0.8)
    np.testing.assert_allclose(g, model._model.gamma(RE[:2], axial_wavenumber=0.8), rtol=1e-12)
