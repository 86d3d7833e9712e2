"""Full 3D modal model of the wheel (P2 tetrahedra), classified, compared with the axisymmetric one.

Physics card
------------
Unknown: the displacement field u(X) (m) of a linear elastic isotropic solid
(wheel steel, paper Table 2) occupying the gmsh volume ``wheel``. Undamped
free vibration u = φ(X) e^{iωt} gives the generalized eigenproblem

    K φ = ω² M φ,     K = ∫ σ(φ):ε(ψ) dV,   M = ∫ ρ φ·ψ dV      (N/m, kg)

(forms in :mod:`pipeline.core.forms`), discretised with quadratic Lagrange
tetrahedra (``ElementVector(ElementTetP2())``) on the curved (10-node)
gmsh mesh when available. Boundary conditions: *free* (six rigid-body modes,
ω = 0, found with the negative shift σ = −(2π·f_σ)² so that K − σM stays
positive definite) or *hub clamped* (u = 0 on the surface ``hub_bore``).
All modes up to ``fmax_hz`` are computed (shift-invert Lanczos,
:mod:`pipeline.core.linalg`) and mass-normalised: φᵀ M φ = 1, ω² = φᵀ K φ.

Classification (the labels (m, n, family) of pipeline.core.contracts)
----------------------------------------------------------------
Cylindrical frame of pipeline.core.contracts: axis = X2 (the section's y), θ from
direction +3 toward +1, so X = (r sin θ, y, r cos θ) and
e_r = (sin θ, 0, cos θ), e_θ = (cos θ, 0, −sin θ), e_y = (0, 1, 0).
Each mode is sampled on N_θ equally spaced meridian half-planes at section
points (r_j, y_j) and Fourier-analysed in θ (discrete Fourier series, exact
for harmonics |m| < N_θ/2). The energy of harmonic m is

    E_m = c_m Σ_j w_j Σ_c |ẑ_{c,m}(r_j, y_j)|²,   c_0 = 2π, c_m = π,
    w_j = r_j ΔA_j                                   (the kinetic-energy weight),

and the mode's nodal-diameter count m is argmax E_m; its purity is
E_m / Σ E. The harmonic-m part is then rotated to the contract's partner
(u_r, u_y ∝ cos mθ, u_θ ∝ sin mθ) and handed, as a section profile (U, V, W),
to the axisymmetric model's classifier (:func:`pipeline.modal.axisym.classify`),
which counts nodal circles n and names the family. For m ≥ 1 the 3D model
finds both twins (cos and sin partners) at (almost) the same frequency; the
twins are paired.

Agreement with the axisymmetric model (issue 2, item 3)
-------------------------------------------------------
For each harmonic m the 3D modes (twins averaged) and the axisymmetric modes
are matched by label (n, family) and frequency; the relative difference
|f_3D − f_axi| / f_axi is reported per mode, with its maximum.

Mesh and convergence (issue 2, items 3 and 7)
---------------------------------------------
The production mesh is ``results/mesh/wheel_solid.msh`` with the ``[mesh]
solid_*`` sizes of geometry/wheel.toml: bulk 35 mm, 11.4 mm at the tread and
flange, 11 mm in the web (2-4 P2 elements through the 20-38 mm web and at
least 4 per half-wave of the n = 3 web modes). The web size decides the
agreement: the web-bending modes (n ≥ 1) converge from above and were
0.4-1.7 % stiff with a 17.5 mm web size, while the (m, 0) rim modes were
already within 0.15 %. ``converge`` (``make convergence``) refines a
geometrically similar family of the production builder (every size ∝ h,
:func:`geometry.wheel.build_solid` with ``similar``) and solves it with P2 on
the curved mesh and with P1 on its straight vertices (p-refinement; the P1
modes are lifted exactly into P2, :func:`lift_p1_to_p2`, to be classified the
same way); it reports the observed orders and Richardson values.

Inputs: a gmsh 3D mesh with volume ``wheel`` (and ``hub_bore`` for the
clamped case); materials from ``params/materials.toml``.
Outputs: ``modes_3d.npz`` (frequencies, labels, harmonic energies, contact
displacements, mode shapes at the P2 nodes), ``modes_3d.vtu`` (ParaView, one
point-data vector field per mode) and ``compare_axisym_3d.json``.
"""

from __future__ import annotations

import argparse
import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import scipy.sparse as sp

from pipeline.core import linalg
from pipeline.core.errors import ParameterError, ResultError
from pipeline.core.io import quiet_skfem_tag_parsing

TWO_PI = 2.0 * math.pi
FMAX_MARGIN = 0.05  # 3D modes are solved to (1 + margin) fmax for the comparison


# ---------------------------------------------------------------------------
# mesh
# ---------------------------------------------------------------------------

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
    import meshio
    from scipy.spatial import cKDTree
    from skfem import Basis, ElementTetP2, MeshTet1, MeshTet2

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
        from skfem.io.meshio import from_meshio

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


# ---------------------------------------------------------------------------
# assembly and solution
# ---------------------------------------------------------------------------

def _scalar_element(order: int):
    from skfem import ElementTetP1, ElementTetP2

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
    ``method="blocks"`` (default, the same matrices to round-off, ~3-4x
    faster, tested) uses the component split of the same bilinear form: for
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
    from skfem import Basis, BilinearForm, ElementVector, asm

    from pipeline.core.forms import elastic_stiffness, mass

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
    ~(λ₁ − σ)/|σ| in the elastic eigenvalues (measured on a cylinder: PARDISO
    and SuperLU agree to 1e-8 with f_shift = 20 Hz, to 1e-13 with 100 Hz).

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


