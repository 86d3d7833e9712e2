"""Coupled piezo-elastic finite elements with equipotential electrodes and circuits.

Discretisation (Allik & Hughes 1970; forms in :mod:`pipeline.core.forms`): P2
tetrahedra for the displacement u (m) in every solid and for the potential φ (V)
in the piezoelectric regions only. The assembled system is

    [ K_uu   K_uφ ] [u]   [ f ]
    [ K_φu  −K_φφ ] [φ] = [−q ]                                        (1)

The potential unknowns of the regions are split into
  g  ground-electrode dofs (bonded face): φ = 0;
  h  hot-electrode dofs: φ_h = P V, P (n_h × n_c) maps the circuit voltages V
     (one unknown per circuit) onto the hot electrodes, with the polarity s = ±1
     of each region in its circuit: P[h, c] = s_r if dof h lies on the hot
     electrode of region r wired to circuit c. By virtue of the same map the
     circuit charge is Q = Pᵀ q_h (virtual work): the electrode is an
     equipotential conductor and only its total charge is prescribed;
  i  interior dofs: no free charge, q_i = 0.

Eliminating φ_i exactly (static condensation; no inertia in the electric field)
gives the two-port model in (u, V)

    (K^E − ω² M) u + G V = f,        Q = C^S V − Gᵀ u                  (2)

with K^E = K_uu + K_ui K_ii⁻¹ K_iu the short-circuit stiffness (N/m),
G = (K_uh − K_ui K_ii⁻¹ K_ih) P (N/V), and the clamped (u = 0) capacitance matrix
C^S = Pᵀ (K_hh − K_hi K_ii⁻¹ K_ih) P (F).

* short circuit: V = 0, eigenproblem K^E φ = ω_E² M φ;
* open circuit: Q = 0, K^D = K^E + G (C^S)⁻¹ Gᵀ, eigenproblem for ω_D;
* shunt admittance Y_c(ω) = 1/Z_c(ω) on circuit c: the current out of the hot
  electrode into the shunt is −dQ/dt, so V = −jω Z Q, i.e. Q = −Y V/(jω).

The eigenproblems are solved without forming K^E or K^D (whose condensation
fills the patch blocks densely): shift-invert Lanczos on u with the operator
b ↦ [(A − σB)⁻¹ (b, 0)]_u, A the symmetric indefinite matrix of (1) with the
constraints above and B = diag(M, 0): this is exactly (K^{E|D} − σM)⁻¹ b.

Modal reduced model (short-circuit modes Φ, mass-normalised): with u = Φ q,

    q̈ + Ω² q − Θ V = Φᵀ f,           Q = C^S V + Θᵀ q,  Θ = −Φᵀ G       (3)

Θ (C per unit modal coordinate, kg^-1/2 C) is the charge on each circuit per unit
modal amplitude at zero voltage (pipeline.core.contracts). Open circuit:
eig(Ω² + Θ (C^S)⁻¹ Θᵀ) approximates ω_D² (exact up to modal truncation).

The same functions take one cyclic harmonic of a sector model
(pipeline.piezo.harmonic), whose K, M and K_uφ are complex Hermitian (K_φφ
and P stay real): every transpose above is then the conjugate transpose
(for real matrices the two agree), the factorisation is LDLᴴ and the
eigensolver Arnoldi in the M inner product (:func:`_shift_invert`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from skfem import Basis, ElementTetP2, ElementVector, asm

from pipeline.core import forms
from pipeline.core.linalg import factorize


@dataclass
class ElasticPart:
    """Isotropic elastic solid occupying ``elements`` (tet indices); λ, μ (Pa), ρ (kg/m³)."""

    elements: np.ndarray
    lam: float
    mu: float
    rho: float


@dataclass
class PiezoRegion:
    """One piezoelectric volume with its electrodes.

    Attributes
    ----------
    name : e.g. ``patch_07_front``
    elements : tet indices of the region
    C, e, eps : global-frame tensors C_ijkl (Pa), e_kij (C/m²), ε^S_ij (F/m)
    rho : density (kg/m³)
    hot_facets, ground_facets : mesh facet indices of the two electrodes
    circuit : index of the circuit the hot electrode is wired to
    sign : polarity of the region in its circuit (φ_hot = sign · V_circuit)
    material_key : regions with the same key share C, e, ε (assembled together)
    """

    name: str
    elements: np.ndarray
    C: np.ndarray
    e: np.ndarray
    eps: np.ndarray
    rho: float
    hot_facets: np.ndarray
    ground_facets: np.ndarray
    circuit: int
    sign: float = 1.0
    material_key: str = ""


@dataclass
class Assembled:
    """Assembled blocks of (1) and the dof partition."""

    K: sp.csr_matrix          # K_uu (N/m)
    M: sp.csr_matrix          # M (kg)
    Kup: sp.csr_matrix        # K_uφ restricted to the used potential dofs (N/V)
    Kpp: sp.csr_matrix        # K_φφ (F)
    g: np.ndarray             # local potential indices: ground
    h: np.ndarray             # hot
    i: np.ndarray             # interior
    P: sp.csr_matrix          # (n_h, n_c) circuit map
    h_region: np.ndarray      # region index of each hot dof
    n_circuits: int
    ubasis: Basis = field(repr=False)
    n_regions: int = 0
    T: sp.csr_matrix | None = field(default=None, repr=False)  # cyclic: sector dofs = T x (complex)

    @property
    def n_u(self) -> int:
        """Number of displacement dofs."""
        return self.K.shape[0]


def _facet_dofs(sbasis: Basis, facets: np.ndarray) -> np.ndarray:
    return np.unique(sbasis.get_dofs(facets=np.asarray(facets, dtype=np.int64)).all())


def assemble(mesh, parts: list[ElasticPart], regions: list[PiezoRegion],
             n_circuits: int) -> Assembled:
    """Assemble K_uu, M, K_uφ, K_φφ and the circuit map for ``mesh`` (skfem MeshTet).

    Stiffness-like forms use quadrature order 2 (exact for P2 on straight
    tetrahedra), the mass order 4 (exact).
    """
    ev, es = ElementVector(ElementTetP2()), ElementTetP2()
    ub = Basis(mesh, ev, intorder=2)
    sb = Basis(mesh, es, intorder=2)
    K = sp.csr_matrix((ub.N, ub.N))
    M = sp.csr_matrix((ub.N, ub.N))
    for part in parts:
        if len(part.elements) == 0:
            continue
        b2 = Basis(mesh, ev, elements=part.elements, intorder=2)
        b4 = Basis(mesh, ev, elements=part.elements, intorder=4)
        K = K + asm(forms.elastic_stiffness(part.lam, part.mu), b2)
        M = M + asm(forms.mass(part.rho), b4)
    groups: dict[str, list[PiezoRegion]] = {}
    for r in regions:
        groups.setdefault(r.material_key or r.name, []).append(r)
    Kup = sp.csr_matrix((ub.N, sb.N))
    Kpp = sp.csr_matrix((sb.N, sb.N))
    for rs in groups.values():
        el = np.concatenate([r.elements for r in rs])
        r0 = rs[0]
        bu2 = Basis(mesh, ev, elements=el, intorder=2)
        bu4 = Basis(mesh, ev, elements=el, intorder=4)
        bp2 = Basis(mesh, es, elements=el, intorder=2)
        K = K + asm(forms.piezo_stiffness(r0.C), bu2)
        M = M + asm(forms.mass(r0.rho), bu4)
        Kup = Kup + asm(forms.piezo_coupling(r0.e), bp2, bu2)
        Kpp = Kpp + asm(forms.permittivity(r0.eps), bp2)
    # used potential dofs (those of piezo elements), global -> local
    used = np.unique(np.concatenate([sb.element_dofs[:, r.elements].ravel() for r in regions]))
    loc = -np.ones(sb.N, dtype=np.int64)
    loc[used] = np.arange(len(used))
    g_glob = np.unique(np.concatenate([_facet_dofs(sb, r.ground_facets) for r in regions]))
    h_list, h_reg, h_val, h_circ = [], [], [], []
    for k, r in enumerate(regions):
        hd = _facet_dofs(sb, r.hot_facets)
        if np.intersect1d(hd, g_glob).size:
            raise ValueError(f"{r.name}: hot and ground electrodes share nodes")
        h_list.append(hd)
        h_reg.append(np.full(len(hd), k))
        h_val.append(np.full(len(hd), float(r.sign)))
        h_circ.append(np.full(len(hd), r.circuit))
    h_glob = np.concatenate(h_list)
    if len(np.unique(h_glob)) != len(h_glob):
        raise ValueError("hot electrodes of different regions share nodes")
    if np.any(loc[g_glob] < 0) or np.any(loc[h_glob] < 0):
        raise ValueError("electrode facets do not belong to the piezo regions")
    g = loc[g_glob]
    h = loc[h_glob]
    mask = np.ones(len(used), dtype=bool)
    mask[g] = False
    mask[h] = False
    i = np.flatnonzero(mask)
    P = sp.csr_matrix((np.concatenate(h_val), (np.arange(len(h)), np.concatenate(h_circ))),
                      shape=(len(h), n_circuits))
    Kpp = Kpp.tocsr()[used][:, used]
    return Assembled(K=K.tocsr(), M=M.tocsr(), Kup=Kup.tocsr()[:, used], Kpp=Kpp,
                     g=g, h=h, i=i, P=P, h_region=np.concatenate(h_reg), n_circuits=n_circuits,
                     ubasis=ub, n_regions=len(regions))


def potential_scale(a: Assembled) -> float:
    """Return s = √(mean diag K_uu / mean diag K_φφ) (V per scaled unit).

    K_uu (~1e9 N/m) and K_φφ (~1e-10 F) differ by ~20 orders of magnitude; a
    pivoting LDLᵀ (PARDISO's symmetric indefinite mode perturbs pivots below
    1e-13·‖A‖) would be inaccurate on the raw saddle-point matrix. With
    φ = s φ̃ the blocks become K_uu, s K_uφ, s² K_φφ, all of one order.
    """
    ku = float(np.mean(np.abs(a.K.diagonal())))
    kp = float(np.mean(np.abs(a.Kpp.diagonal())))
    return float(np.sqrt(ku / kp))


def system(a: Assembled, condition: str, scaled: bool = True) -> tuple[sp.csr_matrix, np.ndarray]:
    """Return (A, d): the symmetric indefinite matrix of (1) in the unknowns of ``condition``.

    condition
        ``short``: (u, φ_i), V = 0.  ``open``: (u, φ_i, V), Q = 0, one V per
        circuit. ``free``: (u, φ_i, φ_h), the hot-electrode nodes left free with
        zero nodal charge (no equipotential constraint; a deliberately wrong
        model used to show that the constraint matters).
    scaled
        if true, A = D A_phys D with D = diag(d), d = 1 on u and s
        (:func:`potential_scale`) on the electrical unknowns: solve
        A_phys x = b as x = d · A⁻¹ (d · b).
    """
    Ku, Kp = a.Kup, a.Kpp
    if condition == "short":
        f = a.i
        blocks = [[a.K, Ku[:, f]], [Ku[:, f].conj().T, -Kp[f][:, f]]]
    elif condition == "free":
        f = np.concatenate([a.i, a.h])
        blocks = [[a.K, Ku[:, f]], [Ku[:, f].conj().T, -Kp[f][:, f]]]
    elif condition == "open":
        i, h, P = a.i, a.h, a.P
        KuV = Ku[:, h] @ P
        KiV = Kp[i][:, h] @ P
        KVV = P.T @ Kp[h][:, h] @ P
        blocks = [[a.K, Ku[:, i], KuV], [Ku[:, i].conj().T, -Kp[i][:, i], -KiV],
                  [KuV.conj().T, -KiV.T, -KVV]]
    else:
        raise ValueError(f"unknown condition {condition!r} (short, open, free)")
    A = sp.bmat(blocks, format="csr")
    d = np.ones(A.shape[0])
    if scaled:
        d[a.n_u:] = potential_scale(a)
        Dm = sp.diags(d)
        A = (Dm @ A @ Dm).tocsr()
    return A, d


def factorize_system(a: Assembled, condition: str, shift: float = 0.0, solver: str = "auto"):
    """Return ``x = solve(b)`` for (A_phys − shift·B) x = b, B = diag(M, 0) (scaled matrix)."""
    A, d = system(a, condition)
    n_u = a.n_u
    B = sp.block_diag([a.M, sp.csr_matrix((A.shape[0] - n_u, A.shape[0] - n_u))], format="csr")
    inner = factorize((A - shift * B).tocsr(), solver)

    def solve(b):
        b = np.asarray(b)
        db = b * (d if b.ndim == 1 else d[:, None])
        x = inner(db).reshape(db.shape)
        return x * (d if b.ndim == 1 else d[:, None])

    solve.n = A.shape[0]  # type: ignore[attr-defined]
    solve.inner = inner  # type: ignore[attr-defined]
    return solve


def modes(a: Assembled, condition: str, k: int, sigma: float, solver: str = "auto",
          tol: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Return (ω² (rad/s)², Φ (n_u, k) mass-normalised) for ``condition`` (see :func:`system`).

    Shift-invert Lanczos on u with the condensed operator (K^{E|D} − σ M)⁻¹.
    """
    solve = factorize_system(a, condition, sigma, solver)
    n_u = a.n_u
    pad = np.zeros(solve.n - n_u)

    def opinv(b):
        return solve(np.concatenate([np.ravel(b), pad]))[:n_u]

    lam, phi = _shift_invert(a, opinv, k, sigma, tol)
    if hasattr(solve.inner, "free"):
        solve.inner.free()
    return lam, phi


