"""Sparse generalized symmetric eigenproblems K φ = ω² M φ by shift-invert.

Maths
-----
Lanczos (ARPACK mode 3, Ericsson & Ruhe 1980) on the operator
(K − σM)⁻¹ M finds the eigenvalues λ = ω² (rad²/s²) nearest the shift σ;
each Lanczos step is one solve with the factorised K − σM. For a free
structure K is only positive semi-definite (six rigid-body modes, λ = 0), so a
negative shift σ < 0 keeps K − σM symmetric positive definite.

Solvers (chosen by measurement: ``make bench``, results/bench/modal.json)
-----------------------------------------------------------------------
``"pardiso"``  Intel MKL PARDISO through pypardiso's library handle. The
               matrix is passed once as its upper triangle (symmetric storage:
               mtype 2 when K − σM is known to be positive definite, else the
               symmetric indefinite mtype −2), ordered by nested dissection
               (METIS, iparm(2) = 2), zero-based indices (iparm(35) = 1); each
               Lanczos step then calls the solve phase 33 directly, without
               pypardiso's per-call copy and comparison of the matrix (which on
               a 160k-DOF wheel costs more than the triangular solves).
``"superlu"``  SciPy's portable SuperLU (general LU, COLAMD ordering); the
               reference the benchmark compares against.
``"auto"``     PARDISO when it loads, else SuperLU.

Modes are returned mass-normalised (φᵀ M φ = I), sorted by frequency.
"""

from __future__ import annotations

import ctypes

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla

_MKL = {}


def _mkl_pardiso():
    """Return MKL's ``pardiso`` entry point, loaded once (pypardiso finds mkl_rt).

    Loading is cached: locating the library (ctypes.util.find_library) spawns
    processes and costs ~0.1 s, more than a small factorisation.
    """
    if "pardiso" not in _MKL:
        import pypardiso  # lazy: optional solver; without MKL, SuperLU is used

        _MKL["pardiso"] = pypardiso.PyPardisoSolver()._mkl_pardiso
    return _MKL["pardiso"]


def set_threads(n: int) -> None:
    """Set the number of threads MKL (PARDISO) uses in this process (no-op without MKL).

    Forked workers that solve independent problems side by side (e.g.
    pipeline.piezo.cyclic.fork_map) each use cores / workers threads.
    """
    if not _pardiso_available():
        return
    import pypardiso  # lazy: optional solver; without MKL, SuperLU is used

    pypardiso.PyPardisoSolver().libmkl.MKL_Set_Num_Threads(int(max(1, n)))


def _pardiso_available() -> bool:
    if "available" not in _MKL:
        try:
            _mkl_pardiso()
            _MKL["available"] = True
        except Exception:
            _MKL["available"] = False
    return _MKL["available"]


AUTO_PARDISO_MIN_N = 20000
"""``auto`` picks PARDISO only from this many unknowns on: on the small
axisymmetric harmonics (a few thousand DOF) SuperLU factors and solves faster
than PARDISO, whose thread start-up and one-time MKL loading dominate there;
on the 3D wheel PARDISO is much faster (``make bench``: results/bench/modal.json)."""


def resolve_solver(solver: str, n: int | None = None) -> str:
    """Return the concrete solver (``"pardiso"`` or ``"superlu"``) for ``solver``.

    ``auto``: PARDISO if it loads and ``n`` (the matrix size, if given) is at
    least :data:`AUTO_PARDISO_MIN_N`, else SuperLU.
    """
    if solver == "auto":
        if n is not None and n < AUTO_PARDISO_MIN_N:
            return "superlu"
        return "pardiso" if _pardiso_available() else "superlu"
    if solver not in ("pardiso", "superlu"):
        raise ValueError(f"unknown solver {solver!r} (auto, pardiso, superlu)")
    return solver