# ---------------------------------------------------------------------------
# sampling in cylindrical coordinates and harmonic analysis
# ---------------------------------------------------------------------------

def cylindrical_to_xyz(r, theta, y):
    """Return X = (r sin θ, y, r cos θ) (pipeline.core.contracts), shape (3, ...)."""
    return np.array([r * np.sin(theta), y * np.ones_like(theta), r * np.cos(theta)])


def cylindrical_basis(theta):
    """Return the unit vectors e_r, e_θ, e_y as arrays of shape (3, ...)."""
    s, c = np.sin(theta), np.cos(theta)
    z, o = np.zeros_like(theta), np.ones_like(theta)
    return np.array([s, z, c]), np.array([c, z, -s]), np.array([z, o, z])


def probe_matrix(mesh, x: np.ndarray,
                 outside_tol: float = 0.25) -> tuple[sp.csr_matrix, np.ndarray]:
    """Return (P, ok): P @ u_scalar gives a scalar P2 field at the points ``x`` (3, p).

    Each point is located in the straight tetrahedron (vertices of ``mesh``)
    whose barycentric coordinates are least negative among the 12 with the
    nearest centroids; points marginally outside the faceted mesh (curved
    surfaces) are evaluated by extrapolating that element's quadratic field.
    ``ok`` is False for points farther out than ``outside_tol`` in barycentric
    measure; their rows are zero.
    """
    from scipy.spatial import cKDTree
    from skfem import Basis, ElementTetP2

    p, t = mesh.p, mesh.t
    basis = Basis(mesh, ElementTetP2(), intorder=1)
    elem = ElementTetP2()
    cent = p[:, t].mean(axis=1)
    tree = cKDTree(cent.T)
    _, cand = tree.query(x.T, k=min(12, t.shape[1]))
    cand = np.atleast_2d(cand)
    p0 = p[:, t[0]]
    A = np.stack([p[:, t[1]] - p0, p[:, t[2]] - p0, p[:, t[3]] - p0], axis=-1)  # (3, ne, 3)
    Ainv = np.linalg.inv(np.moveaxis(A, 0, 1))  # (ne, 3, 3)
    best = np.full(x.shape[1], -np.inf)
    best_e = np.zeros(x.shape[1], dtype=np.int64)
    best_X = np.zeros((3, x.shape[1]))
    for j in range(cand.shape[1]):
        e = cand[:, j]
        X = np.einsum("pij,jp->ip", Ainv[e], x - p0[:, e])
        bary = np.vstack([1.0 - X.sum(axis=0), X])
        score = bary.min(axis=0)
        better = score > best
        best[better], best_e[better], best_X[:, better] = score[better], e[better], X[:, better]
    ok = best > -outside_tol
    rows, cols, vals = [], [], []
    for i in range(elem.doflocs.shape[0]):
        phi_i, _ = elem.lbasis(best_X, i)
        rows.append(np.arange(x.shape[1]))
        cols.append(basis.element_dofs[i, best_e])
        vals.append(np.where(ok, phi_i, 0.0))
    P = sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                      shape=(x.shape[1], basis.N))
    return P, ok


@dataclass
class SectionSampler:
    """Samples mode shapes on N_θ meridian half-planes at section points (r_j, y_j)."""

    r: np.ndarray          # (p,) m
    y: np.ndarray          # (p,) m
    weight: np.ndarray     # (p,) r ΔA (m³/rad)
    n_theta: int
    P: sp.csr_matrix       # (p·N_θ, n_scalar)
    theta: np.ndarray | None = None  # (N_θ,) sample angles (rad); None: 2πi/N_θ

    def cylindrical(self, phi: np.ndarray) -> np.ndarray:
        """Return (u_r, u_θ, u_y) of the vector P2 fields ``phi`` (3 n, k): shape (3, p, N_θ, k)."""
        k = phi.shape[1]
        ux = np.stack([self.P @ phi[c::3] for c in range(3)])          # (3, p·N_θ, k)
        ux = ux.reshape(3, self.r.size, self.n_theta, k)
        theta = self.theta
        if theta is None:
            theta = TWO_PI * np.arange(self.n_theta) / self.n_theta
        er, et, ey = cylindrical_basis(theta)
        return np.stack([np.einsum("ct,cptk->ptk", e, ux) for e in (er, et, ey)])

    def harmonics(self, phi: np.ndarray, m_max: int):
        """Return (energy (k, m_max+1), z (3, p, m_max+1, k) complex): :func:`fourier_harmonics`."""
        return fourier_harmonics(self.cylindrical(phi), self.weight, m_max)


