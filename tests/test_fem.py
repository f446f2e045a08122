"""Tests of hydrofem.fem: exact references, FEM accuracy on coarse meshes, API contract.

The FEM accuracy tests assert the models that validation/fem_convergence.py defines and studies
(annulus, circle and rectangle in a box, squeeze film); B = 1e-3 m is its width.
"""

from __future__ import annotations

import functools
import pickle
import subprocess
import sys
import warnings
from pathlib import Path

import mpmath as mp
import numpy as np
import pytest

from hydrofem.fem import (
    Box,
    Circle,
    Discretisation,
    FEMModel,
    Polygon,
    Rectangle,
    box_sensitivity,
    concentric_annulus_mesh,
    concentric_cylinder_gamma,
    squeeze_film_damping,
    unbounded_cylinder_gamma,
)
from hydrofem.fem.stokes import StokesSolver
from hydrofem.hydrodynamics import HydrodynamicModel

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "validation"))
from fem_convergence import (  # noqa: E402
    RATIO,
    B,
    annulus_model,
    circle_model,
    rectangle_model,
    squeeze_film_ratio,
)

COARSE = dict(order=3, max_reynolds=100.0, section_h=0.1, stokes_layer_resolution=2.0)


# ------------------------------------------------------------------------- exact solution
def _energy_gamma_mpmath(re, big_r):
    """Gamma of the concentric-cylinder flow from the energy identity (eq. N4), in mpmath.

    Independent of eq. S4: unscaled Bessel functions at 20 digits, constants from the 4x4
    no-slip system, Gamma' = int (|f|^2/r + |f'|^2 r) dr and
    Gamma'' = (1/Re) int |k^2 phi|^2 r dr (vorticity = L f cos(theta) = k^2 phi cos(theta)).
    """
    mp.mp.dps = 20
    k = mp.sqrt(-1j * re)

    @functools.cache  # both integrals use the same Gauss-Legendre nodes
    def cols(r):  # values and r-derivatives of (r, 1/r, I1(kr), K1(kr))
        z = k * r
        i0, i1, k0, k1 = mp.besseli(0, z), mp.besseli(1, z), mp.besselk(0, z), mp.besselk(1, z)
        return ([r, 1 / r, i1, k1], [1, -1 / r**2, k * (i0 - i1 / z), -k * (k0 + k1 / z)])

    rows = []
    for r in (1, big_r):
        rows.extend(cols(r))
    coef = mp.lu_solve(mp.matrix(rows), mp.matrix([1, 1, 0, 0]))

    def kinetic(r):
        val, der = cols(r)
        f = sum(c * v for c, v in zip(coef, val, strict=True))
        df = sum(c * v for c, v in zip(coef, der, strict=True))
        return abs(f) ** 2 / r + abs(df) ** 2 * r

    def dissipation(r):
        val, _ = cols(r)
        return abs(k**2 * (coef[2] * val[2] + coef[3] * val[3])) ** 2 * r

    # Gauss-Legendre: smooth integrands, 2.5x cheaper than tanh-sinh at the same 1e-15 accuracy
    kin = mp.quad(kinetic, [1, 1.5, big_r], method="gauss-legendre")
    dis = mp.quad(dissipation, [1, 1.5, big_r], method="gauss-legendre")
    return complex(kin + 1j * dis / re)


@pytest.mark.parametrize("re", [0.3, 5.0, 60.0])
def test_concentric_exact_matches_energy_identity(re):
    # two independent routes (traction formula eq. S4 vs energy eq. N4): agree to quadrature
    # accuracy, 1e-8
    assert concentric_cylinder_gamma(re, 3.0) == pytest.approx(_energy_gamma_mpmath(re, 3.0),
                                                               rel=1e-8)


def test_concentric_tends_to_unbounded_cylinder():
    # R = 1000: the wall's potential-flow image changes Gamma' by ~2/R^2 = 2e-6, the viscous
    # layer is exponentially small for Re >= 1 -> 1e-5
    re = np.array([1.0, 10.0, 100.0, 1e3])
    np.testing.assert_allclose(concentric_cylinder_gamma(re, 1e3), unbounded_cylinder_gamma(re),
                               rtol=1e-5)


