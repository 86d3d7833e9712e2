"""Bare wheel(set) modal data: axisymmetric Fourier-harmonic finite elements.

Physics card
------------
Unknowns: for each harmonic m = 0, 1, ..., M the section amplitudes
(U, V, W)(r, y) of u_r = U cos mθ, u_θ = V sin mθ, u_y = W cos mθ (m), on the
meridional section of the wheel(set) (x = r, y = axial, pipeline.core.contracts),
Lagrange triangles P1/P2/P3 (production P2). Weak forms and strains:
``pipeline.core.forms`` (axisymmetric section; Zienkiewicz & Taylor vol. 1 ch. 15).
Per harmonic, the generalized eigenproblem

    K_m φ = ω² M_m φ,    K_m = c_m (A + m S + m² C),   M_m = c_m M₀,

with c_m = 2π (m = 0), π (m ≥ 1), so that φᵀ M_m φ = 1 is the mass
normalisation of the 3D field (kg): stored modes are 3D mass-normalised and
their modal mass is 1 kg. A, S, C and M₀ are assembled once; each harmonic costs
one sparse combination, one factorisation of K_m − σM_m (σ < 0) and a Lanczos
run (ARPACK mode 3) that is extended, on the same factorisation, until every
mode below ``f_max_hz`` is found.

Axis conditions (wheelset: the axle section reaches r = 0). A field is smooth
and single-valued on the axis only if its Cartesian components there do not
depend on θ. With u_X = u_r cos θ − u_θ sin θ, u_Z = u_r sin θ + u_θ cos θ
(in the cross-section plane) and the ansatz above:

* m = 0: U = V = 0 (W free: axial motion of the axis);
* m = 1: u_X = U cos²θ − V sin²θ, u_Z = (U + V) sin θ cos θ, constant iff
  U + V = 0, i.e. u_r = −u_θ (then u_X = U, a lateral translation of the axis
  point); and W = 0 (u_y = W cos θ must be single-valued);
* m ≥ 2: U = V = W = 0.

They are imposed by condensation φ = T φ_r (V slaved to −U on the axis for
m = 1; zero DOFs removed). Without them the discrete energy is finite only
because the quadrature points avoid r = 0 (the exact energy of such a field
is infinite, e.g. ∫ (U + mV)²/r dr), a variational crime (tests show it).

Boundary conditions (``bc``): ``free`` (free wheel or free wheelset: the
paper's model and the production one), ``clamped`` (all DOFs of the hub bore
curve ``hub_bore`` zero).

Classification (:func:`classify`, reusable by the 3D model): family from the
kinetic energy split ∫ρ|u|² dV of the wheel part (axle part > 50 % of the
total → ``axle``; f < 1 Hz → ``rigid``; otherwise the dominant component on
the wheel: u_y → ``axial``, u_r → ``radial``, u_θ → ``circumferential``); n
nodal circles = sign changes of the dominant component's radial profile (the
mass-weighted mean over thin radial bins, from the hub-web junction to the
tread) with a hysteresis of 10 % of its maximum, so that noise near a node is
not counted.

Damping, eq 1 with η read as the modal damping ratio ζ (DESIGN.md §4; the
paper's ref. [35]): ζ = 1e-3 (n = 0), 1e-2 (n = 1), 1e-4 (n ≥ 2). Eq 1 is
stated for every wheel mode by its nodal circles, so radial and
circumferential modes get it too through their n (decision, no source gives
them separately); axle modes (bending/torsion/axial of the axle, n undefined
= −1) get 1e-2, like the n = 1 modes that the axle and hub dominate; rigid
modes get 0.

Outputs (pipeline.core.contracts, ``results/modal/``): ``modes.npz`` (free
wheelset), ``modes_free_wheel.npz``, ``modes_clamped.npz``,
``modes_section.vtu`` (ParaView: one point field (U, V, W) per mode of the
free wheelset), ``summary.json``. Contact point: the mesh point ``contact`` of
wheel 1 at θ = 0; phi_contact = [W, U] there = [direction 2 (lateral, toward
the field side), direction 3 (vertical, down: at θ = 0 the outward radial
direction is +3)]. Wheelset modes come in near-degenerate pairs (one per
wheel, or their symmetric and antisymmetric combinations): the extra array
``twin`` holds the index of the partner (−1 if none) and ``wheel1_share`` the
fraction of the wheels' kinetic energy in wheel 1.

Labels of the low wheelset modes reflect the wheel-axle coupling: the
wheelset's first bending (wheels tilting, ~78 Hz) is labelled (1, 0) axial
because the wheels hold most of its kinetic energy; of the two m = 0 wheel
modes (axle still / axle translating) the second has a nodal circle on the web
near the hub and is labelled (0, 1). The labels are geometric (energy split and
sign changes), not names taken from a reference.

Calibration (``python -m pipeline.modal.axisym calibrate``, :func:`calibrate`):
Newton on the free wheelset's (2,0), (3,0) against 363 / 972 Hz (paper §4.2,
Table 7) with two knobs of geometry/wheel.toml, ``web.thickness_hub_m`` and
``rim.depth_m`` (sensitivities at CALIB_KNOBS), on a 24 mm mesh. Result
(committed in wheel.toml): web thickness at the hub 32 → 38.03 mm, rim depth
70 → 70.51 mm; production mesh: (2,0) 363.36 Hz, (3,0) 972.04 Hz.

Convergence (``make convergence`` → results/modal/convergence_axisym.json):
P1/P2/P3 on bulk sizes 36-9 mm; convergence from above for every P2 mode; the
observed orders (P2: 1.9 for (0,0), 2.7-3.1 for (2,0)-(4,0); below the smooth
h⁴ because of the re-entrant corners where the hub meets the axle) and the
Richardson values are in the file. The 0.1 % criterion holds for all four
modes at h = 12 mm (largest (0,0) error 0.05 %; 0.12 % at 18 mm): the
production mesh is geometry/wheel.toml ``mesh.size_m`` = 0.012 m, confirmed,
not changed.

Cost (solver choice by measurement): SuperLU with the symmetric MMD ordering
beats PARDISO on these 2D sections (no threading gain, 0.3-0.5 s PARDISO
start-up per factorisation; ``auto`` picks SuperLU below 20k DOF and then
uses the same ordering, whose fill is half of SuperLU's default COLAMD);
BLAS runs single-threaded inside ARPACK (pipeline.core.parallel.openblas_threads). The axle
body is meshed at ``mesh.size_axle_m`` (graded from the bulk size at the
wheel seats; the wheels' meshes are unchanged): 19.0k instead of 33.7k DOF
per harmonic, axle modes within 0.07 % and wheel modes within 1e-5. Free
wheelset, harmonics 0-9, 103 modes: about 4 s serial, 2.7 s with
``workers=2`` (two harmonics at a time in forked processes, the stage's
default) on the idle 2-core machine (``make bench``, results/bench/modal.json).

Counting: ``n_modes_below_6khz`` counts stored modes (each harmonic m ≥ 1 once,
its sin/cos twin omitted as in the contract), rigid modes excluded;
``n_modes_below_6khz_with_twins`` counts every m ≥ 1 mode twice (the 3D count).
"""

from __future__ import annotations

import argparse
import contextlib
import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from pipeline.core import forms
from pipeline.core.errors import ParameterError, ResultError
from pipeline.core.io import quiet_skfem_tag_parsing
from pipeline.core.parallel import openblas_threads

F_RIGID_HZ = 1.0  # below this a mode is a rigid-body mode (numerically ~1e-3 Hz)
ZETA_EQ1 = {0: 1e-3, 1: 1e-2}  # eq 1 (η read as ζ); n >= 2 -> 1e-4
ZETA_EQ1_HIGH = 1e-4
ZETA_AXLE = 1e-2
AXIS_TOL_M = 1e-9  # a DOF with r below this lies on the axle axis


# ---------------------------------------------------------------------------
# mesh and model
# ---------------------------------------------------------------------------

