"""Reduced model of Gamma(Re, kappa) at fixed geometry: rational Krylov with greedy snapshots.

At fixed mesh the discrete operator of eq. N5 (:mod:`hydrofem.fem.stokes`) is affine in three
parameters,

    A(Re, kap) = K0 + kap K1 + (kap^2 - i Re) M,   kap = kappa / 2,                   (eq. R1)

with K0, K1, M real symmetric (the axial unknown is w = i u_x), so the force
F = -l^T A x, x = l + u, A x = 0 on the free dofs (l the lifting, eq. N3), is a rational
function of (Re, kap), and Gamma = F / (i pi Re) (eq. N2). One model serves one space: the 2D
space (u, p) with a pinned pressure at kappa = 0, or the 2.5D space (u, w, p) without pin for
kappa > 0 (:meth:`hydrofem.fem.FEMModel.gamma_table` uses one of each).

Snapshots. At a parameter point (Re_k, kap_k) the solver's condensed LDL^T factorisation gives
x(Re_k, kap_k), followed by iterative refinement with the full uncondensed residual (each step
one back-substitution) to a relative residual of :data:`REFINED_RESIDUAL`; the pivot-free LDL^T
of the pinned 2D saddle-point system leaves ~1e-5 on the paper's graded corner mesh. A
snapshot whose refined residual stays above :data:`SNAPSHOT_RESIDUAL` is a breakdown (then
umfpack, as in StokesSolver.force). By back-substitution only, the derivative dx/dRe
(A y = i M x) is added and, for a model over several kappas, dx/dkap
(A y = -(K1 + 2 kap M) x) are added: Hermite interpolation in both parameters.

Projection. The real and imaginary parts of all vectors are orthonormalised (real basis V), so
the Galerkin projection keeps the complex symmetry,

    (V^T A V) c = -V^T A l,   F_r = -l^T A (l + V c),                                  (eq. R2)

F_r interpolates F at every snapshot and, F being stationary (complex-symmetric Galerkin with
the lifting as output functional), its error is quadratic in the snapshot error. The reduced
matrices V^T K0 V, V^T K1 V, V^T M V are formed once; per kappa the reduced pencil is brought
to complex Schur form, T = (A_r(Re_c))^{-1} M_r = Z S Z^H (Re_c the geometric middle of the Re
range), and each Re costs one triangular solve with I - i (Re - Re_c) S (Laub's frequency
response method): a whole (Re, kappa) grid is evaluated in O(n_kappa r^3 + n r^2).

Greedy. Start from the corners (and the middle) of the (log Re, kappa) box of the requested
points; then repeatedly evaluate the reduced Gamma on the candidate grid (the requested kappas
x a log grid of :data:`CANDIDATES_PER_DECADE` Re per decade plus the requested Re), estimate
its error by the change from the previous reduced model, and add the worst candidate (and up
to :data:`BATCH` - 1 further local maxima, away from it), until the estimate is below ``tol``
everywhere. Every added snapshot is a check: the reduced Gamma there, before the snapshot is
added, is compared with the snapshot's direct Gamma (:attr:`ReducedModel.history`). At the end
one direct solve at the candidate with the largest final estimate, not a snapshot, checks the
model (:attr:`ReducedModel.final_check`); if it misses ``10 tol``, it becomes a snapshot and
the greedy goes on.
"""

from __future__ import annotations

import math
import warnings

import numpy as np

from .._validation import SolverError
from .stokes import _threads