def _unbounded_gamma_mpmath(re):
    """R -> inf limit of eq. S4 (exact.py), 1 + 4 K1(k) / (k K0(k)), k = sqrt(-i Re), 40 digits."""
    mp.mp.dps = 40
    k = mp.sqrt(-1j * mp.mpf(re))
    return complex(1 + 4 * mp.besselk(1, k) / (k * mp.besselk(0, k)))


@pytest.mark.parametrize("re", [1e-6, 1e-2, 0.1, 1.0, 10.0, 100.0, 1e4, 1e6])
def test_unbounded_cylinder_matches_mpmath(re):
    # the alias (sader.gamma_cylinder_exact, scipy's scaled Bessel ratio) against 40-digit
    # mpmath: measured <= 5e-16 over Re = 1e-6 .. 1e6; 1e-13 allows for other Bessel builds
    # (the test it replaces compared the formula with itself, to 1e-6)
    assert unbounded_cylinder_gamma(re) == pytest.approx(_unbounded_gamma_mpmath(re), rel=1e-13)
    assert unbounded_cylinder_gamma(np.array([re, re])) == pytest.approx(
        [_unbounded_gamma_mpmath(re)] * 2, rel=1e-13)


def test_concentric_potential_flow_limit():
    # Re -> inf: added mass of a cylinder in a concentric cylinder, (R^2+1)/(R^2-1); the
    # boundary-layer correction is O(Re^-1/2) = 1e-4 at Re = 1e8 -> rtol 1e-3
    g = concentric_cylinder_gamma(1e8, 2.0)
    assert g.real == pytest.approx(5.0 / 3.0, rel=1e-3)
    assert 0 < g.imag < 1e-2


def test_squeeze_film_formula():
    assert squeeze_film_damping(2.0, 0.5) == pytest.approx(8.0 / (np.pi * 2.0 * 0.125))


# ------------------------------------------------------------------------- FEM accuracy
def test_fem_annulus_matches_exact():
    # P4 on a curved annulus mesh, cells 0.05 b (inner) / 0.1 b: error ~1e-5 up to Re = 100
    # (validation/fem_convergence.py); tolerance 1e-4 is the project target
    model = annulus_model(4, 0.1, inner_maxh=0.05)  # R/a = 4, curve order 4, width B
    re = np.array([1e-2, 1.0, 100.0])
    np.testing.assert_allclose(model.gamma(re), concentric_cylinder_gamma(re, RATIO),
                               rtol=1e-4)


def test_fem_annulus_built_in_micrometres_matches_exact():
    # the paper's b = 0.9 um drawn in um (length_unit = 1e-6): same mesh (in units of b) and
    # accuracy as the mm-scale test; drawn in metres the OCC tolerance (1e-7) gives ~1 % errors
    b = 0.9e-6
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a safe unit must not trigger the scale warnings
        model = annulus_model(4, 0.1, inner_maxh=0.05, width=b, length_unit=1e-6)
    assert model.length_unit == 1e-6 and model.half_width == pytest.approx(0.45)
    re = np.array([1e-2, 1.0, 100.0])
    np.testing.assert_allclose(model.gamma(re), concentric_cylinder_gamma(re, RATIO),
                               rtol=1e-4)


def test_stokes_solver_defaults_are_the_safe_ones():
    # StokesSolver's defaults are FEMModel's (P4, condensed): the pivot-free LDL^T solves without
    # the umfpack fallback (a RuntimeWarning, made an error here) and gives FEMModel's Gamma
    model = annulus_model(4, 0.2)  # P4 on 0.2 b cells: < 2e-5 for Re <= 10
    re = np.array([1e-2, 1.0, 10.0])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        solver = StokesSolver(model.mesh, model.half_width)
        g = solver.gamma(re)
    d = Discretisation()
    assert (solver.order, solver.condense) == (d.order, d.condense) == (4, True)
    assert solver.inverse == "sparsecholesky"  # no fallback happened
    np.testing.assert_allclose(g, model.gamma(re), rtol=1e-12)  # same operator, same solve
    np.testing.assert_allclose(g, concentric_cylinder_gamma(re, RATIO), rtol=1e-4)