def fourier_harmonics(u: np.ndarray, weight: np.ndarray, m_max: int):
    """Return (energy (k, m_max+1), z (3, p, m_max+1, k) complex) of the θ-Fourier series.

    ``u`` (3, p, N_θ, k): cylindrical components sampled at N_θ equally spaced
    angles θ_0 + 2πi/N_θ (θ_0 only rotates the phases of z, not the energies).
    z_{c,m} = (1/π) Σ_θ u_c e^{−imθ} Δθ (m ≥ 1), (1/2π) Σ ... (m = 0), so that
    u_c = Re Σ_m z_{c,m} e^{imθ}; energy E_m = c_m Σ_j w_j Σ_c |z_{c,m}|².
    """
    n_theta = u.shape[2]
    zf = np.fft.rfft(u, axis=2) / n_theta                              # (3, p, N_θ/2+1, k)
    z = 2.0 * zf[:, :, : m_max + 1]
    z[:, :, 0] *= 0.5
    cm = np.array([TWO_PI] + [math.pi] * m_max)
    energy = np.einsum("p,cpmk->km", weight, np.abs(z) ** 2) * cm
    return energy, z


def section_sampler(mesh, n_theta: int = 48, spacing: float | None = None,
                    points: tuple[np.ndarray, np.ndarray] | None = None,
                    thetas: np.ndarray | None = None, theta_grid: float = 0.0) -> SectionSampler:
    """Build a :class:`SectionSampler` for ``mesh`` (axis X2, θ per pipeline.core.contracts).

    Section points: ``points = (r, y)`` if given (weights: r, i.e. uniform
    area), else a uniform (r, y) grid of pitch ``spacing`` (default: a third
    of the median edge length) kept where it lies inside the mesh at
    θ = ``theta_grid``. Sample angles: ``thetas`` if given (a sector mesh,
    pipeline.piezo.cyclic), else the N_θ angles 2πi/N_θ.
    """
    X = mesh.p
    r_all = np.hypot(X[0], X[2])
    y_all = X[1]
    if points is None:
        if spacing is None:
            edges = mesh.p[:, mesh.edges]
            spacing = float(np.median(np.linalg.norm(edges[:, 1] - edges[:, 0], axis=0))) / 3.0
        rg = np.arange(r_all.min() + spacing / 2, r_all.max(), spacing)
        yg = np.arange(y_all.min() + spacing / 2, y_all.max(), spacing)
        R, Y = (a.ravel() for a in np.meshgrid(rg, yg, indexing="ij"))
        P0, ok = probe_matrix(mesh, cylindrical_to_xyz(R, np.full_like(R, theta_grid), Y),
                              outside_tol=1e-9)
        r, y = R[ok], Y[ok]
        w = r * spacing ** 2
    else:
        r, y = (np.asarray(a, dtype=float) for a in points)
        w = r.copy()
    theta = TWO_PI * np.arange(n_theta) / n_theta if thetas is None else np.asarray(thetas, float)
    n_theta = theta.size
    RR = np.repeat(r, n_theta)
    TT = np.tile(theta, r.size)
    YY = np.repeat(y, n_theta)
    P, _ = probe_matrix(mesh, cylindrical_to_xyz(RR, TT, YY))
    return SectionSampler(r=r, y=y, weight=w, n_theta=n_theta, P=P,
                          theta=None if thetas is None else theta)


def harmonic_profile(z: np.ndarray, m: int) -> np.ndarray:
    """Return the real section profile (U, V, W) (3, p) of harmonic ``m`` from ``z`` (3, p).

    The harmonic is rotated to the contract's partner u_r = U cos mθ,
    u_θ = V sin mθ, u_y = W cos mθ (m = 0: u_θ = V, θ-independent): with
    (ζ_r, ζ_θ, ζ_y) = (z_r, i z_θ, z_y) = (U, V, W) e^{−iβ}, β = ½ arg Σ ζ².
    """
    if m == 0:
        return z.real.copy()
    zeta = np.stack([z[0], 1j * z[1], z[2]])
    beta = 0.5 * np.angle(np.sum(zeta ** 2))
    prof = (zeta * np.exp(-1j * beta)).real
    return prof


# ---------------------------------------------------------------------------
# twins and comparison
# ---------------------------------------------------------------------------

def pair_twins(f_hz: np.ndarray, m_nd: np.ndarray, labels: list[tuple],
               rel_tol: float = 5e-3) -> np.ndarray:
    """Return ``twin`` (k,) int: the index of each mode's twin, or −1.

    Modes with the same m ≥ 1 and label whose frequencies differ by less than
    ``rel_tol`` (relative) are paired, closest first. Axisymmetry makes the
    twins degenerate; the 3D mesh breaks it slightly, so the split measures
    the 3D mesh's lack of rotational symmetry.
    """
    k = f_hz.size
    twin = -np.ones(k, dtype=int)
    cand = []
    for i in range(k):
        for j in range(i + 1, k):
            if m_nd[i] == m_nd[j] and m_nd[i] >= 1 and labels[i] == labels[j] and f_hz[i] > 0:
                d = abs(f_hz[j] - f_hz[i]) / f_hz[i]
                if d < rel_tol:
                    cand.append((d, i, j))
    for _, i, j in sorted(cand):
        if twin[i] < 0 and twin[j] < 0:
            twin[i], twin[j] = j, i
    return twin