def _shift_invert(a: Assembled, opinv, k: int, sigma: float, tol: float):
    """Return the k eigenpairs (ω² ascending, Φ with Φᴴ M Φ = I) nearest σ, ``opinv`` = (K − σM)⁻¹.

    Real K, M: Lanczos (ARPACK dsaupd, mode 3). Complex Hermitian K, M (one
    cyclic harmonic, pipeline.piezo.harmonic): implicitly restarted Arnoldi
    (ARPACK znaupd, mode 3) in the M inner product; the eigenvalues of a
    Hermitian pencil are real, so the rounding-level imaginary parts are dropped.
    """
    n_u = a.n_u
    cplx = np.iscomplexobj(a.K.data) or np.iscomplexobj(a.M.data)
    op = spla.LinearOperator((n_u, n_u), matvec=opinv, dtype=complex if cplx else float)
    # a fixed start vector: ARPACK's default is random, so the last digits (and, on a
    # badly shifted problem, which vectors converge) would change from run to run
    v0 = np.random.default_rng(0).standard_normal(n_u)
    if cplx:
        lam, phi = spla.eigs(a.K, k=k, M=a.M, sigma=sigma, OPinv=op, which="LM", tol=tol,
                             v0=v0.astype(complex))
        lam = lam.real
    else:
        lam, phi = spla.eigsh(a.K, k=k, M=a.M, sigma=sigma, OPinv=op, which="LM", tol=tol,
                              v0=v0)
    order = np.argsort(lam)
    lam, phi = lam[order], phi[:, order]
    return lam, phi / np.sqrt(np.einsum("ij,ij->j", phi.conj(), a.M @ phi).real)


