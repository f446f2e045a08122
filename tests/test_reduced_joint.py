"""Joint (Re, kappa) reduced model (hydrofem.fem.reduced_joint) vs direct solves, coarse mesh."""

import numpy as np
import pytest

pytest.importorskip("ngsolve")

from hydrofem.fem import Box, FEMModel, Rectangle  # noqa: E402
from hydrofem.fem.reduced_joint import JointReducedModel  # noqa: E402

B = 1e-6
COARSE = dict(order=3, max_reynolds=100.0, section_h=0.2, stokes_layer_resolution=2.0)
RE = np.geomspace(1.0, 1e2, 5)
KAPPAS = np.array([0.2, 2.0])
TOL = 1e-6  # the axial tables' tolerance (hydrofem.tables.axial.AXIAL_TABLE_TOL)


def _componentwise(a, b):
    return np.maximum(np.abs((a - b).real) / np.abs(b.real), np.abs((a - b).imag) / np.abs(b.imag))


@pytest.fixture(scope="module")
def model():
    return FEMModel(Rectangle(B, 0.1 * B), Box(2 * B, 1 * B), **COARSE)


@pytest.fixture(scope="module")
def joint(model):
    return JointReducedModel(model.solver, RE, KAPPAS, tol=TOL)


def test_joint_matches_direct_solves_off_the_snapshots(model, joint):
    # direct: the unpinned 2.5D LDL^T with 2 refinement steps (residual ~1e-15, the exact
    # discrete Gamma; tests/test_reduced.py); off-snapshot Re between the table points and a
    # kappa between the nodes. The greedy estimate is a change between successive models, not a
    # bound, and the output error is quadratic in the snapshot error: 10 x tol is the margin
    # allowed between the nodes; the greedy's own closing checks (direct solves at points that
    # were not snapshots) must meet tol itself (ReducedModel.final_check)
    probe_re = np.sqrt(RE[1:] * RE[:-1])[::2]
    probe_kappa = np.array([0.6, 2.0])
    direct = np.array([model.gamma(probe_re, axial_wavenumber=k) for k in probe_kappa])
    reduced = joint.gamma_grid(probe_re, probe_kappa)
    assert _componentwise(reduced, direct)[1].max() < TOL  # a requested kappa
    assert _componentwise(reduced, direct)[0].max() < 10 * TOL  # between the nodes
    assert joint.final_check is not None and joint.final_check[2] <= TOL
    assert joint.snapshots[-1] not in joint.snapshots[:-1]


def test_joint_reduced_problem_stays_stable(joint):
    # with the supremizers of B0^T p and B1^T p of every pressure vector in V_U, beta_r (eq. J1)
    # is the full-space inf-sup constant over V_p: non-increasing as V_p grows and bounded below
    # by the discrete one (> 0); a whole-vector basis loses it and the reduced matrix becomes
    # singular. cond(A_r) of the final basis bounded: below 1e10 (measured ~1e5-1e7), never inf.
    beta = np.array([b for _, _, b, _ in joint.stability])
    assert np.all(np.diff(beta) <= 1e-8 * beta[0])
    assert beta[-1] > 1e-2
    cond = joint.stability[-1][3]  # the final basis (every snapshot with monitor=True)
    assert np.isfinite(cond) and cond < 1e10 and cond == joint.condition()
    assert joint.stability[-1][1] == joint.size == sum(joint.sizes)
    assert min(joint.inf_sup(k) for k in KAPPAS) == pytest.approx(beta[-1], rel=1e-10)


@pytest.mark.slow
def test_gamma_table_joint_and_per_kappa_agree(model):
    joint = model.gamma_table(RE, KAPPAS, tol=TOL)
    per_kappa = model.gamma_table(RE, KAPPAS, tol=TOL, method="per_kappa")
    assert _componentwise(joint, per_kappa).max() < 2 * TOL  # each within TOL of the solves


def test_bad_input(model):
    with pytest.raises(ValueError, match="axial_wavenumber"):
        JointReducedModel(model.solver, RE, [0.0, 1.0])
    with pytest.raises(ValueError, match="method"):
        model.gamma_table(RE, KAPPAS, method="joined")


def test_table_cache_key_names_the_joint_model():
    from hydrofem.tables.axial import axial_tabulation
    from hydrofem.tables.build import fem_model_factory

    assert "joint" in axial_tabulation(fem_model_factory)
    assert "joint" not in axial_tabulation(lambda *a, **k: None)
