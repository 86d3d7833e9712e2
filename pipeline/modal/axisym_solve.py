"""Axisymmetric modes: every harmonic's eigenpairs below a cut, labelled and paired.

Card
----
Per harmonic m (pipeline.modal.axisym_model), K_m φ = ω² M_m φ reduced by the
boundary and axis conditions φ = T φ_r. One factorisation of K_m − σM_m
(σ < 0, so that the free model's rigid modes keep it positive definite) serves
a Lanczos run (ARPACK mode 3) that is extended, on the same factorisation,
until every mode below ``f_max_hz`` is found; the exact count below the cut
comes from Sylvester's law of inertia (:func:`count_below`). Harmonics are
solved m = 0, 1, ... until a harmonic m ≥ 2 has no mode below the cut
(:func:`solve_variant`), optionally two at a time in forked worker processes.

Solver choice: SuperLU with the symmetric minimum-degree ordering of AᵀA + A
beats PARDISO on these 2D sections (no threading gain, and PARDISO's start-up
per factorisation dominates); ``auto`` picks SuperLU on small sections and
then uses the same ordering, whose fill is about half of SuperLU's default
COLAMD. BLAS runs single-threaded inside ARPACK
(pipeline.core.parallel.openblas_threads).

Each mode is labelled (m, n, family) by pipeline.modal.classify and damped by
eq 1 (pipeline.modal.damping). Wheelset modes come in near-degenerate pairs
(one per wheel, or their symmetric and antisymmetric combinations): ``twin``
holds the index of the partner (−1 if none) and ``wheel1_share`` the fraction
of the wheels' kinetic energy in wheel 1. Labels of the low wheelset modes
reflect the wheel-axle coupling: the wheelset's first bending (wheels tilting)
is labelled (1, 0) axial because the wheels hold most of its kinetic energy;
of the two m = 0 wheel modes (axle still / axle translating) the second has a
nodal circle on the web near the hub and is labelled (0, 1).

Input: a :class:`pipeline.modal.axisym_model.Model`. Output: :class:`Variant`
(all modes of one boundary condition, 3D mass-normalised, SI).
"""

from __future__ import annotations

import contextlib
import math
import multiprocessing as mp
import time
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from pipeline.core import linalg
from pipeline.core.errors import ParameterError, ResultError
from pipeline.core.parallel import openblas_threads
from pipeline.modal.axisym_model import Model, Section, constraint_map, harmonic_matrices
from pipeline.modal.classify import classify
from pipeline.modal.damping import damping_ratio


def _factorize(A, solver: str):
    """Factorise the SPD K − σM: SuperLU with a symmetric ordering, or pipeline.core.linalg.

    SuperLU's default COLAMD column ordering ignores the symmetry; the minimum
    degree ordering of AᵀA + A (``MMD_AT_PLUS_A``, symmetric mode) halves the fill
    on the wheelset section, and with it the cost of each Lanczos step.
    """
    if linalg.resolve_solver(solver, A.shape[0]) == "superlu":  # also "auto" on small sections
        lu = spla.splu(sp.csc_matrix(A), permc_spec="MMD_AT_PLUS_A",
                       options={"SymmetricMode": True})
        return lu.solve

    try:
        return linalg.factorize(A, solver, spd=True)
    except TypeError:  # older linalg without the spd switch
        return linalg.factorize(A, solver)


def count_below(K: sp.spmatrix, M: sp.spmatrix, lam_cut: float) -> int | None:
    """Return the number of eigenvalues of K φ = λ M φ below ``lam_cut`` (Sylvester).

    K − λ_cut M = P L U Pᵀ by SuperLU with a symmetric ordering and diagonal
    pivots only (SymmetricMode, diag_pivot_thresh = 0), so U = D Lᵀ and the
    inertia of K − λ_cut M, i.e. the count of λ < λ_cut, is the number of
    negative diagonal entries of U (Sylvester's law of inertia; e.g. Parlett,
    The Symmetric Eigenvalue Problem, §3.3). None if SuperLU pivoted off the
    diagonal (then the count is not available this way).
    """
    lu = spla.splu(sp.csc_matrix(K - lam_cut * M), permc_spec="MMD_AT_PLUS_A",
                   diag_pivot_thresh=0.0, options={"SymmetricMode": True})
    if not np.array_equal(lu.perm_r, lu.perm_c):
        return None
    return int(np.count_nonzero(lu.U.diagonal() < 0))