@dataclass
class Section:
    """A meridional section mesh with its named regions (x = r, y = axial, m)."""

    mesh: object  # skfem MeshTri (or MeshTri2)
    subdomains: dict[str, np.ndarray]
    boundaries: dict[str, np.ndarray]
    points: dict[str, np.ndarray] = field(default_factory=dict)  # named points (2,)
    path: str = ""


def load_section(path: str | Path) -> Section:
    """Load a gmsh section mesh (.msh) with its physical groups.

    Physical surfaces become ``subdomains`` (element indices), physical curves
    ``boundaries`` (facet indices) and physical points ``points`` (coordinates).
    """
    import meshio
    from skfem import Mesh

    path = Path(path)
    if not path.exists():
        raise ResultError(f"{path}: mesh missing; build it with `make {path}`")
    with quiet_skfem_tag_parsing():
        mesh = Mesh.load(str(path))
    subs = {k: np.asarray(v) for k, v in (mesh.subdomains or {}).items()
            if not k.startswith("gmsh:")}
    # vertex indices sorted in each element: gives every edge one orientation, which
    # scikit-fem's P3 edge DOFs need on a MeshTri2 (the facets, hence the P2 node
    # positions, are unchanged; P1/P2 results are identical)
    mesh = type(mesh)(mesh.doflocs, np.sort(mesh.t, axis=0))
    raw = meshio.read(str(path))
    pts: dict[str, np.ndarray] = {}
    for name, blocks in raw.cell_sets_dict.items():
        if "vertex" in blocks and not name.startswith("gmsh:"):
            idx = raw.cells_dict["vertex"][blocks["vertex"]].ravel()
            pts[name] = raw.points[idx[0], :2].copy()
    bnds = _named_facets(mesh, raw)
    if not subs:
        raise ResultError(f"{path}: no physical surfaces (wheel/axle regions) in the mesh")
    return Section(mesh=mesh, subdomains=subs, boundaries=bnds, points=pts, path=str(path))


def _named_facets(mesh, raw) -> dict[str, np.ndarray]:
    """Map the physical curves of a gmsh mesh (``line``/``line3`` cells) to facet indices.

    Done here because scikit-fem's reader does not parse the curves of a
    second-order (``triangle6``) mesh; facets are matched by their end vertices.
    """
    from scipy.spatial import cKDTree

    # scikit-fem renumbers the nodes of a MeshTri2 (vertices first): match by position
    dist, to_mesh = cKDTree(mesh.p.T).query(raw.points[:, :2])
    lookup = {}
    fv = np.sort(mesh.facets, axis=0)
    for i, (a, b) in enumerate(fv.T):
        lookup[(int(a), int(b))] = i
    out = {}
    for name, blocks in raw.cell_sets_dict.items():
        if name.startswith("gmsh:"):
            continue
        idx = []
        for kind in ("line", "line3"):
            if kind in blocks:
                cells = to_mesh[raw.cells_dict[kind][blocks[kind]][:, :2]]
                for a, b in np.sort(cells, axis=1):
                    f = lookup.get((int(a), int(b)))
                    if f is not None:
                        idx.append(f)
        if idx:
            out[name] = np.array(sorted(set(idx)), int)
    return out


def _element(order: int):
    from skfem import ElementTriP1, ElementTriP2, ElementTriP3

    try:
        return {1: ElementTriP1, 2: ElementTriP2, 3: ElementTriP3}[order]()
    except KeyError:
        raise ParameterError(f"element order {order} not available (1, 2 or 3)") from None


@dataclass
class Model:
    """Assembled m-independent operators of one section (SI)."""

    section: Section
    order: int
    basis: object        # vector basis (U, V, W)
    sbasis: object       # scalar basis, same DOF locations
    A: sp.csr_matrix
    S: sp.csr_matrix
    C: sp.csr_matrix
    M0: sp.csr_matrix
    comp: list[np.ndarray]  # DOF indices of U, V, W (scalar-DOF order)
    assemble_s: float = 0.0

    @property
    def ndof(self) -> int:
        """Number of DOFs (3 per scalar node)."""
        return self.basis.N


def build_model(section: Section, E: float, nu: float, rho: float, order: int = 2,
                fast: bool = True) -> Model:
    """Assemble A, S, C and M₀ on ``section``.

    E (Pa), nu (-), rho (kg/m³): one isotropic solid for the whole section.
    ``fast``: the vectorised element loop :func:`_assemble_vectorised` (same
    integrand and quadrature as the scikit-fem forms of pipeline.core.forms, to
    round-off; tested); else scikit-fem's ``asm`` of those forms.
    """
    from skfem import Basis, ElementVector, asm

    t0 = time.perf_counter()
    lam = E * nu / ((1 + nu) * (1 - 2 * nu))  # Lamé λ (Timoshenko & Goodier §6)
    mu = E / (2 * (1 + nu))
    e = _element(order)
    intorder = 2 * order + 1  # exact for the r-weighted polynomial mass integrand
    basis = Basis(section.mesh, ElementVector(e, 3), intorder=intorder)
    sbasis = Basis(section.mesh, e, intorder=intorder)
    if fast:
        A, S, C, M0 = _assemble_vectorised(sbasis, lam, mu, rho)
        comp = basis.split_indices()
        assert all(np.array_equal(c, 3 * np.arange(sbasis.N) + k) for k, c in enumerate(comp))
    else:
        fA, fS, fC = forms.axisym_stiffness_parts(lam, mu)
        A, S, C, M0 = (asm(f, basis).tocsr()
                       for f in (fA, fS, fC, forms.axisym_mass(rho)))
    comp = basis.split_indices()
    return Model(section, order, basis, sbasis, A, S, C, M0, comp,
                 assemble_s=time.perf_counter() - t0)


# Strain coefficients of the harmonic ansatz by component and by scalar factor:
# ε⁰/ε¹ of the DOF (component c, shape function φ) = Σ_k G[α, c, k] F_k with
# F = (φ/r, ∂φ/∂r, ∂φ/∂y); Voigt α = (rr, θθ, yy, ry, rθ, θy), c = (U, V, W)
# (read off the strains in pipeline.core.forms).
_G0 = np.zeros((6, 3, 3))
_G0[0, 0, 1] = 1.0     # ε_rr = ∂U/∂r
_G0[1, 0, 0] = 1.0     # ε_θθ ∋ U/r
_G0[2, 2, 2] = 1.0     # ε_yy = ∂W/∂y
_G0[3, 0, 2] = 1.0     # γ_ry ∋ ∂U/∂y
_G0[3, 2, 1] = 1.0     # γ_ry ∋ ∂W/∂r
_G0[4, 1, 1] = 1.0     # γ_rθ ∋ ∂V/∂r
_G0[4, 1, 0] = -1.0    # γ_rθ ∋ −V/r
_G0[5, 1, 2] = 1.0     # γ_θy ∋ ∂V/∂y
_G1 = np.zeros((6, 3, 3))
_G1[1, 1, 0] = 1.0     # ε_θθ ∋ m V/r
_G1[4, 0, 0] = -1.0    # γ_rθ ∋ −m U/r
_G1[5, 2, 0] = -1.0    # γ_θy ∋ −m W/r


