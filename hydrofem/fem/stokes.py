"""Frequency-domain unsteady Stokes solver for a rigidly translating cross-section.

Nondimensional problem (lengths in units of the half-width a = b/2, velocity V, stress mu V/a):

    -i Re u = -grad p + Lap u,   div u = 0   in the fluid,                       (eq. N1)
    u = e_y on ``section``,      u = 0 on ``wall``,

with Re = rho omega b^2 / (4 mu) = rho omega a^2 / mu (time dependence e^{-i omega t}).
Sader's force F_hydro = (pi/4) rho omega^2 b^2 Gamma W = i pi Re (mu V) Gamma (V = -i omega W),
so with F the nondimensional y-force of the fluid on the section (units mu V)

    Gamma = F / (i pi Re).                                                         (eq. N2)

Discretisation: Taylor-Hood P_k / P_{k-1} (k >= 2) on a curved triangular mesh. With
R(u, p; v, q) = int( grad u : grad v - p div v - q div u - i Re u . v ) the weak form is
R = 0 for all test functions vanishing on the boundary. The force is taken from the residual
with the lifting ``lift`` (e_y on the section dofs, zero elsewhere) as test function,

    F = -R(u_h, p_h; lift, 0),                                                     (eq. N3)

which equals the traction integral for the exact solution (integration by parts; on a rigid
boundary the pseudo-traction grad u . n equals the full viscous traction) and converges at the
rate of the energy error squared. Equivalently, with v = conj(u): Gamma' = (1/pi) int |u|^2,
Gamma'' = (1/(pi Re)) int |grad u|^2 (a-units; eq. N4), used as a cross-check in the tests.

The matrix is complex symmetric and factorised by NGSolve's LDL^T ``sparsecholesky`` (the
symbolic factorisation is reused through ``Update``). Without condensation the Re-independent
stiffness/divergence block K and velocity mass M are assembled once and K - i Re M is formed in
place (identical sparsity); with ``condense=True`` (the default, here and in FEMModel) the
velocity bubbles are eliminated element by element, which requires a re-assembly per Re
(~0.05 s for P4) but gives the pressure block non-zero pivots, so the pivot-free LDL^T does not
break down (without it, P2 and P3 were seen to produce NaN; that case falls back to
``umfpack`` with a RuntimeWarning). The defaults, :data:`DEFAULT_ORDER` = 4 and
:data:`DEFAULT_CONDENSE` = True, are that safe combination (~1e-5 accuracy on the meshes of
validation/fem_convergence.py); :class:`hydrofem.fem.Discretisation` uses the same.
The pressure constant (undetermined with all-Dirichlet velocity) is fixed by pinning one
pressure dof, which leaves the velocity and the force unchanged.
"""

from __future__ import annotations

import contextlib
import math
import warnings

import numpy as np

_DIRECT_SOLVERS = ("sparsecholesky", "umfpack")
#: Default velocity order k of the Taylor-Hood pair P_k/P_{k-1}.
DEFAULT_ORDER = 4
#: Default static condensation: keeps the pivot-free LDL^T (``sparsecholesky``) stable.
DEFAULT_CONDENSE = True