def modes_below(K: sp.spmatrix, M: sp.spmatrix, f_max_hz: float, sigma: float,
                k0: int = 12, solver: str = "superlu",
                count_first: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """Return all eigenpairs (ω², φ) with f = ω/2π ≤ f_max_hz, mass-normalised.

    One factorisation of K − σM (σ < 0, SPD) serves a Lanczos run (ARPACK
    mode 3, as pipeline.core.linalg.eigh_shift_invert) for k0 vectors; if that does
    not reach the cut, the exact count below the cut (:func:`count_below`) sets
    k for a second run on the same factorisation. ``count_first``: count
    before any Lanczos run (cheap exit when the harmonic has no mode below the
    cut, as at the end of the harmonic loop).
    """
    n = K.shape[0]
    lam_max = (2 * math.pi * f_max_hz) ** 2
    k = min(k0, n - 2)
    if count_first:
        nb = count_below(K, M, lam_max)
        if nb == 0:
            return np.zeros(0), np.zeros((n, 0))
        if nb is not None:
            k = min(nb + 1, n - 2)  # one above the cut confirms the count
    solve = _factorize((K - sigma * M).tocsr(), solver)
    op = spla.LinearOperator((n, n), matvec=solve, dtype=float)
    with openblas_threads(1):
        lam, phi = _lanczos(K, M, sigma, op, k)
        if lam[-1] <= lam_max and k < n - 2:
            nb = count_below(K, M, lam_max)
            k = min(n - 2, nb + 1 if nb is not None else 2 * k + 4)
            lam, phi = _lanczos(K, M, sigma, op, k)
            while lam[-1] <= lam_max and k < n - 2:  # only without a count
                k = min(n - 2, 2 * k)
                lam, phi = _lanczos(K, M, sigma, op, k)
    keep = lam <= lam_max
    lam, phi = lam[keep], phi[:, keep]
    phi = phi / np.sqrt(np.einsum("ij,ij->j", phi, M @ phi))
    return lam, phi


LANCZOS_SEED = 0  # the start vector's seed (any fixed value: reproducibility only)


def _lanczos(K, M, sigma, op, k):
    """Shift-invert Lanczos for k eigenpairs, sorted by eigenvalue.

    tol 1e-8 (ARPACK's relative Ritz residual): the frequencies are then
    converged far below the discretisation error, with fewer solves than a
    tighter tolerance. The start vector is fixed (seeded), so that a rerun gives
    the same eigenvectors bit for bit: ARPACK's own random start changes their
    signs and the basis of each degenerate pair from run to run.
    """
    v0 = np.random.default_rng(LANCZOS_SEED).standard_normal(K.shape[0])
    lam, phi = spla.eigsh(K, k=k, M=M, sigma=sigma, OPinv=op, which="LM", tol=1e-8, v0=v0)
    order = np.argsort(lam)
    return lam[order], phi[:, order]


def solve_harmonic(model: Model, m: int, f_max_hz: float, bc: str = "free", axis: bool = True,
                   k0: int = 12, solver: str = "superlu", sigma_hz: float = 20.0,
                   count_first: bool = False):
    """Return (f_hz, phi (N, k)) of harmonic m up to f_max_hz, 3D mass-normalised."""
    K, M = harmonic_matrices(model, m)
    T = constraint_map(model, m, bc, axis)
    Kr = (T.T @ K @ T).tocsr()
    Mr = (T.T @ M @ T).tocsr()
    sigma = -(2 * math.pi * sigma_hz) ** 2
    lam, phr = modes_below(Kr, Mr, f_max_hz, sigma, k0=k0, solver=solver,
                           count_first=count_first)
    f = np.sqrt(np.clip(lam, 0.0, None)) / (2 * math.pi)
    return f, T @ phr


WHEEL_NAMES = ("wheel_1", "wheel")  # the wheel whose contact point and surface are stored


def wheel1_name(section: Section) -> str:
    """Return the subdomain name of wheel 1 (``wheel_1`` in a wheelset, else ``wheel``)."""
    for name in WHEEL_NAMES:
        if name in section.subdomains:
            return name
    raise ResultError(f"{section.path}: no physical surface 'wheel' or 'wheel_1'")


def nodal_r_range(section: Section) -> tuple[float, float]:
    """Radii over which nodal circles are counted: web root (hub-web junction) to tread (m)."""
    mesh = section.mesh
    w1 = section.subdomains[wheel1_name(section)]
    r_hi = float(mesh.p[0, mesh.t[:, w1]].max())
    web = [f for name, f in section.boundaries.items() if name.startswith("web")]
    if web:
        f = np.concatenate(web)
        r_lo = float(mesh.p[0, mesh.facets[:, f]].min())
    else:  # no web curves: the whole wheel
        r_lo = float(mesh.p[0, mesh.t[:, w1]].min())
    return r_lo, r_hi


@dataclass
class Variant:
    """All modes of one boundary-condition variant, sorted by frequency (SI)."""

    model: Model
    bc: str
    f_hz: np.ndarray
    m_nd: np.ndarray
    n_nc: np.ndarray
    family: np.ndarray
    zeta: np.ndarray
    phi: np.ndarray  # (N, n) full DOF vectors, 3D mass-normalised
    wheel1_share: np.ndarray
    twin: np.ndarray
    timings: dict[str, float]
    m_max: int


def sample_fields(model: Model):
    """Quadrature-point coordinates, mass weights ρ r dA (kg/rad /ρ) and region masks."""
    b = model.basis
    x = np.asarray(b.global_coordinates())  # (2, nel, nq)
    wq = b.dx * x[0]                   # r dA (m³/rad)
    nel = x.shape[1]
    masks = {}
    for name, el in model.section.subdomains.items():
        mk = np.zeros(nel, bool)
        mk[el] = True
        masks[name] = np.repeat(mk[:, None], x.shape[2], axis=1).ravel()
    return x[0].ravel(), x[1].ravel(), wq.ravel(), masks


def quad_fields(model: Model, phi: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Return (U, V, W) of mode(s) ``phi`` ((N,) or (N, k)) at the quadrature points.

    Flat over (element, point) as :func:`sample_fields`; one sparse product per
    component for all modes at once.
    """
    P = _quad_interpolator(model)
    return P[0] @ phi, P[1] @ phi, P[2] @ phi


def _quad_interpolator(model: Model) -> list[sp.csr_matrix]:
    """Sparse maps DOFs -> (U, V, W) at the quadrature points (cached on the model)."""
    cached = getattr(model, "_qinterp", None)
    if cached is not None:
        return cached
    sb = model.sbasis
    nloc = sb.Nbfun
    nel, nq = sb.dx.shape
    phi = np.stack([np.asarray(sb.basis[i][0]) for i in range(nloc)])  # (nloc, nel, nq)
    rows = np.broadcast_to(np.arange(nel * nq).reshape(1, nel, nq), phi.shape).ravel()
    sd = np.broadcast_to(sb.element_dofs[:, :, None], phi.shape).ravel()
    out = [sp.csr_matrix((phi.ravel(), (rows, 3 * sd + c)), shape=(nel * nq, model.ndof))
           for c in range(3)]
    model._qinterp = out
    return out


#: what the worker processes of :func:`solve_variant` solve (inherited through fork)
_JOB: dict = {}


def _harmonic_job(args: tuple[int, int, bool]) -> tuple[np.ndarray, np.ndarray]:
    m, k0, count_first = args
    j = _JOB
    return solve_harmonic(j["model"], m, j["f_max_hz"], bc=j["bc"], k0=k0, solver=j["solver"],
                          count_first=count_first)


@contextlib.contextmanager
def _harmonic_map(workers: int, **job):
    """Yield ``run(list of (m, k0, count_first)) -> list of (f, phi)``, serial or on a fork pool.

    The harmonics are independent eigenproblems, so ``workers`` processes solve
    ``workers`` of them at a time (the model reaches them by fork, not by
    pickling). Serial when ``workers`` is 1 or fork is unavailable.
    """
    _JOB.update(job)
    try:
        if workers <= 1 or "fork" not in mp.get_all_start_methods():
            yield lambda batch: [_harmonic_job(b) for b in batch]
        else:
            with mp.get_context("fork").Pool(workers) as pool:
                yield lambda batch: pool.map(_harmonic_job, batch, chunksize=1)
    finally:
        _JOB.clear()


def solve_variant(model: Model, bc: str, f_max_hz: float = 6000.0, m_max: int = 40,
                  solver: str = "superlu", progress=None, workers: int = 1) -> Variant:
    """Solve harmonics m = 0, 1, ... until a harmonic (m ≥ 2) has no mode below f_max_hz.

    m_max caps the harmonics (ParameterError if the cap is reached before the
    spectrum is exhausted). ``workers`` > 1 solves that many harmonics at a
    time in worker processes (:func:`_harmonic_map`); the harmonics beyond the
    first empty one are discarded, so the result is the serial one.
    """
    sec = model.section
    r, y, wq, masks = sample_fields(model)
    axle = masks.get("axle", np.zeros(r.shape, bool))
    w1 = masks[wheel1_name(sec)]
    w2 = masks.get("wheel_2")
    r_range = nodal_r_range(sec)
    recs = []
    t_solve = 0.0
    c_solve = time.process_time()
    k0 = 30  # first Lanczos size: above the wheelset's count of m = 0 modes below 6 kHz
    prev = k0  # modes found in the previous harmonic; few -> count before solving
    m = 0
    done = False
    with _harmonic_map(max(1, workers), model=model, f_max_hz=f_max_hz, bc=bc,
                       solver=solver) as run:
        while not done:
            t0 = time.perf_counter()
            batch = [(mm, k0, mm >= 2 and prev <= 2) for mm in range(m, m + max(1, workers))]
            results = run(batch)
            t_solve += time.perf_counter() - t0
            for f, phi in results:
                if progress is not None:
                    progress.update(1, f"m = {m}: {f.size} modes")
                if f.size == 0 and m >= 2:
                    done = True
                    break
                k0 = max(6, f.size + 3)
                prev = f.size
                _classify_harmonic(model, m, f, phi, recs, wq, r, y, axle, w1, w2, r_range)
                m += 1
                if m > m_max:
                    raise ParameterError(f"m_max = {m_max}: harmonic {m_max} still has modes "
                                         f"below {f_max_hz} Hz; raise m_max")
    recs.sort(key=lambda t: (0.0 if t[3] == "rigid" else t[0], t[1]))
    f_hz = np.array([t[0] if t[3] != "rigid" else 0.0 for t in recs])
    fam = np.array([t[3] for t in recs])
    var = Variant(
        model=model, bc=bc, f_hz=f_hz,
        m_nd=np.array([t[1] for t in recs], int), n_nc=np.array([t[2] for t in recs], int),
        family=fam, zeta=np.array([t[4] for t in recs]),
        phi=np.stack([t[5] for t in recs], axis=1),
        wheel1_share=np.array([t[6] for t in recs]),
        twin=-np.ones(len(recs), int),
        timings={"assemble_s": model.assemble_s, "solve_s": t_solve,
                 "solve_and_classify_cpu_s": time.process_time() - c_solve}, m_max=m - 1,
    )
    if w2 is not None:
        _pair_twins(var)
    return var


def _classify_harmonic(model, m, f, phi, recs, wq, r, y, axle, w1, w2, r_range) -> None:
    """Append (f, m, n, family, ζ, φ, wheel-1 share) of each mode of harmonic m to ``recs``."""
    Ua, Va, Wa = quad_fields(model, phi)
    for j in range(f.size):
        U, V, W = Ua[:, j], Va[:, j], Wa[:, j]
        ek = wq * (U**2 + V**2 + W**2)
        e1 = ek[w1].sum()
        e2 = ek[w2].sum() if w2 is not None else 0.0
        share = e1 / (e1 + e2) if e1 + e2 > 0 else 1.0
        wheel = w1 if (w2 is None or share >= 0.5) else w2
        _, n, fam = classify(r, y, U, V, W, m, weight=wq, axle=axle, wheel=wheel,
                             r_range=r_range, f_hz=f[j])
        recs.append((f[j], m, n, fam, damping_ratio(n, fam), phi[:, j], share))


def _pair_twins(var: Variant, rel_tol: float = 0.05) -> None:
    """Pair the near-degenerate wheel-1/wheel-2 modes of a wheelset (same m, n, family)."""
    free = [i for i in range(var.f_hz.size) if var.family[i] not in ("rigid", "axle")]
    used = set()
    for i in free:
        if i in used:
            continue
        best, bestd = -1, rel_tol
        for j in free:
            if j == i or j in used:
                continue
            same = (var.m_nd[j], var.n_nc[j], var.family[j]) == (var.m_nd[i], var.n_nc[i],
                                                                  var.family[i])
            if not same:
                continue
            d = abs(var.f_hz[j] - var.f_hz[i]) / var.f_hz[i]
            if d < bestd:
                best, bestd = j, d
        if best >= 0:
            var.twin[i], var.twin[best] = best, i
            used.update((i, best))