def _assemble_vectorised(sb, lam: float, mu: float, rho: float):
    """Return (A, S, C, M₀) as CSR: the forms of pipeline.core.forms, all elements at once.

    Every block of the element matrices is a combination of the nine scalar
    integrals I_kl[i, j] = Σ_q w r F_k,i F_l,j (F = φ/r, ∂φ/∂r, ∂φ/∂y of the
    scalar shape functions): A_e = H⁰⁰ : I with H⁰⁰ = G⁰ᵀ D G⁰, S_e from
    G¹ᵀ D G⁰ + G⁰ᵀ D G¹, C_e from G¹ᵀ D G¹, M_e = ρ δ_cd Σ_q w r φ_i φ_j.
    """
    nloc = sb.Nbfun
    nel, nq = sb.dx.shape
    phi = np.empty((nloc, nel, nq))
    dphi = np.empty((nloc, 2, nel, nq))
    for i in range(nloc):
        f = sb.basis[i][0]
        phi[i] = np.asarray(f)
        dphi[i] = f.grad
    r = np.asarray(sb.global_coordinates())[0]
    wr = sb.dx * r
    F = np.stack([phi / r, dphi[:, 0], dphi[:, 1]])             # (3, nloc, nel, nq)
    Fw = F * wr
    I = np.einsum("kieq,ljeq->eklij", Fw, F, optimize=True)    # (nel, 3, 3, nloc, nloc)
    Mi = np.einsum("ieq,jeq->eij", phi * wr, phi, optimize=True)
    D = np.zeros((6, 6))
    D[:3, :3] = lam
    D[[0, 1, 2], [0, 1, 2]] = lam + 2 * mu
    D[[3, 4, 5], [3, 4, 5]] = mu
    H00 = np.einsum("ack,ab,bdl->ckdl", _G0, D, _G0)
    H10 = np.einsum("ack,ab,bdl->ckdl", _G1, D, _G0)
    H11 = np.einsum("ack,ab,bdl->ckdl", _G1, D, _G1)
    HS = H10 + H10.transpose(2, 3, 0, 1)  # G¹ᵀDG⁰ + G⁰ᵀDG¹ (test c,k; trial d,l)

    I9 = I.transpose(1, 2, 0, 3, 4).reshape(9, -1)  # (kl, e i j)

    def element(H):  # (nel, nloc, 3, nloc, 3): rows (i, c), columns (j, d)
        out = (H.transpose(0, 2, 1, 3).reshape(9, 9) @ I9).reshape(3, 3, nel, nloc, nloc)
        return out.transpose(2, 3, 0, 4, 1)

    sd = sb.element_dofs.T  # (nel, nloc) scalar DOFs; vector DOF = 3 s + c
    vd = (3 * sd[:, :, None] + np.arange(3)[None, None, :]).reshape(nel, 3 * nloc)
    n = 3 * sb.N
    key = (vd[:, :, None].astype(np.int64) * n + vd[:, None, :]).ravel()
    uniq, inv = np.unique(key, return_inverse=True)  # one sort for the shared pattern
    indices = (uniq % n).astype(np.int32)
    indptr = np.searchsorted(uniq // n, np.arange(n + 1)).astype(np.int32)

    def csr(Ke):
        data = np.bincount(inv, weights=np.ascontiguousarray(Ke).ravel(), minlength=uniq.size)
        return sp.csr_matrix((data, indices, indptr), shape=(n, n))

    Me = rho * np.einsum("eij,cd->eicjd", Mi, np.eye(3))
    return csr(element(H00)), csr(element(HS)), csr(element(H11)), csr(Me)


def harmonic_matrices(model: Model, m: int) -> tuple[sp.csr_matrix, sp.csr_matrix]:
    """Return (K_m, M_m) of harmonic m, 3D-normalised (N/m, kg)."""
    c = forms.axisym_weight(m)
    K = (model.A + m * model.S + (m * m) * model.C) * c
    return K.tocsr(), (model.M0 * c).tocsr()


def constraint_map(model: Model, m: int, bc: str = "free", axis: bool = True) -> sp.csr_matrix:
    """Return T (N × N_r) with φ = T φ_r for the boundary and axis conditions.

    ``bc``: ``free`` or ``clamped`` (hub bore fixed). ``axis``: impose the
    regularity conditions on r = 0 (module docstring) if the section reaches it.
    """
    N = model.ndof
    U, V, W = model.comp
    fixed = model.M0.diagonal() <= 0.0  # orphan mesh nodes (no element): no DOF
    slave = {}  # V dof -> U dof (V = -U), m = 1
    if bc == "clamped":
        if "hub_bore" not in model.section.boundaries:
            raise ResultError(f"{model.section.path}: no curve 'hub_bore' for the clamped variant")
        fixed[model.basis.get_dofs(model.section.boundaries["hub_bore"]).all()] = True
    elif bc != "free":
        raise ParameterError(f"bc = {bc!r}: expected 'free' or 'clamped'")
    if axis:
        r = model.sbasis.doflocs[0]
        on = np.flatnonzero(np.abs(r) < AXIS_TOL_M)
        if on.size:
            if m == 0:
                fixed[U[on]] = fixed[V[on]] = True
            elif m == 1:
                fixed[W[on]] = True
                slave.update(zip(V[on].tolist(), U[on].tolist(), strict=True))
            else:
                fixed[U[on]] = fixed[V[on]] = fixed[W[on]] = True
    is_slave = np.zeros(N, bool)
    is_slave[list(slave)] = True
    keep = np.flatnonzero(~fixed & ~is_slave)
    col = -np.ones(N, int)
    col[keep] = np.arange(keep.size)
    rows = [keep]
    cols = [col[keep]]
    vals = [np.ones(keep.size)]
    if slave:
        s = np.fromiter(slave.keys(), int)
        mst = np.fromiter(slave.values(), int)
        ok = col[mst] >= 0
        rows.append(s[ok])
        cols.append(col[mst[ok]])
        vals.append(-np.ones(ok.sum()))
    T = sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                      shape=(N, keep.size))
    return T


def _factorize(A, solver: str):
    """Factorise the SPD K − σM: SuperLU with a symmetric ordering, or pipeline.core.linalg.

    SuperLU's default COLAMD column ordering ignores the symmetry; the minimum
    degree ordering of AᵀA + A (``MMD_AT_PLUS_A``, symmetric mode) halves the fill
    on the wheelset section (3.6e6 against 7.0e6 entries in L + U, measured) and
    with it the cost of each Lanczos step.
    """
    from pipeline.core import linalg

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


def _lanczos(K, M, sigma, op, k):
    # tol 1e-8 (ARPACK's relative Ritz residual): frequencies agree with tol = 1e-12
    # to 1e-11 on the wheelset, with 15-20 % fewer solves (measured)
    lam, phi = spla.eigsh(K, k=k, M=M, sigma=sigma, OPinv=op, which="LM", tol=1e-8)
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


# ---------------------------------------------------------------------------
# classification
# ---------------------------------------------------------------------------

def _sign_changes(profile: np.ndarray, rel: float = 0.1) -> int:
    """Count sign changes of ``profile`` with hysteresis ``rel`` × max|profile|."""
    p = np.asarray(profile, float)
    p = p[np.isfinite(p)]
    if p.size == 0:
        return 0
    thr = rel * np.max(np.abs(p))
    state = 0
    count = 0
    for v in p:
        s = 1 if v > thr else (-1 if v < -thr else 0)
        if s and state and s != state:
            count += 1
        if s:
            state = s
    return count


