"""Reduced model of Gamma(Re) at fixed geometry and kappa: rational Krylov with greedy shifts.

At fixed mesh and axial wavenumber the discrete operator of eq. N5 (:mod:`hydrofem.fem.stokes`)
is affine in Re,

    A(Re) = A0 - i Re M,   A0 = K0 + kap K1 + kap^2 M,   kap = kappa / 2,               (eq. R1)

with K0, K1, M real symmetric (the axial unknown is w = i u_x), so the force
F(Re) = -l^T A(Re) x(Re), x = l + u, A(Re) x = 0 on the free dofs (l the lifting, eq. N3), is a
rational function of Re, and Gamma = F / (i pi Re) (eq. N2).

Reduced basis. At a few shifts Re_k the solver's (condensed) direct factorisation gives the
snapshot u_k = x(Re_k) - l (with the bubbles' harmonic extension) and, by back-substitution
only, the derivatives d^j x / dRe^j, j <= ``moments`` (A y_j = i j M y_{j-1}: a rational
Krylov space with repeated shifts, i.e. Hermite interpolation of order 1 + moments). The
snapshots are not refined: the reduced problem uses the exact uncondensed A(Re), so the LDL^T
round-off of a snapshot only perturbs the space, and the Galerkin output is then closer to
the exact discrete Gamma than the direct solve itself (measured on the paper's section, P4,
41 Re over 1e-3 ... 1e2: 1.5e-10 componentwise against umfpack, while the unrefined condensed
LDL^T solve is off by up to ~7e-7 at small Re, and 2 refinement steps still ~2e-7 in Gamma').
Re-measured in the paper's air box (wall gap 10 um, floor gaps 2 and 10 um, P4, the same 41 Re)
against uncondensed umfpack with 2 refinement steps: reduced 1.2e-10, the default direct solve
1.8e-5 (at Re ~ 2e-3; validation/benchmark_tables.py --method both shows the same difference).
The real and imaginary parts of all vectors are orthonormalised (real basis V: V^T = V^H, so the
Galerkin projection keeps the complex symmetry and is at the same time a Petrov-Galerkin
projection with the adjoint's space; A's adjoint problem has the same solution as A's because
A^T = A and the output functional is the lifting). The reduced problem

    (V^T A(Re) V) c = -V^T A(Re) l,   F_r = -l^T A(Re) (l + V c)                        (eq. R2)

interpolates F at every shift, and since F = -x^T A x is stationary (complex-symmetric
Galerkin) its error is quadratic in the snapshot error, ||A(Re)^{-1}|| ||r(Re)||^2.

Greedy shifts. Start from the ends and the geometric middle of the Re range; then repeatedly
evaluate the reduced Gamma on a dense candidate grid (log-spaced, 8 points per decade plus the
requested points), estimate its error by the change from the previous reduced model (one
shift fewer), and add the candidate with the largest estimate, until the estimate is below
``tol`` everywhere. Every added shift is then also a check: the reduced
Gamma there, before the shift is added, is compared with the snapshot's direct Gamma (recorded
in :attr:`ReducedModel.history`).
"""

from __future__ import annotations

import math
import warnings

import numpy as np

from .stokes import _threads

#: Default relative tolerance of the greedy error estimate.
DEFAULT_TOL = 1e-8
#: Derivatives d^j x / dRe^j added per shift (one back-substitution each). 1 is robust; 3 halved
#: the shifts on the paper mesh but lost accuracy (1e-6) on a coarse P3 mesh (round-off).
DEFAULT_MOMENTS = 1
#: Relative residual ||A x||/||A l|| (free dofs) above which a snapshot counts as an LDL^T
#: breakdown (then umfpack is used, as in StokesSolver.force); a sound solve gives ~1e-12.
SNAPSHOT_RESIDUAL = 1e-6
#: Candidate points per decade of Re for the greedy search.
CANDIDATES_PER_DECADE = 8


def _scipy_matrix(mat):
    """An NGSolve sparse matrix as a scipy CSR matrix."""
    import scipy.sparse as sps

    rows, cols, vals = mat.COO()
    vals = np.asarray(vals)
    if np.iscomplexobj(vals):  # K0, K1, M of eq. N5 are real (w = i u_x); keep them real
        if np.any(vals.imag != 0.0):
            raise ValueError("the affine parts of eq. N5 must be real matrices")
        vals = vals.real
    n = mat.height
    return sps.csr_matrix((vals, (np.asarray(rows), np.asarray(cols))), shape=(n, n))


def _relative_change(new: np.ndarray, old: np.ndarray) -> np.ndarray:
    """max(|dGamma'| / |Gamma'|, |dGamma''| / |Gamma''|) (both parts matter to the tables)."""
    d = new - old
    return np.maximum(np.abs(d.real) / np.abs(new.real), np.abs(d.imag) / np.abs(new.imag))