class PardisoFactor:
    """A factorised symmetric (or complex Hermitian) sparse matrix held by MKL PARDISO.

    Call it to solve.

    Parameters
    ----------
    A
        real symmetric or complex Hermitian sparse matrix (only its upper
        triangle is used).
    spd
        True if ``A`` is positive definite (Cholesky: mtype 2 real, 4 complex);
        else LDLᵀ / LDLᴴ with Bunch-Kaufman pivoting (mtype −2 real, −4 complex
        Hermitian; MKL PARDISO reference, "pardiso" mtype table).
    general
        ``A`` has no symmetry: LU with partial pivoting on the whole matrix
        (mtype 11 real, 13 complex), with PARDISO's unsymmetric defaults
        (pivot perturbation 1e-13, scaling and weighted matching).
    """

    def __init__(self, A: sp.spmatrix, spd: bool = False, general: bool = False):
        self._pardiso = _mkl_pardiso()
        self.dtype = np.dtype(np.complex128 if np.iscomplexobj(A.data if sp.issparse(A) else A)
                              else np.float64)
        cplx = self.dtype.kind == "c"
        U = sp.csr_matrix(A, dtype=self.dtype)
        if not general:
            U = sp.triu(U, format="csr")
        U.sort_indices()
        U.sum_duplicates()
        # PARDISO's symmetric storage needs every diagonal entry stored.
        if not general and np.any(U.diagonal() == 0):
            raise ValueError("PARDISO symmetric storage needs a non-zero diagonal")
        self.n = U.shape[0]
        self.nnz = U.nnz
        self._data = np.ascontiguousarray(U.data)
        self._ia = np.ascontiguousarray(U.indptr, dtype=np.int32)
        self._ja = np.ascontiguousarray(U.indices, dtype=np.int32)
        if general:
            self.mtype = 13 if cplx else 11
        else:
            self.mtype = (2 if spd else -2) * (2 if cplx else 1)
        self._iparm = np.zeros(64, dtype=np.int32)
        self._iparm[0] = 1    # iparm(1): user-supplied values below
        self._iparm[1] = 2    # iparm(2): nested-dissection ordering (METIS)
        # iparm(10) pivot perturbation 1e-8 / 1e-13, iparm(11) scaling and iparm(13)
        # weighted matching off / on: PARDISO's symmetric / unsymmetric defaults
        self._iparm[9] = 13 if general else 8
        self._iparm[10] = 1 if general else 0
        self._iparm[12] = 1 if general else 0
        self._iparm[17] = -1  # iparm(18) < 0: report the non-zeros of the factor
        self._iparm[34] = 1   # iparm(35): zero-based indices
        self._pt = np.zeros(64, dtype=np.int64)
        self._call(12, np.zeros((self.n, 1), dtype=self.dtype))
        # iparm(18) reports the non-zeros of the factor; iparm(15..17) the peak
        # memory of the analysis, the permanent memory and the factorisation (KB).
        self.factor_nnz = int(self._iparm[17])
        self.memory_kb = int(max(self._iparm[14], self._iparm[15] + self._iparm[16]))

    def _call(self, phase: int, b: np.ndarray) -> np.ndarray:
        b = np.asfortranarray(b, dtype=self.dtype)  # complex: pairs of doubles, as MKL's
        x = np.zeros_like(b)
        err = ctypes.c_int32(0)
        i32 = ctypes.POINTER(ctypes.c_int32)
        f64 = ctypes.POINTER(ctypes.c_double)
        nrhs = 1 if b.ndim == 1 else b.shape[1]
        self._pardiso(
            self._pt.ctypes.data_as(ctypes.POINTER(ctypes.c_int64)),
            ctypes.byref(ctypes.c_int32(1)), ctypes.byref(ctypes.c_int32(1)),
            ctypes.byref(ctypes.c_int32(self.mtype)), ctypes.byref(ctypes.c_int32(phase)),
            ctypes.byref(ctypes.c_int32(self.n)), self._data.ctypes.data_as(f64),
            self._ia.ctypes.data_as(i32), self._ja.ctypes.data_as(i32),
            np.zeros(0, dtype=np.int32).ctypes.data_as(i32),
            ctypes.byref(ctypes.c_int32(nrhs)), self._iparm.ctypes.data_as(i32),
            ctypes.byref(ctypes.c_int32(0)), b.ctypes.data_as(f64), x.ctypes.data_as(f64),
            ctypes.byref(err))
        if err.value != 0:
            raise RuntimeError(f"PARDISO phase {phase} failed with error {err.value}"
                               + (" (matrix not positive definite)" if err.value == -4 else ""))
        return x

    def __call__(self, b: np.ndarray) -> np.ndarray:
        """Return x with A x = b (``b`` a vector or an (n, k) array)."""
        b = np.asarray(b)
        if b.dtype.kind == "c" and self.dtype.kind != "c":  # real factor: two real solves
            return self(b.real) + 1j * self(b.imag)
        b = b.astype(self.dtype, copy=False)
        return np.ascontiguousarray(self._call(33, b)).reshape(b.shape)

    def free(self) -> None:
        """Release PARDISO's memory for this factor."""
        if self._pt.any():
            self._call(-1, np.zeros((self.n, 1), dtype=self.dtype))
            self._pt[:] = 0

    def __del__(self):
        try:
            self.free()
        except Exception:
            pass