def classify(r, y, u_r, u_theta, u_y, m: int, weight=None, axle=None, wheel=None,
             r_range: tuple[float, float] | None = None, f_hz: float | None = None,
             nbins: int = 40) -> tuple[int, int, str]:
    """Label one mode as (m nodal diameters, n nodal circles, family).

    Parameters
    ----------
    r, y : (p,) sample points of the section (m): quadrature points, or nodes.
    u_r, u_theta, u_y : (p,) amplitudes of the harmonic (U, V, W) at the points
        (a 3D mode projected on its dominant harmonic m works as well).
    m : nodal diameters (the harmonic).
    weight : (p,) mass weights ρ r dA (kg/rad) or any positive quadrature weight;
        uniform if None.
    axle : (p,) bool, True for points in the axle (not part of a wheel).
    wheel : (p,) bool, the points of the wheel whose shape is labelled (for a
        wheelset: the wheel holding most of the energy); default: not axle.
    r_range : (r_lo, r_hi) radii over which nodal circles are counted (m):
        hub-web junction to tread; default all wheel points.
    f_hz : frequency (Hz); below F_RIGID_HZ the mode is ``rigid``.

    Returns
    -------
    (m, n, family); n = −1 for rigid and axle modes.
    """
    r = np.asarray(r, float)
    w = np.ones_like(r) if weight is None else np.asarray(weight, float)
    ur, ut, uy = (np.asarray(a, float) for a in (u_r, u_theta, u_y))
    if f_hz is not None and f_hz < F_RIGID_HZ:
        return m, -1, "rigid"
    ek = w * (ur**2 + ut**2 + uy**2)
    ax = np.zeros(r.shape, bool) if axle is None else np.asarray(axle, bool)
    if ek[ax].sum() > 0.5 * ek.sum():
        return m, -1, "axle"
    wh = ~ax if wheel is None else np.asarray(wheel, bool)
    comps = np.array([np.sum(w[wh] * ur[wh] ** 2), np.sum(w[wh] * ut[wh] ** 2),
                      np.sum(w[wh] * uy[wh] ** 2)])
    family = ("radial", "circumferential", "axial")[int(np.argmax(comps))]
    dominant = {"radial": ur, "circumferential": ut, "axial": uy}[family]
    lo, hi = (r[wh].min(), r[wh].max()) if r_range is None else r_range
    sel = wh & (r >= lo) & (r <= hi)
    edges = np.linspace(lo, hi, nbins + 1)
    ib = np.clip(np.digitize(r[sel], edges) - 1, 0, nbins - 1)
    num = np.bincount(ib, weights=w[sel] * dominant[sel], minlength=nbins)
    den = np.bincount(ib, weights=w[sel], minlength=nbins)
    with np.errstate(invalid="ignore", divide="ignore"):
        prof = num / den
    n = _sign_changes(prof[den > 0])
    return m, n, family


def damping_ratio(n: int, family: str) -> float:
    """Return ζ for a mode: eq 1 (η read as ζ) by nodal circles; module docstring."""
    if family == "rigid":
        return 0.0
    if family == "axle" or n < 0:
        return ZETA_AXLE
    return ZETA_EQ1.get(n, ZETA_EQ1_HIGH)


# ---------------------------------------------------------------------------
# all harmonics of one variant
# ---------------------------------------------------------------------------

WHEEL_NAMES = ("wheel_1", "wheel")  # the wheel whose contact point and surface are stored


def wheel1_name(section: Section) -> str:
    """Return the subdomain name of wheel 1 (``wheel_1`` in a wheelset, else ``wheel``)."""
    for name in WHEEL_NAMES:
        if name in section.subdomains:
            return name
    raise ResultError(f"{section.path}: no physical surface 'wheel' or 'wheel_1'")


def _nodal_r_range(section: Section) -> tuple[float, float]:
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


def _sample_fields(model: Model):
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

    Flat over (element, point) as :func:`_sample_fields`; one sparse product per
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
    import multiprocessing as mp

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
    r, y, wq, masks = _sample_fields(model)
    axle = masks.get("axle", np.zeros(r.shape, bool))
    w1 = masks[wheel1_name(sec)]
    w2 = masks.get("wheel_2")
    r_range = _nodal_r_range(sec)
    recs = []
    t_solve = 0.0
    c_solve = time.process_time()
    k0 = 30  # the wheelset has 26 modes below 6 kHz at m = 0 (summary.json)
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


# ---------------------------------------------------------------------------
# outputs
# ---------------------------------------------------------------------------

def _boundary_chain(mesh, facets: np.ndarray) -> np.ndarray:
    """Order boundary facets into chains (walk along shared vertices)."""
    fv = mesh.facets[:, facets]
    adj: dict[int, list[int]] = {}
    for i, (a, b) in enumerate(fv.T):
        adj.setdefault(int(a), []).append(i)
        adj.setdefault(int(b), []).append(i)
    ends = [v for v, lst in adj.items() if len(lst) == 1]
    seen = np.zeros(facets.size, bool)
    order = []
    starts = ends + [int(fv[0, i]) for i in range(facets.size)]
    for v0 in starts:
        cand = [i for i in adj[v0] if not seen[i]]
        if not cand:
            continue
        v, i = v0, cand[0]
        while True:
            seen[i] = True
            order.append(i)
            a, b = fv[:, i]
            v = int(b) if int(a) == v else int(a)
            nxt = [j for j in adj[v] if not seen[j]]
            if not nxt:
                break
            i = nxt[0]
        if seen.all():
            break
    return facets[np.array(order, int)]


def radiating_surface(model: Model) -> dict[str, np.ndarray]:
    """Boundary segments of wheel 1 (not the axle, not the wheel-axle interface).

    One sample per boundary facet, at its (curved) midpoint: surf_r, surf_y (m),
    surf_len (facet length, m), surf_normal (outward unit normal), surf_face
    (physical-curve name, ``unnamed`` if none), ordered along the outline; and
    ``basis``, the one-point facet basis that evaluates (U, V, W) there.
    """
    from skfem import ElementVector, FacetBasis

    mesh = model.section.mesh
    w1 = np.zeros(mesh.t.shape[1], bool)
    w1[model.section.subdomains[wheel1_name(model.section)]] = True
    f2t = mesh.f2t
    bnd = np.flatnonzero((f2t[1] == -1) & w1[f2t[0]])
    bnd = _boundary_chain(mesh, bnd)
    names = np.full(mesh.facets.shape[1], "unnamed", dtype="<U32")
    for name, fs in model.section.boundaries.items():
        names[fs] = name
    fb = FacetBasis(mesh, ElementVector(_element(model.order), 3), facets=bnd, intorder=1)
    x = np.asarray(fb.global_coordinates())[:, :, 0]  # (2, s) midpoints
    nrm = np.asarray(fb.normals)[:, :, 0]              # outward unit normals
    length = fb.dx[:, 0]                            # 1-point rule weight = facet length
    return {"surf_r": x[0], "surf_y": x[1], "surf_len": length, "surf_normal": nrm.T,
            "surf_face": names[bnd], "basis": fb}


def _surface_values(fb, phi: np.ndarray) -> np.ndarray:
    """Return (n, s, 3) values of (U, V, W) of the modes ``phi`` (N, n) at the facet midpoints."""
    out = np.empty((phi.shape[1], fb.nelems, 3))
    for j in range(phi.shape[1]):
        out[j] = np.asarray(fb.interpolate(phi[:, j]))[:, :, 0].T
    return out


def _vector_probe(model: Model, Ps: sp.spmatrix) -> sp.csr_matrix:
    """Turn a scalar probe matrix (p, Ns) into the (3p, N) one for (U, V, W), rows interleaved."""
    Ps = sp.coo_matrix(Ps)
    rows, cols, vals = [], [], []
    for c, idx in enumerate(model.comp):
        rows.append(3 * Ps.row + c)
        cols.append(idx[Ps.col])
        vals.append(Ps.data)
    return sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                         shape=(3 * Ps.shape[0], model.ndof))


def contact_dofs(model: Model) -> np.ndarray:
    """Return the DOF indices (U, V, W) of the node at wheel 1's contact point.

    The contact point is a mesh node (the gmsh point ``contact`` on the tread).
    """
    rc = contact_point(model)
    d = np.hypot(*(model.sbasis.doflocs - rc[:, None]))
    i = int(np.argmin(d))
    if d[i] > 1e-6:
        raise ResultError(f"{model.section.path}: the point 'contact' is not a mesh node")
    return np.array([idx[i] for idx in model.comp])


def contact_point(model: Model) -> np.ndarray:
    """Return (r, y) of wheel 1's contact point (the mesh point ``contact``), m."""
    pts = model.section.points
    if "contact" not in pts:
        raise ResultError(f"{model.section.path}: no physical point 'contact'")
    return np.asarray(pts["contact"], float)