#: Default relative tolerance of the greedy error estimate (Gamma' and Gamma'' separately).
DEFAULT_TOL = 1e-8
#: Iterative refinement of each snapshot (full uncondensed residual, one back-substitution per
#: step) until the relative residual ||A x|| / ||A l|| (free dofs) is below
#: :data:`REFINED_RESIDUAL`, at most :data:`MAX_REFINEMENT` steps. The pivot-free LDL^T of the
#: pinned 2D saddle-point system leaves ~1e-5 (paper section, P4) and each step gains ~1e-2
#: (measured: 3e-6, 3e-8, 9e-10, 2e-12 at Re 1e-3; 3e-5 ... 6e-8 in 3 steps at Re 10); the
#: unpinned 2.5D factorisation starts at ~1e-14.
REFINED_RESIDUAL = 1e-12
MAX_REFINEMENT = 20
#: Relative residual of a refined snapshot above which the LDL^T counts as broken down (then
#: umfpack, as in StokesSolver.force): the Galerkin output error is quadratic in the snapshot
#: error, so 1e-9 keeps it far below the tolerance; a factorisation whose refinement does not
#: contract (seen for the pinned 2D LDL^T on a coarse P3 mesh: 1.7e-3 growing) fails it.
SNAPSHOT_RESIDUAL = 1e-9
#: Candidate points per decade of Re for the greedy search.
CANDIDATES_PER_DECADE = 8
#: Snapshots added per greedy step at most (separated local maxima of the estimate).
BATCH = 3