def modes_short_open(a: Assembled, k: int, sigma: float, solver: str = "auto",
                     tol: float = 0.0, loads: np.ndarray | None = None) -> dict:
    """Short- and open-circuit modes from ONE factorisation (exact, rank-c update).

    K^D = K^E + G (C^S)⁻¹ Gᵀ is a rank-c update of K^E, so with A = K^E − σM
    (Woodbury):  (K^D − σM)⁻¹ = A⁻¹ − A⁻¹G (C^S + Gᵀ A⁻¹ G)⁻¹ Gᵀ A⁻¹, where
    A⁻¹G = −X_u, X the static short-circuit response to V = I, and
    C^S + Gᵀ A⁻¹ G = C_free(σ). The open-circuit Lanczos then reuses the short
    factor: one factorisation instead of two, and no dense circuit rows in it.
    Returns {"short": (ω², Φ), "open": (ω², Ψ), "C_free": C_free(σ), "X_u": X_u};
    with ``loads`` (n_u, l) force vectors also "u_loads": (K^E − σM)⁻¹ loads at
    V = 0 (the static short-circuit response, from the same factor).
    """
    solve = factorize_system(a, "short", sigma, solver)
    n_u, n = a.n_u, solve.n
    KuhP = (a.Kup[:, a.h] @ a.P).toarray()
    KihP = (a.Kpp[a.i][:, a.h] @ a.P).toarray()
    X = solve(np.vstack([-KuhP, KihP]))
    Xu, Xi = X[:n_u], X[n_u:]
    Cf = (a.P.T @ (a.Kpp[a.h][:, a.h] @ a.P)).toarray() + KihP.T @ Xi - KuhP.conj().T @ Xu
    Cf = 0.5 * (Cf + Cf.conj().T)
    pad = np.zeros(n - n_u)

    def short_op(b):
        return solve(np.concatenate([np.ravel(b), pad]))[:n_u]

    def open_op(b):
        b = np.ravel(b)
        return short_op(b) - Xu @ np.linalg.solve(Cf, Xu.conj().T @ b)

    out = {"C_free": Cf, "X_u": Xu}
    if loads is not None:
        L = np.asarray(loads, dtype=float).reshape(n_u, -1)
        out["u_loads"] = solve(np.vstack([L, np.zeros((n - n_u, L.shape[1]))]))[:n_u]
    for name, op in (("short", short_op), ("open", open_op)):
        out[name] = _shift_invert(a, op, k, sigma, tol)
    if hasattr(solve.inner, "free"):
        solve.inner.free()
    return out