def variant_arrays(var: Variant) -> dict[str, np.ndarray]:
    """Return the modes.npz arrays of a variant (contracts.MODES_KEYS + extras)."""
    model = var.model
    surf = radiating_surface(model)
    surf_u = _surface_values(surf.pop("basis"), var.phi)
    uc = var.phi[contact_dofs(model)].T  # (n, 3): U, V, W at the contact point
    phi_contact = np.stack([uc[:, 2], uc[:, 0]], axis=1)  # [direction 2 = u_y, direction 3 = u_r]
    return {
        "f_hz": var.f_hz, "zeta": var.zeta, "m_nd": var.m_nd, "n_nc": var.n_nc,
        "family": var.family.astype("<U16"), "phi_contact": phi_contact,
        **surf, "surf_u": surf_u,
        "twin": var.twin, "wheel1_share": var.wheel1_share,
        "contact_ry": contact_point(model),
    }


def write_vtu(path: str | Path, var: Variant) -> None:
    """Write the section mesh with one point field (U, V, W) per mode (ParaView).

    Fields in float32 (7 significant digits; halves the file, 17 MB for the wheelset).
    """
    import meshio

    from pipeline.core.io import atomic_path

    model = var.model
    sb = model.sbasis
    pts = np.column_stack([sb.doflocs.T, np.zeros(sb.N)])
    if model.order == 2:  # VTK quadratic triangle: 3 vertices, then edges 01, 12, 20
        cells = [("triangle6", sb.element_dofs[:6].T)]
    else:
        cells = [("triangle", sb.element_dofs[:3].T)]
    data = {}
    for i in range(var.f_hz.size):
        name = f"mode{i:03d}_m{var.m_nd[i]}_n{var.n_nc[i]}_{var.family[i]}_{var.f_hz[i]:.1f}Hz"
        data[name] = np.stack([var.phi[idx, i] for idx in model.comp], axis=1).astype(np.float32)
    out = meshio.Mesh(pts, cells, point_data=data)
    with atomic_path(path) as tmp:
        meshio.write(str(tmp), out, file_format="vtu")


def axial_table(var: Variant, m_max: int = 6, n_max: int = 1) -> dict[str, float]:
    """Return {f_hz_<m>_<n>: lowest axial (m, n) frequency} for m ≤ m_max, n ≤ n_max (Hz)."""
    out = {}
    for m in range(m_max + 1):
        for n in range(n_max + 1):
            sel = (var.m_nd == m) & (var.n_nc == n) & (var.family == "axial")
            if sel.any():
                out[f"f_hz_{m}_{n}"] = float(var.f_hz[sel].min())
    return out


# ---------------------------------------------------------------------------
# the stage
# ---------------------------------------------------------------------------

VARIANTS = (("modes.npz", "wheelset", "free"), ("modes_free_wheel.npz", "wheel", "free"),
            ("modes_clamped.npz", "wheel", "clamped"))


def _knobs(geometry: str | Path | None) -> dict[str, float]:
    """Return the calibration knobs' values from the geometry file (for the summary)."""
    if geometry is None or not Path(geometry).exists():
        return {}
    from pipeline.core.params import flatten, read_toml

    flat = flatten(read_toml(geometry))
    return {f"calib_{k.replace('.', '_')}": float(flat[k]) for k in REPORTED_KNOBS if k in flat}


# Calibrated: the web thickness at the hub and the rim depth (both "calibration
# knob" in geometry/wheel.toml). Chosen from the sensitivities of the free
# wheelset at h = 24 mm (Hz per mm, (2,0) / (3,0)): web at the rim 0.76 / 0.53,
# web at the hub 0.96 / 0.35, rim depth 2.21 / 5.09, web offset -0.12 / -0.37.
# The pair (hub web thickness, rim depth) reaches both targets with the smallest
# relative change; the web at the rim is reported but kept.
CALIB_KNOBS = ("web.thickness_hub_m", "rim.depth_m")
REPORTED_KNOBS = ("web.thickness_rim_m", "web.thickness_hub_m", "rim.depth_m")


def main(wheelset_mesh: str | Path, wheel_mesh: str | Path, out_dir: str | Path,
         geometry: str | Path | None = None, f_max_hz: float = 6000.0, order: int = 2,
         material: str = "wheel_steel", solver: str = "superlu",
         workers: int = 2) -> dict[str, float]:
    """Solve the three variants and write results/modal/* (module docstring).

    ``workers``: harmonics solved at a time (:func:`solve_variant`).
    """
    from pipeline.core import materials
    from pipeline.core.contracts import check_modes
    from pipeline.core.io import provenance, write_json, write_npz, write_summary
    from pipeline.core.progress import Progress

    if not 100.0 <= f_max_hz <= 50e3:
        raise ParameterError(f"f_max_hz = {f_max_hz}: outside [100, 50000] Hz")
    out_dir = Path(out_dir)
    steel = materials.solid(material)
    inputs = [str(wheelset_mesh), str(wheel_mesh), str(materials.MATERIALS)]
    if geometry is not None:
        inputs.append(str(geometry))
    params = {"f_max_hz": f_max_hz, "order": order, "material": material,
              "E_Pa": steel.E, "nu": steel.nu, "rho_kg_m3": steel.rho, "solver": solver}
    sections = {"wheelset": load_section(wheelset_mesh), "wheel": load_section(wheel_mesh)}
    prov = provenance(inputs, params)
    summary: dict[str, float | int | str] = {}
    results = {}
    t_all = time.perf_counter()
    models = {}
    for fname, which, bc in VARIANTS:
        if which not in models:
            models[which] = build_model(sections[which], steel.E, steel.nu, steel.rho, order)
        with Progress(f"modal {which} {bc}") as prog:
            var = solve_variant(models[which], bc, f_max_hz, solver=solver, progress=prog,
                                workers=workers)
        arrays = variant_arrays(var)
        check_modes(arrays, fname)
        results[fname] = (var, arrays)
        tag = "" if fname == "modes.npz" else ("free_wheel_" if bc == "free" else "clamped_")
        for k, v in axial_table(var).items():
            summary[tag + k] = v
        elastic = var.family != "rigid"
        below = elastic & (var.f_hz <= f_max_hz)
        summary[tag + "n_modes_below_6khz"] = int(below.sum())
        summary[tag + "n_modes_below_6khz_with_twins"] = int(
            below.sum() + (below & (var.m_nd >= 1)).sum())
        summary[tag + "n_rigid_modes"] = int((~elastic).sum())
        summary[tag + "m_max_harmonic"] = int(var.m_max)
        summary[tag + "ndof"] = int(var.model.ndof)
        summary[tag + "assemble_s"] = var.timings["assemble_s"]
        summary[tag + "solve_s"] = var.timings["solve_s"]
        summary[tag + "solve_and_classify_cpu_s"] = var.timings["solve_and_classify_cpu_s"]
    summary["wall_s"] = time.perf_counter() - t_all
    summary["element_order"] = order
    summary["f_max_hz"] = f_max_hz
    summary.update(_knobs(geometry))
    for fname, (_, arrays) in results.items():
        write_npz(out_dir / fname, arrays, prov)
    write_vtu(out_dir / "modes_section.vtu", results["modes.npz"][0])
    if out_dir.name == "modal":
        write_summary("modal", summary, prov, results=out_dir.parent)
    else:
        write_json(out_dir / "summary.json", summary, prov)
    return summary


# ---------------------------------------------------------------------------
# convergence study (make convergence)
# ---------------------------------------------------------------------------

CONV_MODES = ((0, 0), (2, 0), (3, 0), (4, 0))


def _mesh_section(params: Mapping, path: Path, h: float | None, wheelset: bool) -> Section:
    from geometry.wheel import build_section

    build_section(params, path, h=h, order=2, wheelset=wheelset)
    return load_section(path)