def _scipy_matrix(mat):
    """An NGSolve sparse matrix as a scipy CSR matrix (real: K0, K1, M of eq. N5 are real)."""
    import scipy.sparse as sps

    rows, cols, vals = mat.COO()
    vals = np.asarray(vals)
    if np.iscomplexobj(vals):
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
    """Gamma(Re, kappa) of a :class:`~hydrofem.fem.stokes.StokesSolver` on one space, reduced.

    Parameters
    ----------
    solver : StokesSolver
        The assembled solver (its mesh, order and factorisation are used for the snapshots).
    reynolds : array_like
        Re values (> 0) the model must be accurate at; the greedy search covers
        [min, max] on a log grid plus these points.
    kappas : array_like
        Axial wavenumbers k b the model must be accurate at: ``[0.0]`` (the 2D space) or
        values > 0 (the 2.5D space; one model for all of them).
    tol : float
        Relative tolerance of the greedy estimate (default :data:`DEFAULT_TOL`).
    max_snapshots : int
        Upper bound on the number of factorisations (default 60).

    Attributes
    ----------
    snapshots : list of (Re, kappa)
        The parameter points of the snapshots, in the order they were added.
    history : list of (Re, kappa, estimate, error)
        Per added snapshot after the start: its point, the estimate there, and the true relative
        error of the reduced model before it was added (against the snapshot's direct solve).
    final_check : (Re, kappa, error) or None
        The closing check against a direct solve at a point that is not a snapshot.
    """

    def __init__(self, solver, reynolds, kappas=(0.0,), tol: float = DEFAULT_TOL,
                 max_snapshots: int = 60):
        self.solver = solver
        self.tol = float(tol)
        re = np.unique(np.asarray(reynolds, dtype=float).ravel())
        if re.size == 0 or not np.all(np.isfinite(re)) or re.min() <= 0:
            raise ValueError("reynolds must be finite and > 0")
        kap = np.unique(np.asarray(kappas, dtype=float).ravel())
        if kap.size == 0 or not np.all(np.isfinite(kap)) or kap.min() < 0:
            raise ValueError("axial_wavenumber must be finite and >= 0")
        self.axial = bool(kap.max() > 0.0)
        if self.axial and kap.min() == 0.0:
            raise ValueError("axial_wavenumber: kappa = 0 (2D space) and kappa > 0 (2.5D space) "
                             "need separate reduced models")
        self.joint = kap.size > 1  # one model over several kappas (see the module notes)
        self.op = solver._operator(self.axial)
        self._re_c = math.sqrt(re.min() * re.max())
        with _threads(solver.threads):
            self._setup()
            self._greedy(re, kap, int(max_snapshots))

    # ---------------------------------------------------------------- offline
    def _setup(self):
        op = self.op
        k0, mass, k1 = (None if m is None else _scipy_matrix(m) for m in op.affine_parts())
        self._mats = [k0, mass] + ([k1] if k1 is not None else [])
        free = np.array(list(op.space.FreeDofs(False)), dtype=bool)
        if not self.axial:
            free[op.n_velocity] = False  # the pinned pressure dof (StokesSolver, k = 0)
        self._free = free
        self._lift = np.array(op.lift.FV().NumPy()).real  # e_y on the section: real
        self._direct: list[complex] = []
        self.snapshots: list[tuple[float, float]] = []
        self.history: list[tuple[float, float, float, float]] = []
        self.final_check = None
        n = self._lift.size
        self._basis = np.zeros((n, 0))
        self._scaled = np.zeros((n, 0))  # the basis in weighted coordinates (orthonormal)
        self._scale = None
        sizes = [c.ndof for c in op.space.components]
        edges = np.concatenate([[0], np.cumsum(sizes)])
        self._blocks = list(zip(edges[:-1], edges[1:], strict=True))
        self._products = [np.zeros((n, 0)) for _ in self._mats]  # K V for K in (K0, M, K1)
        self._reduced = [np.zeros((0, 0)) for _ in self._mats]   # V^T K V
        self._lifted = [m @ self._lift for m in self._mats]       # K l
        self._vl = [np.zeros(0) for _ in self._mats]              # V^T K l
        self._ll = [float(self._lift @ kl) for kl in self._lifted]  # l^T K l

    def _coefficients(self, re: float, kap: float):
        """Weights of (K0, M, K1) in A(Re, kap) (eq. R1)."""
        return (1.0, kap * kap - 1j * re, kap)[:len(self._mats)]

    def _apply(self, re: float, kap: float, x: np.ndarray) -> np.ndarray:
        """A(Re, kap) x (eq. R1), real matrices applied to real and imaginary parts."""
        def real_apply(v):
            return sum(c * (m @ v) for c, m in zip(self._coefficients(re, kap), self._mats,
                                                   strict=True))

        if not np.iscomplexobj(x):
            return real_apply(x)
        return real_apply(np.ascontiguousarray(x.real)) + 1j * real_apply(
            np.ascontiguousarray(x.imag))

    def _solve(self, re: float, kap: float):
        """Refined x(Re, kap) (lifting included) and its parameter derivatives."""
        op, solver = self.op, self.solver
        op.set(re, kap)
        inv = op.factor(not self.axial, solver.inverse)
        f = op.lift.CreateVector()
        u = op.lift.CreateVector()

        def solve(rhs):  # A^{-1} rhs on the free dofs by the (condensed) factorisation
            f.FV().NumPy()[:] = np.where(self._free, rhs, 0.0)
            if op.condense:
                f.data += op.a.harmonic_extension_trans * f
                u.data = inv * f
                u.data += op.a.harmonic_extension * u
                u.data += op.a.inner_solve * f
            else:
                u.data = inv * f
            return np.where(self._free, u.FV().NumPy(), 0.0)

        x = self._lift.astype(complex)
        scale = np.linalg.norm(self._apply(re, kap, self._lift)[self._free])
        residual = np.inf
        for _ in range(1 + MAX_REFINEMENT):  # the solve, then refinement (full residual)
            r = -self._apply(re, kap, x)
            norm = np.linalg.norm(r[self._free]) / scale
            if norm <= REFINED_RESIDUAL or not norm < 0.9 * residual:
                break  # converged, or not contracting (a broken factorisation: see _good)
            residual = norm
            x = x + solve(r)
        rhs = [1j * (self._mats[1] @ x)]  # dx/dRe: A y = i M x
        if self.joint:  # dx/dkap: A y = -(K1 + 2 kap M) x
            rhs.append(-(self._apply_part(2, x) + 2.0 * kap * self._apply_part(1, x)))
        vectors = [x - self._lift]
        for b in rhs:
            y = solve(b)
            norm = np.linalg.norm(y)
            vectors.append(y / norm if np.isfinite(norm) and norm > 0 else y)
        return x, vectors

    def _apply_part(self, i: int, x: np.ndarray) -> np.ndarray:
        m = self._mats[i]
        return m @ x.real + 1j * (m @ x.imag)

    def _good(self, re: float, kap: float, x: np.ndarray, vectors) -> bool:
        """Finite vectors and a refined residual below :data:`SNAPSHOT_RESIDUAL`."""
        if not all(np.all(np.isfinite(v)) for v in vectors):
            return False
        scale = np.linalg.norm(self._apply(re, kap, self._lift)[self._free])
        res = np.linalg.norm(self._apply(re, kap, x)[self._free])
        return bool(res <= SNAPSHOT_RESIDUAL * scale)

    def _add_snapshot(self, re: float, kappa: float) -> complex:
        """Factorise at (Re, kappa), extend the basis; returns the direct Gamma there."""
        kap = 0.5 * kappa
        x, vectors = self._solve(re, kap)
        if not self._good(re, kap, x, vectors) and self.solver.inverse == "sparsecholesky":
            warnings.warn(
                f"sparsecholesky (LDL^T without pivoting) broke down at Re = {re:.3g}, kappa = "
                f"{kappa:.3g}; switching this solver to umfpack", RuntimeWarning, stacklevel=4)
            self.solver.inverse = "umfpack"
            for o in self.solver._ops.values():
                o.factors.clear()
            x, vectors = self._solve(re, kap)
        if not self._good(re, kap, x, vectors):
            raise FloatingPointError(f"the snapshot solve failed at Re = {re!r}, "
                                     f"kappa = {kappa!r}")
        self.snapshots.append((float(re), float(kappa)))
        direct = complex(-self._lift @ self._apply(re, kap, x)) / (1j * math.pi * re)
        self._direct.append(direct)
        new = np.column_stack([c for v in vectors for c in (v.real, v.imag)])
        if self._scale is None:  # unit weight per field (u, w, p) in the first snapshot
            self._scale = np.ones(new.shape[0])
            for lo, hi in self._blocks:
                norm = np.linalg.norm(new[lo:hi, :2])
                if norm > 0:
                    self._scale[lo:hi] = 1.0 / norm
        new = self._scale[:, None] * new  # orthonormalise in the weighted coordinates
        norms = np.linalg.norm(new, axis=0)
        new = new[:, norms > 0] / norms[norms > 0]
        scaled = self._scaled
        for _ in range(2):  # classical Gram-Schmidt, twice (numerically orthogonal)
            new = new - scaled @ (scaled.T @ new)
        q, rr = np.linalg.qr(new)
        q = q[:, np.abs(np.diag(rr)) > 1e-10]  # what is left of unit columns: drop below 1e-10
        self._scaled = np.column_stack([scaled, q])
        q = q / self._scale[:, None]
        basis = self._basis
        for i, m in enumerate(self._mats):  # the reduced matrices, by blocks
            mq = m @ q
            off = basis.T @ mq
            self._reduced[i] = np.block([[self._reduced[i], off], [off.T, q.T @ mq]])
            self._products[i] = np.column_stack([self._products[i], mq])
            self._vl[i] = np.concatenate([self._vl[i], q.T @ self._lifted[i]])
        self._basis = np.column_stack([basis, q])
        return direct

    def _greedy(self, re: np.ndarray, kap: np.ndarray, max_snapshots: int):
        lo, hi = float(re.min()), float(re.max())
        decades = max(math.log10(hi / lo), 1e-12)
        grid = np.geomspace(lo, hi, max(2, int(math.ceil(decades * CANDIDATES_PER_DECADE)) + 1))
        cand_re = np.unique(np.concatenate([grid, re]))
        starts = [(r, k) for k in sorted({kap[0], kap[-1]}) for r in sorted({lo, hi})]
        for r, k in starts:
            self._add_snapshot(r, k)
        previous = self.gamma_grid(cand_re, kap)
        self._add_snapshot(self._re_c, float(kap[np.argmin(np.abs(kap - np.median(kap)))]))
        best, stalled = np.inf, 0
        while len(self.snapshots) < max_snapshots:
            current = self.gamma_grid(cand_re, kap)
            est = _relative_change(current, previous)
            for r, k in self.snapshots:
                est[(kap == k)[:, None] & (cand_re == r)[None, :]] = 0.0
            worst = float(est.max())
            if worst <= self.tol or (stalled >= 3 and best <= 10.0 * self.tol):
                if self._final_check(cand_re, kap, est, current):
                    return
                previous = current
                continue
            stalled = stalled + 1 if worst >= best else 0
            best = min(best, worst)
            for i, j in self._pick(est, cand_re, kap):
                before = complex(current[i, j])
                direct = self._add_snapshot(float(cand_re[j]), float(kap[i]))
                err = float(_relative_change(np.array([before]), np.array([direct]))[0])
                self.history.append((float(cand_re[j]), float(kap[i]), float(est[i, j]), err))
            previous = current
        raise SolverError(f"the reduced model did not reach tol = {self.tol:g} with "
                           f"{max_snapshots} snapshots (last estimate {best:.2e})")

    def _pick(self, est, cand_re, kap):
        """Up to :data:`BATCH` candidates: the worst, then the worst away from those chosen
        (half a decade in Re or a quarter of the kappa range)."""
        lre = np.log10(cand_re)[None, :]
        span = max(float(kap[-1] - kap[0]), 1e-300)
        est = est.copy()
        chosen = []
        while len(chosen) < BATCH:
            i, j = np.unravel_index(int(np.argmax(est)), est.shape)
            if est[i, j] <= self.tol:
                break
            chosen.append((int(i), int(j)))
            near = (np.abs(lre - lre[0, j]) < 0.5) & (np.abs(kap - kap[i])[:, None] < 0.25 * span)
            est[near] = 0.0
        return chosen

    def _final_check(self, cand_re, kap, est, current) -> bool:
        """Direct solve at the non-snapshot candidate of largest estimate; True if it agrees."""
        mask = np.ones_like(est, dtype=bool)
        for r, k in self.snapshots:
            mask[(kap == k)[:, None] & (cand_re == r)[None, :]] = False
        if not mask.any():
            return True
        i, j = np.unravel_index(int(np.argmax(np.where(mask, est + 1e-300, -1.0))), est.shape)
        direct = self._add_snapshot(float(cand_re[j]), float(kap[i]))
        err = float(_relative_change(np.array([current[i, j]]), np.array([direct]))[0])
        self.final_check = (float(cand_re[j]), float(kap[i]), err)
        self.history.append((float(cand_re[j]), float(kap[i]), float(est[i, j]), err))
        return err <= 10.0 * self.tol

    # ---------------------------------------------------------------- online
    @property
    def size(self) -> int:
        """Dimension of the reduced basis (real columns)."""
        return self._basis.shape[1]

    def gamma_grid(self, reynolds, kappas) -> np.ndarray:
        """Reduced Gamma (eqs. R2, N2) on the grid kappas x reynolds: shape (n_kappa, n_re)."""
        import scipy.linalg as sla

        re = np.asarray(reynolds, dtype=float).ravel()
        out = np.empty((np.size(kappas), re.size), dtype=complex)
        mr = self._reduced[1]
        for i, kappa in enumerate(np.asarray(kappas, dtype=float).ravel()):
            kap = 0.5 * kappa
            c0 = self._coefficients(0.0, kap)  # the Re-independent part
            a0 = sum(c * r for c, r in zip(c0, self._reduced, strict=True))
            vl0 = sum(c * v for c, v in zip(c0, self._vl, strict=True))
            ll0 = sum(c * v for c, v in zip(c0, self._ll, strict=True))
            vl1, ll1 = self._vl[1], self._ll[1]
            lu = sla.lu_factor(a0 - 1j * self._re_c * mr)
            t = sla.lu_solve(lu, mr.astype(complex))
            s, z = sla.schur(t, output="complex")
            g0 = z.conj().T @ sla.lu_solve(lu, -vl0.astype(complex))
            g1 = z.conj().T @ sla.lu_solve(lu, vl1.astype(complex))
            eye = np.eye(s.shape[0])
            for j, r in enumerate(re):  # (A_c - i (Re - Re_c) M_r) c = -(V^T A l)
                y = sla.solve_triangular(eye - 1j * (r - self._re_c) * s, g0 + 1j * r * g1)
                coef = z @ y
                force = -((ll0 - 1j * r * ll1) + (vl0 - 1j * r * vl1) @ coef)
                out[i, j] = force / (1j * math.pi * r)
        return out

    def gamma(self, reynolds, kappa: float | None = None) -> np.ndarray:
        """Reduced Gamma at an array of Re > 0 and one kappa (default: the model's only one)."""
        if kappa is None:
            if self.axial:
                raise ValueError("axial_wavenumber: give the kappa of a 2.5D reduced model")
            kappa = 0.0
        re = np.asarray(reynolds, dtype=float)
        return self.gamma_grid(re.ravel(), [float(kappa)])[0].reshape(re.shape)