@dataclass
class TwoPort:
    """The condensed electrical side of (2): interior potentials eliminated."""

    a: Assembled
    solve_ii: object

    @classmethod
    def of(cls, a: Assembled, solver: str = "auto") -> TwoPort:
        """Factorise K_ii (SPD) once."""
        return cls(a=a, solve_ii=factorize(a.Kpp[a.i][:, a.i], solver))

    def clamped_capacitance(self) -> np.ndarray:
        """Return C^S = Pᵀ (K_hh − K_hi K_ii⁻¹ K_ih) P (F), (n_c, n_c)."""
        a = self.a
        Kih_P = (a.Kpp[a.i][:, a.h] @ a.P).toarray()
        X = self.solve_ii(Kih_P).reshape(len(a.i), -1)
        C = (a.P.T @ (a.Kpp[a.h][:, a.h] @ a.P)).toarray() - Kih_P.T @ X
        return 0.5 * (C + C.T)

    def free_capacitance(self, sigma: float, solver: str = "auto") -> np.ndarray:
        """Return the static capacitance matrix with the structure free to deform (F).

        C_free = C^S + Gᵀ (K^E − σ M)⁻¹ G, from the static solve of (1) with V = I
        and f = 0 (the shift σ ≤ 0 regularises the rigid-body modes of a free
        structure; G V is self-equilibrated, so they are not excited).
        """
        a = self.a
        n_u = a.n_u
        KuhP = (a.Kup[:, a.h] @ a.P).toarray()
        KihP = (a.Kpp[a.i][:, a.h] @ a.P).toarray()
        rhs = np.vstack([-KuhP, KihP])
        X = factorize_system(a, "short", sigma, solver)(rhs)
        Xu, Xi = X[:n_u], X[n_u:]
        C = ((a.P.T @ (a.Kpp[a.h][:, a.h] @ a.P)).toarray()
             + KihP.T @ Xi - KuhP.conj().T @ Xu)
        return 0.5 * (C + C.conj().T)

    def residual_capacitance(self, omega2: np.ndarray, Theta: np.ndarray, sigma: float,
                             solver: str = "auto") -> np.ndarray:
        """Return C^S_eff = C_free − Σ_retained θ_iᵀ θ_i / (ω_i² − σ) (F).

        The capacitance a reduced model with the retained short-circuit modes
        must use so that it is exact statically (at ω² = σ): the static
        (residual-flexibility) response of the truncated modes, above all the
        patches' own thickness and width deformation, is lumped into the
        electrical side (Craig-Bampton-like static correction; cf. the
        "effective" capacitance of a clamped piezo in Moheimani & Fleming,
        Piezoelectric Transducers for Vibration Control and Damping, §2).
        """
        Cf = self.free_capacitance(sigma, solver)
        C = Cf - Theta.T @ (Theta / (omega2 - sigma)[:, None])
        return 0.5 * (C + C.T)

    def hot_charges(self, u: np.ndarray) -> np.ndarray:
        """Return the nodal charges on the hot dofs at V = 0 for displacements u (n_u, k).

        q_h = K_hi φ_i − K_hu u, with φ_i = K_ii⁻¹ K_iu u (short circuit).
        """
        a = self.a
        u = np.atleast_2d(u.T).T
        Kiu_u = a.Kup[:, a.i].conj().T @ u
        phi_i = self.solve_ii(Kiu_u).reshape(len(a.i), -1)
        return a.Kpp[a.h][:, a.i] @ phi_i - a.Kup[:, a.h].conj().T @ u

    def theta(self, phi: np.ndarray) -> np.ndarray:
        """Return Θ (k, n_c): circuit charge per unit modal coordinate at V = 0 (C kg^-1/2)."""
        return (self.a.P.T @ self.hot_charges(phi)).T

    def region_charges(self, phi: np.ndarray) -> np.ndarray:
        """Return (k, n_regions) hot-electrode charges per region at V = 0, without polarity."""
        q = self.hot_charges(phi)
        R = sp.csr_matrix((np.ones(len(self.a.h)), (self.a.h_region, np.arange(len(self.a.h)))),
                          shape=(self.a.n_regions, len(self.a.h)))
        return (R @ q).T


def truncation_residuals(Q_f: np.ndarray, u_out: float, Theta: np.ndarray, phi_f: np.ndarray,
                         phi_out: np.ndarray, omega2: np.ndarray, sigma: float):
    """Return (ρ, h_res): the static parts of a force response that the retained modes miss.

    From the exact static short-circuit response to the force (circuit
    charges Q_f, output displacement u_out, at the shift σ): ρ = Q_f −
    Σ_ret θ_i φ_f,i/(ω_i² − σ), h_res = u_out − Σ_ret φ_out,i φ_f,i/(ω_i² − σ)
    (residual flexibility, Craig-Bampton-like static correction).
    """
    w = phi_f / (omega2 - sigma)
    return Q_f - Theta.T @ w, float(u_out - np.sum(phi_out * w))


def reduced_open_omega2(omega2_short: np.ndarray, Theta: np.ndarray, CS: np.ndarray) -> np.ndarray:
    """Return eig(Ω² + Θ (C^S)⁻¹ Θᵀ): open-circuit ω² of the reduced model (3), ascending."""
    H = np.diag(omega2_short) + Theta @ np.linalg.solve(CS, Theta.T)
    return np.linalg.eigvalsh(0.5 * (H + H.T))