def axial_n0(model: Model, ms: Sequence[int], f_max_hz: float = 2500.0, bc: str = "free",
             solver: str = "superlu") -> dict[tuple[int, int], float]:
    """Return {(m, 0): f_hz} of the lowest axial n = 0 mode of each harmonic in ``ms``."""
    r, y, wq, masks = _sample_fields(model)
    axle = masks.get("axle", np.zeros(r.shape, bool))
    w1 = masks[wheel1_name(model.section)]
    w2 = masks.get("wheel_2")
    rr = _nodal_r_range(model.section)
    out = {}
    for m in ms:
        f, phi = solve_harmonic(model, m, f_max_hz, bc=bc, solver=solver)
        Ua, Va, Wa = quad_fields(model, phi)
        for j in range(f.size):
            U, V, W = Ua[:, j], Va[:, j], Wa[:, j]
            ek = wq * (U**2 + V**2 + W**2)
            wheel = w1 if (w2 is None or ek[w1].sum() >= ek[w2].sum()) else w2
            _, n, fam = classify(r, y, U, V, W, m, weight=wq, axle=axle, wheel=wheel,
                                 r_range=rr, f_hz=f[j])
            if fam == "axial" and n == 0:
                out[(m, 0)] = float(f[j])
                break
    return out


def richardson(f: Sequence[float], h: Sequence[float]) -> tuple[float, float]:
    """Return (observed order p, extrapolated value) from the three finest (h descending).

    p = ln((f₁ − f₂)/(f₂ − f₃)) / ln(r) for a constant ratio r = h₁/h₂ = h₂/h₃
    (Roache, Verification and Validation in Computational Science and
    Engineering, 1998, §5.4); f∞ = f₃ + (f₃ − f₂)/(r^p − 1). Non-constant
    ratios are handled by solving the same three-term model by bisection.
    """
    f1, f2, f3 = f[-3:]
    h1, h2, h3 = h[-3:]
    d12, d23 = f1 - f2, f2 - f3
    if d23 == 0 or d12 / d23 <= 0:
        return float("nan"), float(f3)

    def g(p):  # (f1 - f2)/(f2 - f3) as a function of p for f = f∞ + c h^p
        return (h1**p - h2**p) / (h2**p - h3**p) - d12 / d23

    lo, hi = 0.05, 20.0
    if g(lo) * g(hi) > 0:
        return float("nan"), float(f3)
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if g(lo) * g(mid) <= 0:
            hi = mid
        else:
            lo = mid
    p = 0.5 * (lo + hi)
    c = d23 / (h2**p - h3**p)
    return float(p), float(f3 - c * h3**p)


def convergence(geometry: str | Path, out_json: str | Path, fig: str | Path | None = None,
                h_list: Sequence[float] = (0.036, 0.024, 0.018, 0.012, 0.009),
                orders: Sequence[int] = (1, 2, 3), p3_h_min: float = 0.012,
                wheelset: bool = True, tol: float = 1e-3, ref_order: int = 2) -> dict:
    """h- and p-refinement of (0,0), (2,0), (3,0), (4,0) of the free wheelset.

    Meshes: geometry/wheel.py's builder with every size scaled by h/mesh.size_m
    (h = bulk size, m). For each order p the three finest meshes give the
    observed order and the Richardson value; the reference f∞ is the
    extrapolation of order ``ref_order`` (P2: it has the finest meshes; the P3
    extrapolation is reported beside it as a cross-check). ``h_0.1pct_m``: the
    largest h at which every mode of the P2 model is within ``tol`` of f∞.
    """
    from geometry.wheel import load_wheel

    from pipeline.core import materials
    from pipeline.core.io import provenance, write_json

    params = load_wheel(geometry)
    steel = materials.solid("wheel_steel")
    tmp = Path(out_json).parent / ".conv_mesh.msh"
    ms = [m for m, _ in CONV_MODES]
    table: dict[str, dict] = {}
    for h in h_list:
        sec = _mesh_section(params, tmp, h, wheelset)
        for p in orders:
            if p == 3 and h < p3_h_min:
                continue
            t0 = time.perf_counter()
            model = build_model(sec, steel.E, steel.nu, steel.rho, p)
            fr = axial_n0(model, ms)
            table.setdefault(str(p), {})[f"{h:.4f}"] = {
                "h_m": h, "ndof": model.ndof, "wall_s": time.perf_counter() - t0,
                **{f"f_hz_{m}_{n}": fr.get((m, n), float("nan")) for m, n in CONV_MODES}}
            txt = ", ".join(f"({m},{n}) {fr.get((m, n), float('nan')):.2f}"
                            for m, n in CONV_MODES)
            print(f"[convergence] P{p} h = {h:.4f} m: {model.ndof} DOF, {txt}", flush=True)
    tmp.unlink(missing_ok=True)
    out: dict = {"h_list_m": list(h_list), "orders": list(orders), "table": table}
    ref_p = str(ref_order) if str(ref_order) in table else str(max(int(p) for p in table))
    summary = {}
    for p, rows in table.items():
        hs = [rows[k]["h_m"] for k in rows]
        for m, n in CONV_MODES:
            key = f"f_hz_{m}_{n}"
            fs = [rows[k][key] for k in rows]
            order, finf = richardson(fs, hs)
            summary[f"P{p}_{key}_observed_order"] = order
            summary[f"P{p}_{key}_richardson"] = finf
    f_ref = {f"f_hz_{m}_{n}": summary[f"P{ref_p}_f_hz_{m}_{n}_richardson"] for m, n in CONV_MODES}
    out["reference"] = {"order": int(ref_p), **f_ref}
    for rows in table.values():
        for row in rows.values():
            row["rel_err"] = {key: (row[key] - f_ref[key]) / f_ref[key] for key in f_ref}
            row["max_rel_err"] = max(abs(v) for v in row["rel_err"].values())
    ok = [rows["h_m"] for rows in table.get("2", {}).values() if rows["max_rel_err"] < tol]
    summary["P2_h_0.1pct_m"] = max(ok) if ok else float("nan")
    summary["P2_all_from_above"] = all(v >= -1e-6 for row in table.get("2", {}).values()
                                       for v in row["rel_err"].values())
    out["summary"] = summary
    write_json(out_json, out, provenance([geometry], {"h_list_m": list(h_list),
                                                     "orders": list(orders), "tol": tol}))
    if fig is not None:
        _convergence_figure(out, fig)
    return out