def compare_with_axisym(f3d: np.ndarray, m3d: np.ndarray, lab3d: list[tuple], twin: np.ndarray,
                        f_axi: np.ndarray, m_axi: np.ndarray, lab_axi: list[tuple],
                        fmax_hz: float, rel_window: float = 0.03) -> list[dict]:
    """Match 3D modes (twins averaged) with the axisymmetric modes.

    Pass 1: within one (m, n, family) both lists are taken in frequency order
    and matched one to one (``matched_by = "label"``). Pass 2: an
    axisymmetric mode left without a partner is matched to the nearest
    unused 3D mode of the same m within ``rel_window`` (relative), and both
    labels are kept (``matched_by = "m_and_frequency"``, ``label_3d``): the
    two classifiers can disagree on in-plane modes whose radial and
    circumferential parts are comparable, and near avoided crossings. Returns
    one record per axisymmetric mode below ``fmax_hz``; ``f3d_hz`` is NaN if
    no 3D partner was found.
    """
    entries = []  # (m, label, f) of the distinct 3D modes
    seen = set()
    for i in range(f3d.size):
        if i in seen or lab3d[i] is None:
            continue
        j = twin[i]
        f = f3d[i] if j < 0 else 0.5 * (f3d[i] + f3d[j])
        seen.update({i, j})
        entries.append((int(m3d[i]), tuple(lab3d[i]), float(f)))
    used = np.zeros(len(entries), dtype=bool)
    order_a = np.argsort(f_axi)
    out: list[dict] = []
    rank: dict[tuple, int] = {}
    pending = []
    for i in order_a:
        key = (int(m_axi[i]),) + tuple(lab_axi[i])
        q = rank.get(key, 0)
        rank[key] = q + 1
        cand = sorted((e[2], k) for k, e in enumerate(entries) if (e[0],) + e[1] == key)
        f = float(f_axi[i])
        if q < len(cand):
            used[cand[q][1]] = True
            if f <= fmax_hz:
                g = cand[q][0]
                out.append({"m": key[0], "n": key[1], "family": key[2], "f_axisym_hz": f,
                            "f3d_hz": g, "rel_diff": (g - f) / f, "matched_by": "label"})
        elif f <= fmax_hz:
            pending.append((key, f))
    for key, f in pending:
        best, bk = float("nan"), -1
        for k, (m, _lab, g) in enumerate(entries):
            if not used[k] and m == key[0] and abs(g - f) / f <= rel_window:
                if bk < 0 or abs(g - f) < abs(best - f):
                    best, bk = g, k
        rec = {"m": key[0], "n": key[1], "family": key[2], "f_axisym_hz": f, "f3d_hz": best,
               "rel_diff": (best - f) / f if bk >= 0 else float("nan"),
               "matched_by": "m_and_frequency" if bk >= 0 else "none"}
        if bk >= 0:
            used[bk] = True
            rec["label_3d"] = [entries[bk][1][0], entries[bk][1][1]]
        out.append(rec)
    out.sort(key=lambda d: d["f_axisym_hz"])
    return out


# ---------------------------------------------------------------------------
# classification of a set of 3D modes
# ---------------------------------------------------------------------------

def classify_modes(sampler: SectionSampler, phi: np.ndarray, f_hz: np.ndarray, m_max: int,
                   classify=None, **classify_kw):
    """Return (m_nd, n_nc, family, purity, energy) of the 3D modes ``phi``.

    m is the dominant θ-harmonic (module docstring); (n, family) come from
    ``classify(r, y, U, V, W, m, weight=..., f_hz=..., **classify_kw)``
    applied to the harmonic-m section profile (default
    :func:`pipeline.modal.axisym.classify`, the axisymmetric model's own classifier,
    so both models are labelled by one rule).
    """
    if classify is None:
        from pipeline.modal.axisym import classify
    energy, z = sampler.harmonics(phi, m_max)
    m_nd = energy.argmax(axis=1)
    purity = energy.max(axis=1) / np.maximum(energy.sum(axis=1), 1e-300)
    n_nc = np.zeros(f_hz.size, dtype=int)
    family = []
    for i in range(f_hz.size):
        prof = harmonic_profile(z[:, :, m_nd[i], i], int(m_nd[i]))
        _, n, fam = classify(sampler.r, sampler.y, prof[0], prof[1], prof[2], int(m_nd[i]),
                             weight=sampler.weight,
                             f_hz=float(abs(f_hz[i])) if f_hz[i] > 0 else 0.0,
                             **classify_kw)
        n_nc[i] = n
        family.append(fam)
    return m_nd.astype(int), n_nc, np.array(family), purity, energy


# ---------------------------------------------------------------------------
# the axisymmetric reference (the other model of issue 2, item 3)
# ---------------------------------------------------------------------------

def axisym_reference(section_path: str | Path, solid, fmax_hz: float, bc: str = "free",
                     order: int = 2, solver: str = "auto") -> dict:
    """Solve the axisymmetric model (:func:`pipeline.modal.axisym.solve_variant`) of the same wheel.

    Every harmonic up to ``fmax_hz``, labelled by the axisymmetric model
    itself. Returns arrays ``f_hz``, ``m_nd``, ``n_nc``, ``family``, the wall
    time ``wall_s`` (assembly + all harmonics) and ``ndof`` (per harmonic).
    """
    from pipeline.modal import axisym as modal

    t0 = time.perf_counter()
    sec = modal.load_section(section_path)
    model = modal.build_model(sec, solid.E, solid.nu, solid.rho, order=order)
    var = modal.solve_variant(model, bc, f_max_hz=fmax_hz, solver=solver)
    return {"f_hz": np.asarray(var.f_hz), "m_nd": np.asarray(var.m_nd, dtype=int),
            "n_nc": np.asarray(var.n_nc, dtype=int), "family": np.asarray(var.family),
            "wall_s": time.perf_counter() - t0, "ndof": int(model.ndof)}