class ReducedModel:
    """Gamma(Re) at one kappa of a :class:`~hydrofem.fem.stokes.StokesSolver`, reduced.

    Parameters
    ----------
    solver : StokesSolver
        The assembled solver (its mesh, order and factorisation are used for the snapshots).
    kappa : float
        Axial wavenumber k b >= 0.
    reynolds : array_like
        Re values (> 0) the model must be accurate at; the greedy search covers
        [min, max] on a log grid plus these points.
    tol : float
        Relative tolerance of the greedy estimate (default :data:`DEFAULT_TOL`).
    max_shifts : int
        Upper bound on the number of factorisations (default 30).

    Attributes
    ----------
    shifts : list of float
        The Re of the snapshots, in the order they were added.
    history : list of (Re, estimate, error)
        Per greedy step: the chosen Re, the estimate there, and the true relative error of the
        previous reduced model at that Re (against the snapshot's direct solve).
    """

    def __init__(self, solver, kappa: float, reynolds, tol: float = DEFAULT_TOL,
                 max_shifts: int = 30, moments: int = DEFAULT_MOMENTS):
        self.solver = solver
        self.kappa = float(kappa)
        self.kap = 0.5 * self.kappa
        self.tol = float(tol)
        self.moments = int(moments)
        re = np.unique(np.asarray(reynolds, dtype=float).ravel())
        if re.size == 0 or not np.all(np.isfinite(re)) or re.min() <= 0:
            raise ValueError("reynolds must be finite and > 0")
        self.op = solver._operator(self.kappa > 0.0)
        self.pin = self.kappa == 0.0
        with _threads(solver.threads):
            self._setup()
            self._greedy(re, int(max_shifts))

    # ---------------------------------------------------------------- offline
    def _setup(self):
        op = self.op
        k0, mass, k1 = (None if m is None else _scipy_matrix(m) for m in op.affine_parts())
        self._a0 = k0 + self.kap**2 * mass + (self.kap * k1 if k1 is not None else 0.0)
        self._m = mass
        free = np.array(list(op.space.FreeDofs(False)), dtype=bool)
        if self.pin:
            free[op.n_velocity] = False
        self._free = free
        self._lift = np.array(op.lift.FV().NumPy()).real  # e_y on the section: real
        self._direct: list[complex] = []
        self.shifts: list[float] = []
        self.history: list[tuple[float, float, float]] = []
        self._basis = np.zeros((self._lift.size, 0))

    def _apply(self, re: float, x: np.ndarray) -> np.ndarray:
        """A(Re) x (eq. R1) with the real parts applied to real vectors (no complex upcast)."""
        def real_apply(v):
            return self._a0 @ v - 1j * re * (self._m @ v)

        if not np.iscomplexobj(x):
            return real_apply(x)
        return real_apply(np.ascontiguousarray(x.real)) + 1j * real_apply(
            np.ascontiguousarray(x.imag))

    def _solve(self, re: float):
        """x(Re) (lifting included) and the Krylov vectors at one shift (one factorisation)."""
        op, solver = self.op, self.solver
        op.set(re, self.kap)
        inv = op.factor(self.pin, solver.inverse)
        f = op.lift.CreateVector()
        u = op.lift.CreateVector()

        def solve(rhs):  # A^{-1} rhs on the free dofs (no refinement: see the module notes)
            f.FV().NumPy()[:] = np.where(self._free, rhs, 0.0)
            if op.condense:
                f.data += op.a.harmonic_extension_trans * f
                u.data = inv * f
                u.data += op.a.harmonic_extension * u
                u.data += op.a.inner_solve * f
            else:
                u.data = inv * f
            return np.where(self._free, u.FV().NumPy(), 0.0)

        x = self._lift + solve(-self._apply(re, self._lift))
        vectors = [x - self._lift]
        for j in range(self.moments):  # d^j x / dRe^j: A y_j = i j M y_{j-1} (rational Krylov)
            y = solve(1j * (self._m @ (x if j == 0 else vectors[-1])))
            norm = np.linalg.norm(y)
            vectors.append(y / norm if np.isfinite(norm) and norm > 0 else y)
        return x, vectors

    def _good(self, re: float, x: np.ndarray, vectors) -> bool:
        """Finite vectors and a snapshot residual below :data:`SNAPSHOT_RESIDUAL`."""
        if not all(np.all(np.isfinite(v)) for v in vectors):
            return False
        scale = np.linalg.norm(self._apply(re, self._lift)[self._free])
        return bool(np.linalg.norm(self._apply(re, x)[self._free]) <= SNAPSHOT_RESIDUAL * scale)

    def _force_full(self, re: float, x: np.ndarray) -> complex:
        return complex(-self._lift @ self._apply(re, x))

    def _add_shift(self, re: float):
        x, vectors = self._solve(re)
        if not self._good(re, x, vectors) and self.solver.inverse == "sparsecholesky":
            warnings.warn(
                f"sparsecholesky (LDL^T without pivoting) broke down at Re = {re:.3g}; "
                "switching this solver to umfpack", RuntimeWarning, stacklevel=4)
            self.solver.inverse = "umfpack"
            for o in self.solver._ops.values():
                o.factors.clear()
            x, vectors = self._solve(re)
        if not self._good(re, x, vectors):
            raise FloatingPointError(f"the snapshot solve failed at Re = {re!r}")
        self.shifts.append(float(re))
        self._direct.append(self._force_full(re, x) / (1j * math.pi * re))
        new = np.column_stack([c for v in vectors for c in (v.real, v.imag)])
        basis = self._basis
        for _ in range(2):  # classical Gram-Schmidt, twice (numerically orthogonal)
            new = new - basis @ (basis.T @ new)
        q, rr = np.linalg.qr(new)
        keep = np.abs(np.diag(rr)) > 1e-12 * max(1.0, np.abs(rr).max())
        self._basis = np.column_stack([basis, q[:, keep]])
        self._project()

    def _project(self):
        v, lift = self._basis, self._lift
        av, mv = self._a0 @ v, self._m @ v
        al, ml = self._a0 @ lift, self._m @ lift
        self._r = (v.T @ av, v.T @ mv, v.T @ al, v.T @ ml, lift @ al, lift @ ml)

    def _greedy(self, requested: np.ndarray, max_shifts: int):
        lo, hi = float(requested.min()), float(requested.max())
        decades = max(math.log10(hi / lo), 1e-12)
        grid = np.geomspace(lo, hi, max(2, int(math.ceil(decades * CANDIDATES_PER_DECADE)) + 1))
        cand = np.unique(np.concatenate([grid, requested]))
        self._add_shift(lo)
        if hi > lo:
            self._add_shift(hi)
        previous = self.gamma(cand)
        if hi > lo:
            self._add_shift(math.sqrt(lo * hi))
        est, best, stalled = np.zeros(1), np.inf, 0
        while len(self.shifts) < max_shifts:
            current = self.gamma(cand)
            est = _relative_change(current, previous)
            est[np.isin(cand, self.shifts)] = 0.0
            j = int(np.argmax(est))
            if est[j] <= self.tol:
                return
            best = min(best, float(est[j]))
            stalled = stalled + 1 if est[j] >= best else 0
            if stalled >= 3 and best <= 10.0 * self.tol:  # at the round-off floor
                return
            before = complex(current[j])
            self._add_shift(float(cand[j]))
            err = float(_relative_change(np.array([before]), np.array([self._direct[-1]]))[0])
            self.history.append((float(cand[j]), float(est[j]), float(err)))
            previous = current
        raise RuntimeError(f"the reduced model did not reach tol = {self.tol:g} with "
                           f"{max_shifts} shifts (last estimate {est.max():.2e})")

    # ---------------------------------------------------------------- online
    @property
    def size(self) -> int:
        """Dimension of the reduced basis (real columns)."""
        return self._basis.shape[1]

    def gamma(self, reynolds) -> np.ndarray:
        """Reduced Gamma(Re) (eqs. R2, N2) at an array of Re > 0, same shape."""
        re = np.asarray(reynolds, dtype=float)
        avv, mvv, avl, mvl, all_, mll = self._r
        out = np.empty(re.size, dtype=complex)
        for i, r in enumerate(re.ravel()):
            c = np.linalg.solve(avv - 1j * r * mvv, -(avl - 1j * r * mvl))
            force = -((all_ - 1j * r * mll) + (avl - 1j * r * mvl) @ c)
            out[i] = force / (1j * math.pi * r)
        return out.reshape(re.shape)


class ReducedTableFEMModel:
    """``model_factory`` for :meth:`hydrofem.tables.GammaTable.build` that tabulates every
    floor gap from one reduced model (:meth:`hydrofem.fem.FEMModel.gamma_table`) instead of
    one factorisation per Re (opt-in; the default build keeps the direct solves).

    Its import path is part of the cache key, so its tables never mix with direct ones.
    """

    #: the table build calls :meth:`gamma_table` once per floor gap (one task per gap)
    tabulate = True

    def __init__(self, section, box, **discretisation):
        from .model import FEMModel

        self._model = FEMModel(section, box, **discretisation)

    def gamma(self, reynolds, axial_wavenumber=0.0):
        """Direct solves, as :meth:`hydrofem.fem.FEMModel.gamma`."""
        return self._model.gamma(reynolds, axial_wavenumber)

    def gamma_table(self, reynolds, axial_wavenumber=0.0):
        """Gamma at all ``reynolds`` from one reduced model (:meth:`FEMModel.gamma_table`)."""
        return self._model.gamma_table(reynolds, axial_wavenumber)

    @property
    def width(self) -> float:
        """The section width b in m (the model contract)."""
        return self._model.width