def test_fem_model_width_is_the_section_width():
    # the contract's width (m): section.width for a box model, the given width for a user mesh
    assert FEMModel(Rectangle(0.9e-6, 93e-9), Box(1e-5, 1e-5)).width == 0.9e-6
    assert FEMModel(Circle(2e-6), Box(1e-5, 1e-5)).width == 2e-6
    model = annulus_model(2, 0.5, width=0.9e-6, length_unit=1e-6)
    assert model.width == 0.9e-6 and isinstance(model, HydrodynamicModel)
    assert pickle.loads(pickle.dumps(model)).width == 0.9e-6


def test_from_mesh_scale_warnings():
    b = 0.9e-6
    with pytest.warns(RuntimeWarning, match="length_unit") as rec:
        mesh = concentric_annulus_mesh(b, 4 * b, maxh=0.5 * b, curve_order=1)  # in metres
    assert len(rec) == 1
    with pytest.warns(RuntimeWarning, match="length_unit=1e-6") as rec:
        FEMModel.from_mesh(mesh, b, order=2)
    assert len(rec) == 1  # one warning, at construction
    # mesh in um but length_unit forgotten: width and mesh extent disagree by 1e6
    mesh_um = concentric_annulus_mesh(b, 4 * b, maxh=0.5 * b, curve_order=1, length_unit=1e-6)
    with pytest.warns(RuntimeWarning, match="check length_unit"):
        FEMModel.from_mesh(mesh_um, b, order=2)
    for bad in (0.0, -1e-6, float("nan")):
        with pytest.raises(ValueError, match="length_unit"):
            FEMModel.from_mesh(mesh_um, b, length_unit=bad)


def test_fem_energy_identity_consistent_with_residual_force():
    # eq. N3 (residual) and eq. N4 (energy) are algebraically equivalent for the discrete
    # solution up to the tiny div u_h term; check the FEM's Gamma'' is positive and the
    # circle in a wide box approaches Gamma_c: walls 20 b away -> image effect ~(1/40)^2
    model = circle_model(20, **COARSE)
    g = model.gamma(np.array([10.0, 100.0]))
    assert np.all(g.imag > 0)
    np.testing.assert_allclose(g, unbounded_cylinder_gamma(np.array([10.0, 100.0])), rtol=3e-3)


def test_thin_rectangle_tends_to_blade():
    from hydrofem.hydrodynamics import SaderBlade

    # h/b = 0.02, walls 20 b (>= 60 Stokes lengths at Re = 10): Sader's blade fit is accurate
    # to ~0.1 %, the thickness adds ~1 %, the box < 0.5 % -> 2 %
    re = np.array([10.0, 100.0])
    g = rectangle_model(0.02, 20, **COARSE).gamma(re)
    np.testing.assert_allclose(g, SaderBlade().gamma(re), rtol=2e-2)


def test_thin_rectangle_deviation_shrinks_with_thickness():
    from hydrofem.hydrodynamics import SaderBlade

    # Re = 10, walls 40 b (250 Stokes lengths): |Gamma/Gamma_blade - 1| is 1.7 % at h/b = 0.04
    # and 0.4 % at h/b = 0.01 (validation/fem_convergence.py, section 2c); roughly linear in h/b
    re = 10.0
    blade = SaderBlade().gamma(re)
    dev = {hb: abs(rectangle_model(hb, 40, order=3, max_reynolds=re).gamma(re) / blade - 1)
           for hb in (0.04, 0.01)}
    assert dev[0.01] < dev[0.04] / 2
    assert dev[0.01] < 1e-2


def test_squeeze_film_limit_from_above():
    # Re = 0.1, floor gaps H = 2 l_f/b = 0.2, 0.1: lubrication theory (eq. S5) is the leading
    # term; the FEM ratio must exceed 1 (top side, edge flow) and decrease towards 1
    re = 0.1
    ratios = []
    for h_ratio in (0.2, 0.1):  # plate h/b = 0.02, walls 10 b
        ratios.append(squeeze_film_ratio(re, h_ratio, **COARSE))
    assert 1.0 < ratios[1] < ratios[0] < 1.6