def nodal_r_range(solid3d: Solid3D) -> tuple[float, float]:
    """Radii over which nodal circles are counted (m): web root to tread.

    The same rule as the axisymmetric model (pipeline.modal.axisym): from the
    smallest radius of the web faces (groups ``web*``) to the largest radius
    of the wheel; the whole radial extent if there are no web groups.
    """
    from skfem import Basis, ElementTetP2

    locs = Basis(solid3d.mesh, ElementTetP2(), intorder=1).doflocs
    r = np.hypot(locs[0], locs[2])
    web = [g for name, g in solid3d.groups.items() if name.startswith("web")]
    r_lo = float(r[np.concatenate(web)].min()) if web else float(r.min())
    return r_lo, float(r.max())


# ---------------------------------------------------------------------------
# output
# ---------------------------------------------------------------------------

def write_vtu(path: str | Path, mesh, phi: np.ndarray, f_hz: np.ndarray, labels: list[str]) -> Path:
    """Write the modes as a ParaView-readable VTU (quadratic tetrahedra, one vector field per mode).

    Points are the P2 nodes (vertices and mid-edge nodes; skfem's P2 edge
    order (01, 12, 02, 03, 13, 23) is VTK's ``tetra10`` order). Each field
    ``mode_<i>_<m>_<n>_<family>_<f>Hz`` is the mass-normalised displacement
    (m per unit modal coordinate, kg^-1/2), float32.
    """
    import meshio
    from skfem import Basis, ElementTetP2

    from pipeline.core.io import atomic_path

    sb = Basis(mesh, ElementTetP2(), intorder=1)
    pts = sb.doflocs.T
    cells = [("tetra10", sb.element_dofs.T.astype(np.int64))]
    data = {}
    for i in range(phi.shape[1]):
        key = f"mode_{i:03d}_{labels[i]}_{f_hz[i]:.1f}Hz"
        data[key] = phi[:, i].reshape(-1, 3).astype(np.float32)
    path = Path(path)
    with atomic_path(path) as tmp:
        meshio.write(str(tmp), meshio.Mesh(pts, cells, point_data=data), file_format="vtu")
    return path


# ---------------------------------------------------------------------------
# the stage
# ---------------------------------------------------------------------------

def label_strings(m_nd, n_nc, family) -> list[str]:
    """Return ``"<m>_<n>_<family>"`` per mode."""
    return [f"{m}_{n}_{fam}" for m, n, fam in zip(m_nd, n_nc, family, strict=True)]


def run_case(solid3d: Solid3D, solid, fmax_hz: float, bc: str = "free", solver: str = "auto",
             intorder: int = 2, n_theta: int = 48, m_max: int = 16, block: int = 12,
             classify_kw: dict | None = None, keep_matrices: bool = False,
             order: int = 2) -> dict:
    """Assemble, solve to ``fmax_hz`` and classify one boundary-condition case.

    ``bc``: ``free`` or ``clamped`` (u = 0 on the P2 nodes of ``hub_bore``).
    ``order=1``: P1 tetrahedra on the straight mesh (p-refinement study; free
    only); the modes are returned lifted to P2 DOFs (:func:`lift_p1_to_p2`).
    Returns a dict with ``basis``, ``f_hz``, ``phi``, labels, twins, timings.
    """
    if bc not in ("free", "clamped"):
        raise ParameterError(f"bc = {bc!r}: expected 'free' or 'clamped'")
    if 2 * m_max >= n_theta:
        raise ParameterError(f"n_theta = {n_theta} must exceed 2 m_max = {2 * m_max} (Nyquist)")
    if order == 1 and (solid3d.curved or bc != "free"):
        raise ParameterError("P1: free wheel on a straight mesh (load_solid(curved=False)) only")
    basis, K, M, t_asm = assemble(solid3d.mesh, solid, intorder=intorder, order=order)
    fixed = None
    if bc == "clamped":
        if "hub_bore" not in solid3d.groups:
            raise ResultError(f"{solid3d.path}: no surface 'hub_bore' for the clamped variant")
        nodes = solid3d.groups["hub_bore"]
        fixed = (3 * nodes[:, None] + np.arange(3)[None, :]).ravel()
    f_hz, lam, phi, info = solve_modes(K, M, fmax_hz, solver=solver, fixed=fixed, block=block)
    if order == 1:
        phi = lift_p1_to_p2(solid3d.mesh, phi)
    t0 = time.perf_counter()
    sampler = section_sampler(solid3d.mesh, n_theta=n_theta)
    kw = {"r_range": nodal_r_range(solid3d), **(classify_kw or {})}
    m_nd, n_nc, family, purity, energy = classify_modes(sampler, phi, f_hz, m_max, **kw)
    t_cls = time.perf_counter() - t0
    labels = [(int(n), str(fam)) for n, fam in zip(n_nc, family, strict=True)]
    twin = pair_twins(f_hz, m_nd, labels)
    n_dof = int(K.shape[0])
    if not keep_matrices:
        del K, M
        K = M = None
    return {"basis": basis, "K": K, "M": M, "n_dof": n_dof, "f_hz": f_hz, "lam": lam, "phi": phi,
            "m_nd": m_nd,
            "n_nc": n_nc, "family": family, "purity": purity, "energy": energy, "twin": twin,
            "timings": {**t_asm, **info, "classification_s": t_cls}}