class StokesSolver:
    """Assembled unsteady Stokes operator on one mesh (omega-independent parts cached).

    Parameters
    ----------
    mesh : ngsolve.Mesh
        2D mesh with boundaries ``section`` and ``wall``.
    length_unit : float
        Length of the half-width a in mesh units (1 for meshes built in a-units; a in m for a
        user mesh in metres).
    order : int, optional
        Velocity order k (pressure k - 1), k >= 2 (default :data:`DEFAULT_ORDER` = 4).
    inverse : str, optional
        ``"sparsecholesky"`` (default; fast LDL^T, falls back to ``umfpack`` if it breaks down)
        or ``"umfpack"``.
    condense : bool, optional
        Statically condense the velocity element bubbles (re-assembles per Re; default
        :data:`DEFAULT_CONDENSE` = True, without which ``sparsecholesky`` breaks down for
        P2/P3).
    threads : int
        NGSolve worker threads for assembly and factorisation (1 = serial; use 1 when many
        processes solve in parallel).
    """

    def __init__(self, mesh, length_unit: float = 1.0, order: int = DEFAULT_ORDER,
                 inverse: str = "sparsecholesky", condense: bool = DEFAULT_CONDENSE,
                 threads: int = 1):
        import ngsolve as ngs

        if inverse not in _DIRECT_SOLVERS:
            raise ValueError(f"inverse must be one of {_DIRECT_SOLVERS}, got {inverse!r}")
        self.mesh = mesh
        self.length_unit = float(length_unit)
        self.order = int(order)
        self.inverse = inverse
        self.condense = bool(condense)
        self.threads = int(threads)
        vel = ngs.VectorH1(mesh, order=order, dirichlet="section|wall", complex=True)
        pre = ngs.H1(mesh, order=order - 1, complex=True)
        self.space = vel * pre
        self._re = ngs.Parameter(1.0)
        self._build_forms()
        self._freedofs = self._free_dofs(vel.ndof)
        self._lift = self._lifting()
        self._factor = None

    # ---------------------------------------------------------------- assembly
    def _build_forms(self):
        import ngsolve as ngs

        (u, p), (v, q) = self.space.TnT()
        stiff = ngs.InnerProduct(ngs.grad(u), ngs.grad(v)) - ngs.div(u) * q - ngs.div(v) * p
        mass = u * v / self.length_unit**2  # eq. N1 in mesh units: Re -> Re / a^2
        if self.condense:
            self._a = ngs.BilinearForm(self.space, condense=True)
            self._a += (stiff - 1j * self._re * mass) * ngs.dx
            self._k = self._m = None
        else:
            self._k = ngs.BilinearForm(stiff * ngs.dx).Assemble()
            self._m = ngs.BilinearForm(self.space)
            self._m += mass * ngs.dx
            self._m.Assemble()
            self._a = ngs.BilinearForm(self.space)
            self._a += (stiff - 1j * mass) * ngs.dx
            self._a.Assemble()

    def _free_dofs(self, n_velocity_dofs: int):
        import ngsolve as ngs

        free = ngs.BitArray(self.space.FreeDofs(self.condense))
        free.Clear(n_velocity_dofs)  # pin the first pressure (vertex) dof: p = 0 there
        return free

    def _lifting(self):
        import ngsolve as ngs

        lift = ngs.GridFunction(self.space)
        lift.components[0].Set(ngs.CF((0, 1)), definedon=self.mesh.Boundaries("section"))
        return lift.vec

    def _set_reynolds(self, re: float):
        if self.condense:
            self._re.Set(re)
            self._a.Assemble()
        else:
            values = self._a.mat.AsVector()
            values.data = self._k.mat.AsVector() - (1j * re) * self._m.mat.AsVector()

    def _factorise(self):
        if self._factor is not None and self.inverse == "sparsecholesky":
            self._factor.Update()
        else:
            self._factor = self._a.mat.Inverse(self._freedofs, inverse=self.inverse)
        return self._factor

    # ---------------------------------------------------------------- public
    @property
    def ndof(self) -> int:
        """Total number of velocity + pressure dofs."""
        return self.space.ndof

    @property
    def nfree(self) -> int:
        """Number of unknowns actually factorised."""
        return int(sum(self._freedofs))

    def force(self, re: float) -> complex:
        """Nondimensional y-force F (units mu V) of the fluid on the section, eq. N3."""
        with _threads(self.threads):
            self._set_reynolds(re)
            value = self._solve_force()
        if not math.isfinite(value.real) or not math.isfinite(value.imag):
            if self.inverse == "sparsecholesky":
                warnings.warn(
                    "sparsecholesky (LDL^T without pivoting) broke down; switching this solver "
                    "to umfpack", RuntimeWarning, stacklevel=2)
                self.inverse, self._factor = "umfpack", None
                with _threads(self.threads):
                    value = self._solve_force()
            if not math.isfinite(value.real) or not math.isfinite(value.imag):
                raise FloatingPointError(
                    f"the unsteady Stokes factorisation failed at Re = {re!r} (non-finite force)")
        return value

    def _solve_force(self) -> complex:
        mat = self._a.mat
        inv = self._factorise()
        x = self._lift.CreateVector()
        x.data = self._lift
        r = x.CreateVector()
        r.data = -mat * x
        x.data += inv * r
        r.data = mat * x
        return complex(-np.dot(self._lift.FV().NumPy(), r.FV().NumPy()))

    def gamma(self, reynolds) -> np.ndarray:
        """Gamma(Re) (eq. N2) for a 1-D array of Re > 0, reusing the assembled matrices."""
        return np.array([self.force(re) / (1j * math.pi * re) for re in reynolds], dtype=complex)


@contextlib.contextmanager
def _threads(n: int):
    """Run NGSolve kernels with ``n`` threads (a TaskManager context for n > 1)."""
    if n <= 1:
        yield
        return
    import ngsolve as ngs

    ngs.SetNumThreads(n)
    with ngs.TaskManager():
        yield