def _convergence_figure(out: Mapping, fig: str | Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from pipeline.core.io import atomic_path

    fig_, axes = plt.subplots(1, 2, figsize=(9.0, 3.6), constrained_layout=True)
    marks = {"1": "s", "2": "o", "3": "^"}
    for p, rows in out["table"].items():
        hs = np.array([r["h_m"] for r in rows.values()])
        dofs = np.array([r["ndof"] for r in rows.values()])
        for (m, n), c in zip(CONV_MODES, ("C0", "C1", "C2", "C3"), strict=True):
            e = np.array([abs(r["rel_err"][f"f_hz_{m}_{n}"]) for r in rows.values()])
            e = np.maximum(e, 1e-12)
            lab = f"({m},{n})" if p == "2" else None
            axes[0].loglog(hs * 1e3, e, marker=marks[p], color=c, label=lab, lw=1)
            axes[1].loglog(dofs, e, marker=marks[p], color=c, lw=1)
    for ax in axes:
        ax.axhline(1e-3, color="k", ls=":", lw=0.8)
        ax.set_ylabel("relative error |f − f∞| / f∞")
        ax.grid(True, which="both", lw=0.3)
    from matplotlib.ticker import NullFormatter

    for ax in axes:
        ax.xaxis.set_minor_formatter(NullFormatter())
    fig_.suptitle("Free wheelset, axisymmetric FE: h- and p-convergence of the axial modes "
                  "(dotted: 0.1 %)", fontsize=10)
    axes[0].set_xlabel("bulk element size h (mm)")
    axes[1].set_xlabel("degrees of freedom")
    axes[0].legend(title="mode (m,n); □ P1 ○ P2 △ P3", fontsize=8, title_fontsize=8)
    axes[1].set_title(f"f∞: Richardson extrapolation of P{out['reference']['order']}",
                      fontsize=9)
    with atomic_path(fig) as tmp:
        fig_.savefig(tmp, dpi=200, format="png")
    plt.close(fig_)


# ---------------------------------------------------------------------------
# figures: Fig 9 (axial mode shapes), Fig 10 (contact-point mobility)
# ---------------------------------------------------------------------------

def mobility(f_hz: np.ndarray, modes: Mapping[str, np.ndarray], a: int, b: int) -> np.ndarray:
    """Return the point/transfer mobility Y_ab(f) = v_a/F_b (m/(N s)) at the contact point.

    Y(ω) = iω Σ_r φ_a,r φ_b,r / (ω_r² − ω² + 2i ζ_r ω_r ω), modal superposition
    with mass-normalised modes (e.g. Ewins, Modal Testing, 2nd ed., §2.7) and
    eq 1 damping (ζ_r from modes.npz); a, b ∈ {0: direction 2, 1: direction 3}.
    Rigid modes (ω_r = 0) contribute their mass line.
    """
    w = 2 * np.pi * np.asarray(f_hz, float)[:, None]
    wr = 2 * np.pi * modes["f_hz"][None, :]
    z = modes["zeta"][None, :]
    num = (modes["phi_contact"][:, a] * modes["phi_contact"][:, b])[None, :]
    return 1j * w[:, 0] * np.sum(num / (wr**2 - w**2 + 2j * z * wr * w), axis=1)


def _pick_axial(modes: Mapping[str, np.ndarray], m: int, n: int = 0) -> int | None:
    sel = np.flatnonzero((modes["m_nd"] == m) & (modes["n_nc"] == n)
                         & (modes["family"] == "axial"))
    if sel.size == 0:
        return None
    share = modes.get("wheel1_share", np.ones(modes["f_hz"].size))[sel]
    best = sel[share >= share.max() - 0.05]
    return int(best[np.argmin(modes["f_hz"][best])])


def figure_modes(modes: Mapping[str, np.ndarray], path: str | Path, m_list=range(6)) -> None:
    """Fig 9: the axial modes (m, 0) of wheel 1, revolved 3D surfaces coloured by u_y."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib import cm

    from pipeline.core.io import atomic_path

    # draw the faces seen from the field side (n_y > 0) and the tread: matplotlib's
    # 3D renderer does not sort hidden surfaces, so the far faces are left out
    keep = np.flatnonzero((modes["surf_normal"][:, 1] > 0.2) | (modes["surf_normal"][:, 0] > 0.9))
    r, y = modes["surf_r"], modes["surf_y"]
    runs = np.split(keep, np.flatnonzero(np.diff(keep) > 1) + 1)
    runs = [np.concatenate([[k[0] - 1] if k[0] > 0 else [], k]).astype(int) for k in runs]
    th = np.linspace(0, 2 * np.pi, 121)
    fig = plt.figure(figsize=(10.5, 6.6))
    for k, m in enumerate(m_list):
        ax = fig.add_subplot(2, 3, k + 1, projection="3d")
        i = _pick_axial(modes, m)
        if i is None:
            ax.set_title(f"({m},0): not found below the cut", fontsize=9)
            ax.set_axis_off()
            continue
        u = modes["surf_u"][i]
        scale = 0.05 / max(np.abs(u).max(), 1e-30)  # largest displacement drawn as 50 mm
        vmax = np.abs(u[:, 2]).max()
        for seg_ in runs:
            rr, yy = r[seg_][:, None], y[seg_][:, None]
            ur, ut, uy = (u[seg_, c][:, None] for c in range(3))
            c, s = np.cos(m * th)[None, :], np.sin(m * th)[None, :]
            st, ct = np.sin(th)[None, :], np.cos(th)[None, :]
            urad, utan, uax = ur * c, ut * s, uy * c
            X1 = rr * st + scale * (urad * st + utan * ct)
            X3 = rr * ct + scale * (urad * ct - utan * st)
            X2 = yy + scale * uax + 0 * th[None, :]
            col = cm.coolwarm(0.5 + 0.5 * (uax / vmax))
            ax.plot_surface(X1, X2, -X3, facecolors=col, rstride=1, cstride=1,
                            linewidth=0, antialiased=False, shade=False)
        lim = 1.12 * r.max()
        ax.set_xlim(-lim, lim)
        ax.set_zlim(-lim, lim)
        ax.set_ylim(-0.4 * lim, 0.4 * lim)
        ax.set_box_aspect((1, 0.4, 1))
        ax.view_init(elev=15, azim=-70)
        ax.set_axis_off()
        ax.set_title(f"mode ({m},0): {modes['f_hz'][i]:.1f} Hz", fontsize=10)
    fig.suptitle("Axial modes (m, 0) of the free wheelset, wheel 1 (axisymmetric FE, P2); "
                 "colour: lateral displacement u₂ (red +, blue −), deformation exaggerated",
                 fontsize=9)
    fig.subplots_adjust(left=0.0, right=1.0, bottom=0.02, top=0.9, wspace=0.0, hspace=0.08)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=200, format="png")
    plt.close(fig)


def figure_mobility(modes: Mapping[str, np.ndarray], path: str | Path,
                    f_lo: float = 50.0, f_hi: float = 6000.0) -> None:
    """Fig 10: lateral and vertical point mobility at the contact point, 50 Hz-6 kHz."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from pipeline.core.io import atomic_path

    f = np.geomspace(f_lo, f_hi, 20000)
    fr = modes["f_hz"][(modes["f_hz"] > f_lo) & (modes["f_hz"] < f_hi)]
    f = np.unique(np.concatenate([f, fr]))  # resolve every peak exactly
    Y22 = mobility(f, modes, 0, 0)
    Y33 = mobility(f, modes, 1, 1)
    fig, ax = plt.subplots(figsize=(7.0, 4.2), constrained_layout=True)
    ax.loglog(f, np.abs(Y22), color="C0", lw=0.9, label="lateral, $|Y_{22}|$")
    ax.loglog(f, np.abs(Y33), color="C3", lw=0.9, label="vertical, $|Y_{33}|$")
    for m in range(7):
        i = _pick_axial(modes, m)
        if i is not None and f_lo < modes["f_hz"][i] < f_hi:
            ax.axvline(modes["f_hz"][i], color="0.6", lw=0.5, ls=":")
            ax.text(modes["f_hz"][i], 1.02, f"({m},0)", transform=ax.get_xaxis_transform(),
                    ha="center", va="bottom", fontsize=7, color="0.3")
    ax.set_xlim(f_lo, f_hi)
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel("point mobility |v/F| (m/(N s))")
    ax.grid(True, which="both", lw=0.3)
    ax.legend(loc="lower right", fontsize=9)
    ax.set_title("Free wheelset, contact point of wheel 1 (modal sum, eq 1 damping)",
                 fontsize=10, pad=14)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=200, format="png")
    plt.close(fig)


def figures(modes_npz: str | Path, fig9: str | Path, fig10: str | Path) -> None:
    """Draw Fig 9 and Fig 10 from ``modes.npz``."""
    from pipeline.core.io import read_npz

    modes, _ = read_npz(modes_npz)
    figure_modes(modes, fig9)
    figure_mobility(modes, fig10)


# ---------------------------------------------------------------------------
# calibration (issue 2 item 4; DESIGN.md §4 "Geometry is not given")
# ---------------------------------------------------------------------------

# The paper's (2,0) and (3,0) of the free wheelset: 363 Hz and 972 Hz (§4.2, Table 7).
CALIB_TARGETS = ((2, 0, 363.0), (3, 0, 972.0))


def wheelset_axial(params: Mapping, h: float | None, work: Path, ms: Sequence[int] = (2, 3),
                   order: int = 2) -> dict[tuple[int, int], float]:
    """Mesh the free wheelset for ``params`` (bulk size h, m) and return its (m, 0) (Hz)."""
    from pipeline.core import materials

    steel = materials.solid("wheel_steel")
    sec = _mesh_section(params, work, h, wheelset=True)
    model = build_model(sec, steel.E, steel.nu, steel.rho, order)
    return axial_n0(model, ms, f_max_hz=1.3 * 972.0 * max(ms) / 3.0 + 200.0)


