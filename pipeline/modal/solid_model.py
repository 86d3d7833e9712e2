"""Full 3D modal model of the wheel: P2 tetrahedra, assembly and the eigensolve.

Card
----
Unknown: the displacement field u(X) (m) of a linear elastic isotropic solid
(wheel steel, paper Table 2) occupying the gmsh volume ``wheel``. Undamped
free vibration u = φ(X) e^{iωt} gives the generalized eigenproblem

    K φ = ω² M φ,     K = ∫ σ(φ):ε(ψ) dV,   M = ∫ ρ φ·ψ dV      (N/m, kg)

(forms in :mod:`pipeline.core.forms`), discretised with quadratic Lagrange
tetrahedra (``ElementVector(ElementTetP2())``) on the curved (10-node)
gmsh mesh when available. Boundary conditions: *free* (six rigid-body modes,
ω = 0, found with the negative shift σ = −(2π·f_σ)² so that K − σM stays
positive definite) or *hub clamped* (u = 0 on the surface ``hub_bore``).
All modes up to ``fmax_hz`` are computed (block shift-invert Krylov,
:mod:`pipeline.core.linalg`) and mass-normalised: φᵀ M φ = 1, ω² = φᵀ K φ.

Input: a gmsh 3D mesh (pipeline.modal.mesh, ``--kind solid``) with volume
``wheel`` and its surface groups. Output: the matrices and the modes (SI).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import meshio
import numpy as np
import scipy.sparse as sp
from scipy.spatial import cKDTree
from skfem import (
    Basis,
    BilinearForm,
    ElementTetP1,
    ElementTetP2,
    ElementVector,
    MeshTet1,
    MeshTet2,
    asm,
)
from skfem.io.meshio import from_meshio

from pipeline.core import linalg
from pipeline.core.errors import ParameterError, ResultError
from pipeline.core.forms import elastic_stiffness, mass
from pipeline.core.io import quiet_skfem_tag_parsing

TWO_PI = 2.0 * math.pi


@dataclass
class Solid3D:
    """A loaded 3D mesh: the skfem mesh and the named node sets of its physical groups."""

    mesh: object
    groups: dict[str, np.ndarray] = field(default_factory=dict)   # name -> scalar P2 dof indices
    points: dict[str, np.ndarray] = field(default_factory=dict)   # name -> (3,) coordinates (m)
    path: str = ""
    curved: bool = True


def load_solid(path: str | Path, curved: bool = True) -> Solid3D:
    """Read a gmsh 3D mesh (4- or 10-node tetrahedra) with its physical groups.

    ``curved=True`` keeps the quadratic (10-node) geometry as ``MeshTet2``
    (isoparametric P2: the curved wheel surfaces are represented to O(h³));
    ``False`` uses straight tetrahedra (``MeshTet1``) on the same vertices.
    ``groups`` maps each physical surface/volume name to the P2 scalar DOF
    indices of the nodes it contains (its triangle vertices and mid-edge
    nodes), ``points`` each physical point to its coordinates.
    """
    path = Path(path)
    if not path.exists():
        raise ResultError(f"{path}: mesh missing; build it with `make {path}`")
    msh = meshio.read(path)
    cells = msh.cells_dict
    kind = "tetra10" if "tetra10" in cells else "tetra" if "tetra" in cells else None
    if kind is None:
        raise ResultError(f"{path}: no tetrahedra in the mesh")
    t = cells[kind][:, :4]
    used = np.unique(t)
    if kind == "tetra10" and curved:
        with quiet_skfem_tag_parsing():
            mesh = from_meshio(msh)
        assert isinstance(mesh, MeshTet2)
    else:
        curved = False
        remap = -np.ones(msh.points.shape[0], dtype=np.int64)
        remap[used] = np.arange(used.size)
        mesh = MeshTet1(np.ascontiguousarray(msh.points[used].T), np.ascontiguousarray(remap[t].T))
    locs = Basis(mesh, ElementTetP2(), intorder=1).doflocs
    tree = cKDTree(locs.T)
    scale = float(np.ptp(locs, axis=1).max())
    groups: dict[str, np.ndarray] = {}
    points: dict[str, np.ndarray] = {}
    for name, sets in msh.cell_sets_dict.items():
        if name.startswith("gmsh:"):
            continue
        nodes = []
        for ctype, idx in sets.items():
            conn = cells[ctype][idx]
            if ctype == "vertex":
                points[name] = msh.points[conn[0, 0]].copy()
            nodes.append(np.unique(conn))
        if not nodes:
            continue
        nodes = np.unique(np.concatenate(nodes))
        dist, dof = tree.query(msh.points[nodes])
        # P1 meshes only carry vertices; mid-edge nodes of the surface are added below.
        groups[name] = np.unique(dof[dist < 1e-9 * scale])
    if not curved:
        # add the P2 mid-edge DOFs lying on the faces of each surface group
        for name, ctype_sets in msh.cell_sets_dict.items():
            if name.startswith("gmsh:"):
                continue
            tri = [cells[c][i][:, :3] for c, i in ctype_sets.items() if c.startswith("triangle")]
            if not tri:
                continue
            tri = np.concatenate(tri)
            mids = np.concatenate([(msh.points[tri[:, a]] + msh.points[tri[:, b]]) / 2
                                   for a, b in ((0, 1), (1, 2), (0, 2))])
            dist, dof = tree.query(mids)
            extra = dof[dist < 1e-9 * scale]
            groups[name] = np.unique(np.concatenate([groups.get(name, []), extra])).astype(int)
    return Solid3D(mesh=mesh, groups=groups, points=points, path=str(path), curved=curved)


def _scalar_element(order: int):
    """Return the scalar Lagrange tetrahedron of ``order`` (1 or 2)."""
    if order not in (1, 2):
        raise ParameterError(f"element order {order}: expected 1 or 2")
    return ElementTetP1() if order == 1 else ElementTetP2()


def lift_p1_to_p2(mesh, phi1: np.ndarray) -> np.ndarray:
    """Return the P1 vector fields ``phi1`` (3·N_vertices, k) as P2 DOF vectors on ``mesh``.

    A P1 field is exactly representable in P2: vertex values are kept and each
    mid-edge value is the mean of its two vertices (skfem's P2 numbering: the
    vertices, then the edges of ``mesh.edges``; vector DOFs interleaved 3j + a).
    Used for the p-refinement study, so that P1 modes are classified by the
    same P2 sampler as the production modes.
    """
    nv, ne = mesh.p.shape[1], mesh.edges.shape[1]
    k = phi1.shape[1]
    v = phi1.reshape(nv, 3, k)
    mid = 0.5 * (v[mesh.edges[0]] + v[mesh.edges[1]])
    return np.concatenate([v, mid]).reshape(3 * (nv + ne), k)


def assemble(mesh, solid, intorder: int = 2, method: str = "blocks", order: int = 2):
    """Assemble the P2 (or, ``order=1``, P1) stiffness K (N/m) and mass M (kg) for ``solid``.

    ``method="forms"`` assembles :func:`pipeline.core.forms.elastic_stiffness` and
    :func:`pipeline.core.forms.mass` on ``ElementVector(ElementTetP2())`` directly.
    ``method="blocks"`` (default, the same matrices to round-off and several
    times faster, tested) uses the component split of the same bilinear form: for
    u = φ_j e_b, v = φ_i e_a,

        a(u, v) = ∫ λ ∂_a φ_i ∂_b φ_j + μ ∂_b φ_i ∂_a φ_j + μ δ_ab ∇φ_i·∇φ_j dV,
        m(u, v) = δ_ab ∫ ρ φ_i φ_j dV,

    so K = Σ_ab (λ D_ab + μ D_ba + μ δ_ab Σ_c D_cc) ⊗ E_ab and M = M_s ⊗ I₃,
    with the six scalar matrices D_ab = ∫ ∂_a φ_i ∂_b φ_j (D_ba = D_abᵀ), E_ab
    the 3×3 unit matrices; ⊗ reproduces skfem's interleaved vector DOFs 3j + a.

    ``intorder`` is the quadrature degree of the stiffness: 2 integrates
    ∇P2·∇P2 exactly on straight tetrahedra; the consistent mass (degree 4) is
    always integrated with degree 4. Returns ``(basis, K, M, timings)``.
    """
    t0 = time.perf_counter()
    el = _scalar_element(order)
    basis = Basis(mesh, ElementVector(el), intorder=intorder)
    if method == "forms":
        K = elastic_stiffness(solid.lam, solid.mu).assemble(basis).tocsr()
        t1 = time.perf_counter()
        mbasis = basis if intorder >= 4 else Basis(mesh, ElementVector(el), intorder=4)
        M = mass(solid.rho).assemble(mbasis).tocsr()
    elif method == "blocks":
        sb = Basis(mesh, el, intorder=intorder)
        D = {}
        for a in range(3):
            for b in range(a, 3):
                @BilinearForm
                def d_ab(u, v, w, a=a, b=b):
                    return v.grad[a] * u.grad[b]

                D[a, b] = asm(d_ab, sb).tocsr()
        lap = D[0, 0] + D[1, 1] + D[2, 2]
        K = None
        for a in range(3):
            for b in range(3):
                Dab = D[a, b] if a <= b else D[b, a].T
                blk = solid.lam * Dab + solid.mu * Dab.T + (solid.mu * lap if a == b else 0.0)
                E = sp.csr_matrix(([1.0], ([a], [b])), shape=(3, 3))
                term = sp.kron(blk, E, format="csr")
                K = term if K is None else K + term
        t1 = time.perf_counter()

        @BilinearForm
        def m_s(u, v, w):
            return solid.rho * u * v

        Ms = asm(m_s, Basis(mesh, el, intorder=4))
        M = sp.kron(Ms, sp.eye(3), format="csr")
    else:
        raise ParameterError(f"assembly method {method!r}: expected 'blocks' or 'forms'")
    t2 = time.perf_counter()
    return basis, K.tocsr(), M.tocsr(), {"assembly_stiffness_s": t1 - t0,
                                         "assembly_mass_s": t2 - t1}


def solve_modes(K, M, fmax_hz: float, solver: str = "auto", fixed: np.ndarray | None = None,
                f_shift_hz: float = 100.0, block: int = 12, tol: float = 1e-10):
    """Return every mode below ``fmax_hz`` and the first one above (proof of completeness).

    K φ = ω² M φ with the DOFs ``fixed`` (indices) clamped; block
    shift-invert Krylov (:func:`pipeline.core.linalg.eigh_below`) with the shift
    σ = −(2π f_shift)², below every eigenvalue, so that K − σM is positive
    definite also for the free solid's rigid-body modes (ω = 0). The shift
    is not taken closer to 0: the rigid modes' Ritz values ν = 1/(0 − σ)
    dominate ‖S‖, and the relative error of each solve is amplified by
    ~(λ₁ − σ)/|σ| in the elastic eigenvalues; at 100 Hz PARDISO and SuperLU
    agree to round-off.

    Returns ``(f_hz, lam, phi, info)`` with ``phi`` (n_dof, k) mass-normalised
    (zero on ``fixed``), f = sign(λ)√|λ|/2π, and ``info`` the timings (s),
    subspace size and factor statistics.
    """
    n = K.shape[0]
    free = np.ones(n, dtype=bool)
    if fixed is not None and len(fixed):
        free[np.asarray(fixed)] = False
    Kf, Mf = (K[free][:, free], M[free][:, free]) if not free.all() else (K, M)
    sigma = -(TWO_PI * f_shift_hz) ** 2
    t0 = time.perf_counter()
    solve = linalg.factorize((Kf - sigma * Mf).tocsr(), solver, spd=True)
    t1 = time.perf_counter()
    info: dict = {}
    lam, phi_f = linalg.eigh_below(Kf, Mf, (TWO_PI * fmax_hz) ** 2, sigma, solve=solve,
                                   block=block, tol=tol, info=info)
    t2 = time.perf_counter()
    phi = np.zeros((n, phi_f.shape[1]))
    phi[free] = phi_f
    f_hz = np.sign(lam) * np.sqrt(np.abs(lam)) / TWO_PI
    info.update({"factorisation_s": t1 - t0, "eigensolver_s": t2 - t1, "n_dof": int(Kf.shape[0]),
                 "nnz_K": int(Kf.nnz), "nnz_factor": int(getattr(solve, "factor_nnz", 0)),
                 "factor_memory_gb": getattr(solve, "memory_kb", 0) / 1e6,
                 "solver": linalg.resolve_solver(solver, Kf.shape[0])})
    if hasattr(solve, "free"):
        solve.free()
    return f_hz, lam, phi, info