def case_record(c: dict, fmax_hz: float, ax: dict | None) -> dict:
    """Summarise one case (counts, purity, twin splitting) and its comparison with ``ax``."""
    f, twin, rigid = c["f_hz"], c["twin"], c["family"] == "rigid"
    below = f <= fmax_hz
    elastic = below & ~rigid
    splits = [abs(f[i] - f[j]) / f[i] for i, j in enumerate(twin) if j > i]
    rec = {"n_modes_below_fmax": int(below.sum()), "n_rigid": int(rigid.sum()),
           "timings_s": c["timings"],
           "min_purity": float(c["purity"][elastic].min()) if elastic.any() else None,
           "twin_split_max_rel": float(max(splits, default=0.0)),
           "unpaired_m_ge_1": [int(i) for i in np.flatnonzero(elastic & (c["m_nd"] >= 1)
                                                             & (twin < 0))],
           "modes_3d": [{"f_hz": float(f[i]), "m": int(c["m_nd"][i]), "n": int(c["n_nc"][i]),
                         "family": str(c["family"][i]), "purity": float(c["purity"][i]),
                         "twin": int(twin[i])} for i in range(f.size)]}
    if ax is None:
        return rec
    lab3 = [None if rigid[i] else (int(c["n_nc"][i]), str(c["family"][i])) for i in range(f.size)]
    oka = ax["family"] != "rigid"
    laba = [(int(n), str(fm)) for n, fm in zip(ax["n_nc"][oka], ax["family"][oka], strict=True)]
    table = compare_with_axisym(f, c["m_nd"], lab3, twin, ax["f_hz"][oka], ax["m_nd"][oka],
                                laba, fmax_hz)
    diffs = np.array([abs(t["rel_diff"]) for t in table])
    finite = np.isfinite(diffs)
    by_label = np.array([t["matched_by"] == "label" for t in table], dtype=bool)
    rec["max_abs_rel_diff_label_matched"] = float(diffs[by_label].max()) if by_label.any() else None
    rec["n_label_mismatch"] = int(sum(t["matched_by"] == "m_and_frequency" for t in table))
    rec["n_within_0p5_percent"] = int(np.sum(diffs[finite] <= 5e-3))
    rec.update({"axisym_wall_s": ax["wall_s"], "axisym_ndof_per_harmonic": ax["ndof"],
                "comparison": table, "n_compared": int(finite.sum()),
                "n_axisym_unmatched": int((~finite).sum()),
                "max_abs_rel_diff": float(diffs[finite].max()) if finite.any() else None,
                "worst_mode": table[int(np.nanargmax(diffs))] if finite.any() else None})
    return rec


def contact_displacement(solid3d: Solid3D, phi: np.ndarray) -> np.ndarray:
    """Return (k, 2) mass-normalised [u_2, u_3] = [u_y, u_z] at the point ``contact``.

    Direction 2 = +X2 (lateral, toward the field side), direction 3 = +X3
    (vertical, down; at θ = 0 the outward radial direction), pipeline.core.contracts.
    NaN if the mesh has no point ``contact``.
    """
    if "contact" not in solid3d.points:
        return np.full((phi.shape[1], 2), np.nan)
    P, _ = probe_matrix(solid3d.mesh, solid3d.points["contact"][:, None])
    return np.stack([P @ phi[1::3], P @ phi[2::3]], axis=-1)[0]


def main(mesh_path: str | Path, section_path: str | Path | None, out_npz: str | Path,
         out_vtu: str | Path | None = None, out_json: str | Path | None = None,
         fmax_hz: float = 6000.0, solver: str = "auto", clamped: bool = True,
         axisym_order: int = 2, curved: bool = True, block: int = 12) -> dict:
    """3D free (and hub-clamped) wheel modes, compared with the axisymmetric model.

    Writes ``out_npz`` (free wheel) and ``<stem>_clamped.npz`` beside it,
    ``out_vtu`` (ParaView, free wheel), ``out_json`` (comparison) and
    ``results/modal3d/summary.json``; nothing is written unless every case
    succeeded. Returns the comparison record.
    """
    from pipeline.core import materials
    from pipeline.core.io import provenance, write_json, write_npz, write_summary

    if not 0 < fmax_hz <= 20000:
        raise ParameterError(f"fmax_hz = {fmax_hz} Hz is outside (0, 20000] Hz")
    steel = materials.solid("wheel_steel")
    s3 = load_solid(mesh_path, curved=curved)
    if clamped and "hub_bore" not in s3.groups:
        raise ResultError(f"{mesh_path}: no surface 'hub_bore' for the clamped variant")
    inputs = [mesh_path, materials.MATERIALS] + ([section_path] if section_path else [])
    params = {"fmax_hz": fmax_hz, "solver": solver,
              "axisym_order": axisym_order, "curved": s3.curved, "block": block}
    prov = provenance(inputs, params)
    record: dict = {"mesh": str(mesh_path), "section": str(section_path) if section_path else None,
                    "fmax_hz": fmax_hz, "curved_geometry": s3.curved}
    summary: dict = {}
    files = []
    for bc in ("free", "clamped") if clamped else ("free",):
        # 3D modes are computed a little beyond fmax so that every axisymmetric
        # mode below fmax has its 3D partner even if the 3D one lies above it
        c = run_case(s3, steel, fmax_hz * (1.0 + FMAX_MARGIN), bc, solver, block=block)
        ax = axisym_reference(section_path, steel, fmax_hz, bc, axisym_order, solver) \
            if section_path else None
        rec = case_record(c, fmax_hz, ax)
        record[bc] = rec
        summary[f"n_modes_3d_below_fmax_{bc}"] = rec["n_modes_below_fmax"]
        if rec.get("max_abs_rel_diff") is not None:
            summary[f"max_abs_rel_diff_3d_axisym_{bc}"] = rec["max_abs_rel_diff"]
        arrays = {"f_hz": c["f_hz"], "m_nd": c["m_nd"], "n_nc": c["n_nc"],
                  "family": c["family"].astype("U16"), "purity": c["purity"], "twin": c["twin"],
                  "harmonic_energy": c["energy"], "phi_contact": contact_displacement(s3, c["phi"]),
                  "dof_xyz": c["basis"].doflocs[:, 0::3].T, "phi": c["phi"].astype(np.float32)}
        path = Path(out_npz)
        if bc != "free":
            path = path.with_name(path.stem + f"_{bc}.npz")
        files.append((path, arrays))
        if bc == "free":
            record["solid3d_dofs"] = summary["solid3d_dofs"] = c["n_dof"]
            summary["n_rigid_3d_free"] = rec["n_rigid"]
            for (m, n) in ((0, 0), (2, 0), (3, 0), (4, 0)):
                sel = (c["m_nd"] == m) & (c["n_nc"] == n) & (c["family"] == "axial")
                if sel.any():
                    summary[f"f_hz_{m}_{n}_3d"] = float(c["f_hz"][sel].min())
            free = c
        else:
            del c
    for path, arrays in files:
        write_npz(path, arrays, prov)
    if out_vtu:
        write_vtu(out_vtu, s3.mesh, free["phi"], free["f_hz"],
                  label_strings(free["m_nd"], free["n_nc"], free["family"]))
    if out_json:
        write_json(out_json, record, prov)
        write_summary("modal3d", summary, prov, results=Path(out_json).parent.parent)
    return record