def test_box_sensitivity_small_for_big_box():
    # walls 10 b at Re = 100 (200 Stokes lengths): only the potential-flow image remains,
    # ~(a/L)^2 ~ 1e-3
    res = box_sensitivity(Circle(B), Box(10 * B, 10 * B), 100.0, **COARSE)
    assert res.relative_change.shape == (1,)
    assert 0 < res.relative_change[0] < 5e-3


# ------------------------------------------------------------------------- API contract
def test_import_does_not_load_ngsolve():
    code = "import sys, hydrofem.fem; print('ngsolve' in sys.modules or 'netgen' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_shapes_pickle_and_cache():
    model = FEMModel(Rectangle(B, 0.1 * B), Box(2 * B, 2 * B), **COARSE)
    g0 = model.gamma(3.0)
    assert np.shape(g0) == ()
    assert model.gamma(np.array([[3.0]])).shape == (1, 1)
    blob = pickle.dumps(model)
    assert len(blob) < 5000  # parameters only, no mesh or matrices
    clone = pickle.loads(blob)
    assert clone._solver is None and clone._mesh is None
    assert clone.gamma(3.0) == pytest.approx(complex(g0), rel=1e-10)


def test_stokes_layer_warning_once():
    model = FEMModel(Rectangle(B, 0.1 * B), Box(2 * B, 2 * B), order=2, max_reynolds=1.0)
    with warnings.catch_warnings(record=True) as rec:
        warnings.simplefilter("always")
        model.gamma(np.array([1e4, 2e4]))
        model.gamma(3e4)
    layer = [w for w in rec if "Stokes layer" in str(w.message)]
    assert len(layer) == 1


@pytest.mark.parametrize(
    "make",
    [
        lambda: Box(0.0, 1e-6),
        lambda: Box(1e-6, -1.0),
        lambda: Rectangle(-1.0, 1.0),
        lambda: Circle(0.0),
        lambda: Polygon([(0, 0), (1, 1), (1, 0), (0, 1)]),  # bow tie
        lambda: Polygon([(0, 0), (1, 0)]),
        lambda: FEMModel(Circle(B), Box(B, B), order=1),
    ],
)
def test_bad_input_raises(make):
    with pytest.raises(ValueError):
        make()


def test_bad_reynolds_and_mesh():
    from netgen.occ import OCCGeometry, WorkPlane
    from ngsolve import Mesh

    model = FEMModel(Circle(B), Box(B, B), **COARSE)
    with pytest.raises(ValueError, match="reynolds"):
        model.gamma(-1.0)
    with pytest.raises(ValueError, match="reynolds"):
        model.gamma(0.0)
    face = WorkPlane().Rectangle(1, 1).Face()
    face.edges.name = "outer"
    mesh = Mesh(OCCGeometry(face, dim=2).GenerateMesh(maxh=0.5))
    with pytest.raises(ValueError, match="section"):
        FEMModel.from_mesh(mesh, 1.0)
    with pytest.raises(ValueError, match="width"):
        FEMModel.from_mesh(mesh, 0.0)
    with pytest.raises(ValueError, match="length_unit"):
        FEMModel.from_mesh(mesh, 1.0, length_unit=0.0)


def test_polygon_and_box_suggest():
    tri = Polygon([(0, 0), (2e-6, 0), (1e-6, 1e-6), (0, 0)])
    assert tri.width == pytest.approx(2e-6) and tri.height == pytest.approx(1e-6)
    assert len(tri.points) == 3

    class _Beam:
        def natural_frequencies(self, n):
            return np.array([1e6, 6e6])[:n]

    from hydrofem.fluid import WATER

    box = Box.suggest(_Beam(), WATER)
    delta = WATER.stokes_length(2 * np.pi * 1e6)
    assert box.wall_gap == pytest.approx(10 * delta) and box.floor_gap == box.wall_gap
    assert Box.suggest(_Beam(), WATER, floor_gap=1e-6).floor_gap == 1e-6
