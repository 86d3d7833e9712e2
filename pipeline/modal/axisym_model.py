"""Axisymmetric Fourier-harmonic model of the wheel(set) section: mesh, operators, constraints.

Card
----
Unknowns: for each harmonic m = 0, 1, ..., M the section amplitudes
(U, V, W)(r, y) of u_r = U cos mθ, u_θ = V sin mθ, u_y = W cos mθ (m), on the
meridional section of the wheel(set) (x = r, y = axial, pipeline.core.contracts),
Lagrange triangles P1/P2/P3 (production P2). Weak forms and strains:
``pipeline.core.forms`` (axisymmetric section; Zienkiewicz & Taylor vol. 1 ch. 15).
Per harmonic, the generalized eigenproblem

    K_m φ = ω² M_m φ,    K_m = c_m (A + m S + m² C),   M_m = c_m M₀,

with c_m = 2π (m = 0), π (m ≥ 1), so that φᵀ M_m φ = 1 is the mass
normalisation of the 3D field (kg): stored modes are 3D mass-normalised and
their modal mass is 1 kg. A, S, C and M₀ are assembled once
(:func:`build_model`); each harmonic is one sparse combination
(:func:`harmonic_matrices`).

Axis conditions (wheelset: the axle section reaches r = 0). A field is smooth
and single-valued on the axis only if its Cartesian components there do not
depend on θ. With u_X = u_r cos θ − u_θ sin θ, u_Z = u_r sin θ + u_θ cos θ
(in the cross-section plane) and the ansatz above:

* m = 0: U = V = 0 (W free: axial motion of the axis);
* m = 1: u_X = U cos²θ − V sin²θ, u_Z = (U + V) sin θ cos θ, constant iff
  U + V = 0, i.e. u_r = −u_θ (then u_X = U, a lateral translation of the axis
  point); and W = 0 (u_y = W cos θ must be single-valued);
* m ≥ 2: U = V = W = 0.

They are imposed by condensation φ = T φ_r (:func:`constraint_map`: V slaved
to −U on the axis for m = 1; zero DOFs removed). Without them the discrete
energy is finite only because the quadrature points avoid r = 0 (the exact
energy of such a field is infinite, e.g. ∫ (U + mV)²/r dr), a variational
crime (tests show it).

Boundary conditions (``bc``): ``free`` (free wheel or free wheelset: the
paper's model and the production one), ``clamped`` (all DOFs of the hub bore
curve ``hub_bore`` zero).

Input: a gmsh section mesh (pipeline.modal.mesh) with its physical groups;
E, ν, ρ of one isotropic solid. Output: :class:`Model` (SI).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path

import meshio
import numpy as np
import scipy.sparse as sp
from scipy.spatial import cKDTree
from skfem import Basis, ElementTriP1, ElementTriP2, ElementTriP3, ElementVector, Mesh, asm

from pipeline.core import forms
from pipeline.core.errors import ParameterError, ResultError
from pipeline.core.io import quiet_skfem_tag_parsing

AXIS_TOL_M = 1e-9  # a DOF with r below this lies on the axle axis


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


def element(order: int):
    """Return the scalar Lagrange triangle of ``order`` (1, 2 or 3)."""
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
    t0 = time.perf_counter()
    lam = E * nu / ((1 + nu) * (1 - 2 * nu))  # Lamé λ (Timoshenko & Goodier §6)
    mu = E / (2 * (1 + nu))
    e = element(order)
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