# ---------------------------------------------------------------------------
# h-convergence of the 3D model (issue 2, item 7)
# ---------------------------------------------------------------------------

#: The modes of the study: the issue's (2,0), (3,0), (4,0), and the two lowest
#: web-bending modes (n = 1), whose error limits the 3D-axisymmetric agreement.
#: The issue's (0,0) is a wheelset mode (221 Hz, the wheels' umbrella mode against
#: the axle); on the free wheel modelled here m = 0, n = 0 axial is the rigid
#: translation, so it has no elastic counterpart to converge.
CONV_MODES = ((2, 0, "axial"), (3, 0, "axial"), (4, 0, "axial"),
              (0, 1, "axial"), (1, 1, "axial"))


def observed_order(h: np.ndarray, f: np.ndarray) -> tuple[float, float]:
    """Return (p, f∞) of f(h) = f∞ + C h^p through the three finest points (Richardson).

    h is the bulk element size of a geometrically similar mesh family (every
    size ∝ h, :func:`geometry.wheel.build_solid` with ``similar``); the sizes
    need not be in a constant ratio. Computed by :func:`pipeline.modal.axisym.richardson`
    (Roache 1998, §5.4); (NaN, NaN) if the differences do not have one sign
    (not in the asymptotic range).
    """
    from pipeline.modal import axisym as modal

    o = np.argsort(h)[::-1]  # coarse to fine
    p, finf = modal.richardson(np.asarray(f)[o], np.asarray(h)[o])
    return (p, finf) if math.isfinite(p) else (float("nan"), float("nan"))