def set_toml_values(path: str | Path, values: Mapping[str, float]) -> None:
    """Rewrite the numeric values of dotted keys in a TOML file, keeping every comment.

    Only the number after ``key =`` on the key's line inside its ``[table]`` is
    replaced (atomically); a key that is not found raises ParameterError.
    """
    import re

    from pipeline.core.io import atomic_path

    lines = Path(path).read_text().splitlines(keepends=True)
    todo = dict(values)
    table = ""
    for i, line in enumerate(lines):
        mt = re.match(r"\s*\[([^\]]+)\]", line)
        if mt:
            table = mt.group(1).strip()
            continue
        mk = re.match(r"(\s*)([A-Za-z0-9_]+)(\s*=\s*)([-+0-9.eE]+)(.*)", line, re.S)
        if mk and f"{table}.{mk.group(2)}" in todo:
            v = todo.pop(f"{table}.{mk.group(2)}")
            new = f"{v:.5f}"
            rest = mk.group(5)
            gap = len(rest) - len(rest.lstrip(" "))  # keep the comment's column
            width = len(mk.group(4)) + gap
            body = rest.lstrip(" ")
            sep = " " * max(1, width - len(new)) if body.strip() else ""
            lines[i] = mk.group(1) + mk.group(2) + mk.group(3) + new + sep + body
    if todo:
        raise ParameterError(f"{path}: parameter {sorted(todo)[0]!r} not found")
    with atomic_path(path) as tmp:
        tmp.write_text("".join(lines))


def calibrate(geometry: str | Path, knobs: Sequence[str] = CALIB_KNOBS,
              targets: Sequence[tuple[int, int, float]] = CALIB_TARGETS, h: float | None = 0.024,
              rel_tol: float = 2e-3, max_iter: int = 6, step_m: float = 5e-4,
              write: bool = True, log=print) -> dict[str, float]:
    """Tune ``knobs`` (geometry parameters, m) so the free wheelset hits ``targets``.

    Newton iteration on f(knobs) − f_target with a forward-difference Jacobian
    (step ``step_m``), on meshes of bulk size ``h`` (the P2 error there is
    < 0.05 % for (2,0) and (3,0): results/modal/convergence_axisym.json), until
    every target is met within ``rel_tol``. Writes the values into the geometry
    file (comments kept) when ``write``. Returns knob values and frequencies.
    """
    import tempfile

    from geometry.wheel import load_wheel

    if len(knobs) != len(targets):
        raise ParameterError(f"calibrate: {len(knobs)} knobs for {len(targets)} targets")
    params = dict(load_wheel(geometry))
    for k in knobs:
        if k not in params:
            raise ParameterError(f"calibrate: unknown knob {k!r}")
    ms = sorted({m for m, _, _ in targets})
    goal = np.array([f for _, _, f in targets])
    with tempfile.TemporaryDirectory(prefix="calib_") as tmp:
        x, f = _calibrate_loop(params, knobs, targets, goal, ms, h, rel_tol, max_iter, step_m,
                               Path(tmp) / "ws.msh", geometry, log)
    x = np.round(x, 5)
    if write:
        old = {k: params[k] for k in knobs}
        set_toml_values(geometry, dict(zip(knobs, x, strict=True)))
        log(f"[calibrate] rewrote {geometry}: " + ", ".join(
            f"{k} {old[k]:.5f} -> {v:.5f} m" for k, v in zip(knobs, x, strict=True)))
    out = {f"calib_{k.replace('.', '_')}": float(v) for k, v in zip(knobs, x, strict=True)}
    out.update({f"calib_f_hz_{m}_{n}": float(v) for (m, n, _), v in zip(targets, f, strict=True)})
    return out


def _calibrate_loop(params, knobs, targets, goal, ms, h, rel_tol, max_iter, step_m, work,
                    geometry, log):
    """Newton iteration of :func:`calibrate`; returns (knob values, frequencies)."""
    from geometry.wheel import check_wheel

    def evaluate(x):
        p = dict(params)
        p.update({k: float(v) for k, v in zip(knobs, x, strict=True)})
        check_wheel(p, f"{geometry} (calibration)")
        fr = wheelset_axial(p, h, work, ms)
        return np.array([fr[(m, n)] for m, n, _ in targets])

    x = np.array([params[k] for k in knobs], float)
    f = evaluate(x)
    log(f"[calibrate] start {dict(zip(knobs, x, strict=True))}: {f}")
    for it in range(max_iter):
        if np.all(np.abs(f / goal - 1) < rel_tol):
            break
        J = np.empty((len(targets), len(knobs)))
        for j in range(len(knobs)):
            dx = np.zeros_like(x)
            dx[j] = step_m
            J[:, j] = (evaluate(x + dx) - f) / step_m
        x = x + np.linalg.solve(J, goal - f)
        f = evaluate(x)
        log(f"[calibrate] iteration {it + 1}: {dict(zip(knobs, np.round(x, 6), strict=True))}"
            f" -> {np.round(f, 2)} Hz")
    if not np.all(np.abs(f / goal - 1) < rel_tol):
        raise ParameterError(f"calibrate: no convergence within {max_iter} iterations "
                             f"(last {f} Hz for targets {goal} Hz)")
    return x, f


# ---------------------------------------------------------------------------
# command line
# ---------------------------------------------------------------------------

def cli(argv: list[str] | None = None) -> object:
    """Parse the command line and run one action (run, figures, calibrate, convergence)."""
    ap = argparse.ArgumentParser(prog="python -m pipeline.modal.axisym",
                                 description=__doc__.split("\n")[0])
    sub = ap.add_subparsers(dest="action", required=True)
    a = sub.add_parser("run", help="solve the free wheelset, free wheel and clamped wheel")
    a.add_argument("--wheelset", default="results/mesh/wheelset_section.msh")
    a.add_argument("--wheel", default="results/mesh/wheel_section.msh")
    a.add_argument("--geometry", default="geometry/wheel.toml",
                   help="wheel parameter file (its calibration knobs go into the summary)")
    a.add_argument("--out-dir", default="results/modal")
    a.add_argument("--f-max", type=float, default=6000.0, help="highest frequency (Hz)")
    a.add_argument("--order", type=int, default=2, help="element order 1, 2 or 3")
    a.add_argument("--solver", default="superlu", choices=("superlu", "pardiso", "auto"))
    a.add_argument("--workers", type=int, default=2,
                   help="harmonics solved at a time in worker processes (1: serial)")
    b = sub.add_parser("figures", help="Fig 9 and Fig 10 from modes.npz")
    b.add_argument("--modes", default="results/modal/modes.npz")
    b.add_argument("--fig9", default="results/figures/fig09_axial_modes.png")
    b.add_argument("--fig10", default="results/figures/fig10_mobility.png")
    c = sub.add_parser("calibrate", help="tune the calibration knobs of the geometry file")
    c.add_argument("--geometry", default="geometry/wheel.toml")
    c.add_argument("--h", type=float, default=0.024, help="bulk mesh size for the search (m)")
    c.add_argument("--dry-run", action="store_true", help="do not write the geometry file")
    d = sub.add_parser("convergence", help="h- and p-refinement study")
    d.add_argument("--geometry", default="geometry/wheel.toml")
    d.add_argument("--out", default="results/modal/convergence_axisym.json")
    d.add_argument("--fig", default="results/figures/fig_conv_axisym.png")
    args = ap.parse_args(argv)
    if args.action == "run":
        return main(args.wheelset, args.wheel, args.out_dir, geometry=args.geometry,
                    f_max_hz=args.f_max, order=args.order, solver=args.solver,
                    workers=args.workers)
    if args.action == "figures":
        return figures(args.modes, args.fig9, args.fig10)
    if args.action == "calibrate":
        out = calibrate(args.geometry, h=args.h, write=not args.dry_run)
        for k, v in out.items():
            print(f"{k} = {v}")
        return out
    return convergence(args.geometry, args.out, args.fig)


if __name__ == "__main__":
    import sys

    from pipeline.core.cli import run

    sys.exit(run(cli))