def factorize(A: sp.spmatrix, solver: str = "auto", spd: bool = False, general: bool = False):
    """Return a function ``x = solve(b)`` for the symmetric (or complex Hermitian) sparse ``A``.

    ``b`` may be a vector or a 2D array of right-hand sides, real or complex. ``spd=True``
    declares ``A`` positive definite (PARDISO then uses Cholesky); ``general=True`` takes
    ``A`` without any symmetry (LU; SuperLU always is one).
    """
    solver = resolve_solver(solver, A.shape[0])
    if solver == "pardiso":
        return PardisoFactor(A, spd=spd, general=general)
    lu = spla.splu(sp.csc_matrix(A))
    if np.iscomplexobj(A.data if sp.issparse(A) else A):
        return lu.solve

    def solve(b):  # a real factor solves complex right-hand sides part by part
        b = np.asarray(b)
        if b.dtype.kind == "c":
            return lu.solve(np.ascontiguousarray(b.real)) + 1j * lu.solve(
                np.ascontiguousarray(b.imag))
        return lu.solve(b)

    return solve


def eigh_shift_invert(K: sp.spmatrix, M: sp.spmatrix, k: int, sigma: float,
                      solver: str = "auto", tol: float = 0.0,
                      solve=None, spd: bool | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Return the ``k`` eigenpairs (ω², φ) of K φ = ω² M φ nearest ``sigma``.

    Lanczos on the operator (K − σM)⁻¹ M (ARPACK mode 3).

    Parameters
    ----------
    K, M
        symmetric stiffness (N/m) and positive definite mass (kg) matrices.
    k
        number of eigenpairs.
    sigma
        shift in (rad/s)²; choose it below the lowest wanted eigenvalue, and
        negative for free structures (rigid-body modes have ω² = 0).
    solver
        ``auto``, ``pardiso`` or ``superlu`` (ignored when ``solve`` is given).
    solve
        an existing factorisation of K − σM (from :func:`factorize`), reused
        so that several calls (e.g. a growing ``k``) factorise only once.
    spd
        whether K − σM is positive definite; default: ``sigma < 0`` (true for
        any K positive semi-definite).

    Returns
    -------
    lam : (k,) ω² in (rad/s)², ascending
    phi : (n, k) mass-normalised modes
    """
    n = K.shape[0]
    if solve is None:
        solve = factorize(K - sigma * M, solver, spd=(sigma < 0) if spd is None else spd)
    op = spla.LinearOperator((n, n), matvec=solve, dtype=float)
    v0 = np.random.default_rng(0).standard_normal(n)  # fixed start: reproducible runs
    lam, phi = spla.eigsh(K, k=k, M=M, sigma=sigma, OPinv=op, which="LM", tol=tol, v0=v0)
    order = np.argsort(lam)
    lam, phi = lam[order], phi[:, order]
    norms = np.sqrt(np.einsum("ij,ij->j", phi, M @ phi))
    return lam, phi / norms


def eigh_below(K: sp.spmatrix, M: sp.spmatrix, lam_max: float, sigma: float, solver: str = "auto",
               solve=None, block: int = 16, tol: float = 1e-10, max_dim: int = 2000,
               seed: int = 0, n_above: int = 1,
               info: dict | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Return every eigenpair of K φ = λ M φ with λ ≤ ``lam_max`` (plus ``n_above`` more).

    Block shift-invert Krylov method (block Arnoldi with full, twice-repeated
    M-orthogonalisation, i.e. a block Lanczos process without the loss of
    orthogonality; Golub & Van Loan, Matrix Computations, 4th ed., §10.3):
    the subspace span{X₀, S X₀, S² X₀, ...}, S = (K − σM)⁻¹ M, is grown one
    block of ``block`` vectors at a time. The projected operator
    H = Qᵀ M S Q (Q M-orthonormal) has Ritz values ν = 1/(λ − σ); a Ritz pair
    is converged when its residual ‖S x − ν x‖_M = ‖R_last y_last‖ is below
    ``tol`` ν. Growth stops when every Ritz value with λ ≤ ``lam_max`` and
    ``n_above`` beyond it have converged.

    Why blocks: one triangular solve with b right-hand sides costs far less
    than b single solves (the factor is read once per block), and
    degenerate pairs (the twins of every m ≥ 1 wheel mode, the six rigid
    modes) are captured without restarts. σ < 0 and K positive semi-definite
    make K − σM positive definite.

    Returns λ (k,) ascending and φ (n, k) with φᵀ M φ = I; ``info`` (if given)
    receives the subspace dimension, the number of solves and block solves.
    """
    n = K.shape[0]
    if solve is None:
        solve = factorize(K - sigma * M, solver, spd=sigma < 0)
    max_dim = min(max_dim, n)
    rng = np.random.default_rng(seed)
    # column-major: only the columns in use are ever touched, so resident
    # memory is n·d·8 bytes for the d vectors built, not n·max_dim·8
    Q = np.empty((n, max_dim), order="F")
    H = np.zeros((max_dim + block, max_dim + block))
    W, _, _ = _m_orthonormalize(Q, 0, M, rng.standard_normal((n, block)))
    d = W.shape[1]
    Q[:, :d] = W
    starts = [0]
    nu_min = 1.0 / (lam_max - sigma)
    n_solves = n_blocks = 0
    while True:
        j0 = starts[-1]
        Wj = solve(M @ Q[:, j0:d])
        Wj = Wj.reshape(n, -1)
        n_solves += Wj.shape[1]
        n_blocks += 1
        Wn, C, R = _m_orthonormalize(Q, d, M, Wj)
        H[:d, j0:d] = C
        b_new = min(Wn.shape[1], max_dim - d)
        # Ritz values of the current subspace (H[:d, :d] is complete). The
        # full eigendecomposition (for the residuals) is computed only once
        # the subspace is at least twice the number of wanted Ritz values:
        # Krylov subspaces need about that much before the last wanted ones
        # converge, and the check costs O(d³).
        Hs = 0.5 * (H[:d, :d] + H[:d, :d].T)
        done = False
        n_wanted = int(np.sum(np.linalg.eigvalsh(Hs) >= nu_min))
        if d >= 2 * (n_wanted + n_above) or b_new == 0:
            nu, Y, res, conv, wanted, above, done = _ritz_check(Hs, R, j0, d, nu_min, tol, n_above)
            if done or b_new == 0:
                break
        H[d:d + b_new, j0:d] = R[:b_new]
        Q[:, d:d + b_new] = Wn[:, :b_new]
        starts.append(d)
        d += b_new
    if not done:
        raise RuntimeError(f"block Krylov: not converged within {max_dim} vectors "
                           f"({int(conv[wanted].sum())} of {int(wanted.sum())} wanted converged)")
    sel = np.concatenate([np.flatnonzero(wanted), above])
    lam, X = _rayleigh_ritz(K, M, Q[:, :d] @ Y[:, sel])
    if info is not None:
        info.update({"krylov_dim": int(d), "n_solves": int(n_solves),
                     "n_block_solves": int(n_blocks), "block": int(block),
                     "max_rel_residual": float(np.max(res[sel] / np.abs(nu[sel])))})
    return lam, X


def _m_orthonormalize(Q: np.ndarray, d: int, M, W: np.ndarray):
    """M-orthogonalise W against Q[:, :d] (two passes) and within itself; return (Wn, C, R).

    W = Q[:, :d] C + Wn R with Wn M-orthonormal; directions of W whose M-norm is below
    1e-20 of the largest are dropped.
    """
    C = np.zeros((d, W.shape[1]))
    for _ in range(2):
        if d:
            c = Q[:, :d].T @ (M @ W)
            W -= Q[:, :d] @ c
            C += c
    G = W.T @ (M @ W)
    s, U = np.linalg.eigh(0.5 * (G + G.T))
    keep = s > 1e-20 * max(s.max(), 1e-300)
    R = np.sqrt(s[keep])[:, None] * U[:, keep].T           # W = Wn R
    Wn = W @ (U[:, keep] / np.sqrt(s[keep]))
    return Wn, C, R


def _ritz_check(Hs, R, j0, d, nu_min, tol, n_above):
    """Ritz pairs of the projected operator Hs and their convergence.

    Returns (ν descending, Y, residuals, converged, wanted, the n_above indices beyond
    the wanted ones, done): a pair is converged when ‖R Y[j0:d]‖ ≤ tol |ν|.
    """
    nu, Y = np.linalg.eigh(Hs)
    nu, Y = nu[::-1], Y[:, ::-1]
    res = np.linalg.norm(R @ Y[j0:d, :], axis=0) if R.size else np.zeros(d)
    conv = res <= tol * np.abs(nu)
    wanted = nu >= nu_min
    above = np.flatnonzero(~wanted)[:n_above]
    done = bool(wanted.any() and conv[wanted].all() and above.size == n_above
                and conv[above].all())
    return nu, Y, res, conv, wanted, above, done


def _rayleigh_ritz(K, M, X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Return the Rayleigh-Ritz pairs of (K, M) on span(X), sorted ascending.

    Gives exact M-orthonormality and the Rayleigh quotients λ = xᵀKx (accurate to the
    square of the residual).
    """
    Kx = X.T @ (K @ X)
    Mx = X.T @ (M @ X)
    lam, Z = sla.eigh(0.5 * (Kx + Kx.T), 0.5 * (Mx + Mx.T))
    X = X @ Z
    order = np.argsort(lam)
    return lam[order], X[:, order]