def convergence(geometry: str | Path, sizes_m: list[float], out_json: str | Path,
                section_path: str | Path | None = None, fmax_hz: float = 2200.0,
                solver: str = "auto", work_dir: str | Path | None = None) -> dict:
    """h-refinement of the 3D free wheel for :data:`CONV_MODES`.

    For each bulk size h the wheel is meshed by the production builder with
    every size scaled by h / ``mesh.solid_size_m`` (tread, web, curvature
    sizing; the flange cap dropped), curved P2: a geometrically similar family
    whose member h = solid_size_m is the production mesh. The 3D free-wheel
    modes to ``fmax_hz`` are solved and classified; per mode the observed
    order, the Richardson value f∞, each mesh's error |f − f∞|/f∞ and the size
    at which the fitted error C h^p drops below 0.1 % are reported, and (if
    ``section_path``) f∞ against the axisymmetric model.
    """
    import tempfile

    from geometry import wheel

    from pipeline.core import materials
    from pipeline.core.io import provenance, write_json

    params = wheel.load_wheel(geometry)
    steel = materials.solid("wheel_steel")
    rows = []
    with tempfile.TemporaryDirectory(dir=work_dir) as tmp:
        for h in sizes_m:
            path = Path(tmp) / f"solid_{h:.4f}.msh"
            t0 = time.perf_counter()
            info = wheel.build_solid(params, path, h=h, similar=True)
            t_mesh = time.perf_counter() - t0
            row = {"h_m": h, "n_nodes": info["n_nodes"], "mesh_s": t_mesh,
                   "n_straightened": info["n_straightened"]}
            # P2 on the curved mesh (production) and P1 on its straight vertices
            for tag, order in (("", 2), ("p1_", 1)):
                s3 = load_solid(path, curved=order == 2)
                c = run_case(s3, steel, fmax_hz * (1.5 if order == 1 else 1.0), "free", solver,
                             m_max=8, n_theta=24, order=order)
                row[f"{tag}n_dof"] = c["n_dof"]
                row[f"{tag}timings_s"] = c["timings"]
                for (m, n, fam) in CONV_MODES:
                    sel = (c["m_nd"] == m) & (c["n_nc"] == n) & (c["family"] == fam)
                    row[f"{tag}f_hz_{m}_{n}"] = float(c["f_hz"][sel].min()) if sel.any() else None
                print(f"[modal3d converge] P{order}, h = {h:.4f} m, {c['n_dof']} DOF: " + ", ".join(
                    f"{k[len(tag) + 5:]} {v:.2f}" for k, v in row.items()
                    if k.startswith(f"{tag}f_hz") and v), flush=True)
                del c, s3
            rows.append(row)
    ax = axisym_reference(section_path, steel, fmax_hz) if section_path else None
    out: dict = {"geometry": str(geometry), "meshes": rows, "modes": {},
                 "family": "production builder, every size scaled by h / mesh.solid_size_m",
                 "production_h_m": params["mesh.solid_size_m"]}
    hh = np.array([r["h_m"] for r in rows], float)

    def study(key):
        f = np.array([np.nan if r[key] is None else r[key] for r in rows])
        ok = np.isfinite(f)
        rec: dict = {"f_hz": f.tolist()}
        if ok.sum() >= 3:
            p, finf = observed_order(hh[ok], f[ok])
            rec.update({"observed_order_h": p, "f_richardson_hz": finf,
                        "rel_error": ((f - finf) / finf).tolist(),
                        "from_above": bool(np.all(f[ok] >= finf))})
            if np.isfinite(p):
                C = (f[ok][-1] - finf) / hh[ok][-1] ** p
                rec["h_for_0p1_percent_m"] = float((1e-3 * finf / abs(C)) ** (1.0 / p))
        return rec, f, ok

    for (m, nn, fam) in CONV_MODES:
        key = f"f_hz_{m}_{nn}"
        rec, f, ok = study(key)
        rec["p1"] = study("p1_" + key)[0]
        if ax is not None:
            sel = (ax["m_nd"] == m) & (ax["n_nc"] == nn) & (ax["family"] == fam)
            if sel.any():
                fa = float(ax["f_hz"][sel].min())
                rec["f_axisym_hz"] = fa
                rec["finest_vs_axisym_rel"] = (f[-1] - fa) / fa if ok[-1] else None
                if "f_richardson_hz" in rec and np.isfinite(rec["f_richardson_hz"]):
                    rec["richardson_vs_axisym_rel"] = (rec["f_richardson_hz"] - fa) / fa
        out["modes"][key] = rec
    inputs = [geometry] + ([section_path] if section_path else [])
    write_json(out_json, out, provenance(inputs, {"sizes_m": list(sizes_m), "fmax_hz": fmax_hz}))
    return out


def cli(argv: list[str] | None = None) -> None:
    """Command line: ``python -m pipeline.modal.solid3d --mesh M --section S --npz N ...``."""
    ap = argparse.ArgumentParser(prog="python -m pipeline.modal.solid3d",
                                 description=__doc__.split("\n")[0])
    ap.add_argument("--mesh", required=True, help="3D gmsh mesh of the wheel (volume 'wheel')")
    ap.add_argument("--section", default=None,
                    help="2D section mesh for the axisymmetric comparison")
    ap.add_argument("--npz", required=True, help="output: results/modal/modes_3d.npz")
    ap.add_argument("--vtu", default=None, help="output: ParaView file of the free-wheel modes")
    ap.add_argument("--json", default=None, help="output: 3D-vs-axisymmetric comparison")
    ap.add_argument("--fmax-hz", type=float, default=6000.0, help="highest frequency (Hz)")
    ap.add_argument("--solver", default="auto", choices=["auto", "pardiso", "superlu"])
    ap.add_argument("--no-clamped", action="store_true", help="skip the hub-clamped variant")
    ap.add_argument("--straight", action="store_true", help="straight tetrahedra (MeshTet1)")
    if argv is None:
        import sys

        argv = sys.argv[1:]
    if argv and argv[0] == "converge":
        cp = argparse.ArgumentParser(prog="python -m pipeline.modal.solid3d converge",
                                     description="h-convergence of the 3D free wheel")
        cp.add_argument("--geometry", required=True, help="geometry/wheel.toml")
        cp.add_argument("--sizes", type=float, nargs="+", required=True,
                        help="bulk element sizes h (m), coarse to fine")
        cp.add_argument("--section", default=None, help="section mesh (axisymmetric check)")
        cp.add_argument("--out", required=True, help="output JSON")
        cp.add_argument("--fmax-hz", type=float, default=2200.0)
        c = cp.parse_args(argv[1:])
        if any(not 0.005 <= h <= 0.2 for h in c.sizes):
            raise ParameterError(f"--sizes {c.sizes}: each h must lie in [0.005, 0.2] m")
        convergence(c.geometry, c.sizes, c.out, c.section, c.fmax_hz)
        return
    a = ap.parse_args(argv)
    main(a.mesh, a.section, a.npz, a.vtu, a.json, fmax_hz=a.fmax_hz, solver=a.solver,
         clamped=not a.no_clamped, curved=not a.straight)


if __name__ == "__main__":
    import sys

    sys.exit(__import__("pipeline.core.cli", fromlist=["run"]).run(cli))
