"""Tests of the 3D P2 modal model (pipeline.modal.solid_model, solid3d) and the eigensolvers.

Closed forms used (free circular cylinder of radius a, length L, axis X2):

* torsion, exact in 3D elasticity for a circular section (u_θ ∝ r sin(kπy/L)
  satisfies Navier's equations and leaves every surface traction-free):
  f_k = (k / 2L) √(G/ρ)  (Graff, Wave Motion in Elastic Solids, §2.2 / §8.1);
* longitudinal, Love's rod with lateral inertia (Graff §2.9; Rayleigh,
  Theory of Sound §157): f_k = (k / 2L) √(E/ρ) / √(1 + ν² κ² a²/2), κ = kπ/L;
  for κa ≈ 0.3 the neglected terms are O((κa)⁴ν²) ≈ 1e-4.

The meshes are coarse (a few thousand P2 tetrahedra): every tolerance below
is about three times the discretisation error at that size.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from pipeline.__main__ import main as pipeline_main
from pipeline.core import linalg, materials
from pipeline.core.errors import ParameterError, ResultError
from pipeline.modal import harmonics as hm
from pipeline.modal import solid3d as m3
from pipeline.modal import solid3d_run as sr
from pipeline.modal import solid_model as sm

A_M, L_M = 0.05, 0.5  # cylinder radius and length (m)


def _gmsh():
    gmsh = pytest.importorskip("gmsh")
    if not gmsh.isInitialized():
        gmsh.initialize()
    gmsh.option.setNumber("General.Terminal", 0)
    gmsh.option.setNumber("General.NumThreads", 1)
    return gmsh


def cylinder_mesh(path, a=A_M, length=L_M, h=0.022):
    """Free circular cylinder, axis X2 from y = −L/2 to L/2, 10-node tetrahedra."""
    gmsh = _gmsh()
    gmsh.model.add("cyl")
    v = gmsh.model.occ.addCylinder(0, -length / 2, 0, 0, length, 0, a)
    gmsh.model.occ.synchronize()
    gmsh.model.addPhysicalGroup(3, [v], name="wheel")
    gmsh.option.setNumber("Mesh.MeshSizeMax", h)
    gmsh.option.setNumber("Mesh.MeshSizeMin", h / 2)
    gmsh.model.mesh.generate(3)
    gmsh.model.mesh.setOrder(2)
    gmsh.write(str(path))
    gmsh.finalize()
    return path


def disc_meshes(tmp, h3, h2=0.01, ri=0.1, ro=0.4, t=0.05):
    """Annular disc r ∈ [ri, ro], y ∈ [−t/2, t/2]: 3D (size h3) and its section (size h2)."""
    gmsh = _gmsh()
    gmsh.model.add("disc3d")
    a = gmsh.model.occ.addCylinder(0, -t / 2, 0, 0, t, 0, ro)
    b = gmsh.model.occ.addCylinder(0, -t / 2, 0, 0, t, 0, ri)
    out, _ = gmsh.model.occ.cut([(3, a)], [(3, b)])
    gmsh.model.occ.synchronize()
    gmsh.model.addPhysicalGroup(3, [out[0][1]], name="wheel")
    bore = [e[1] for e in gmsh.model.getBoundary(out, oriented=False)
            if abs(gmsh.model.occ.getMass(2, e[1]) - 2 * math.pi * ri * t) < 1e-9]
    gmsh.model.addPhysicalGroup(2, bore, name="hub_bore")
    gmsh.option.setNumber("Mesh.MeshSizeMax", h3)
    gmsh.option.setNumber("Mesh.MeshSizeMin", h3 / 2)
    gmsh.model.mesh.generate(3)
    gmsh.model.mesh.setOrder(2)
    p3 = tmp / f"disc3d_{h3}.msh"
    gmsh.write(str(p3))
    gmsh.finalize()
    gmsh = _gmsh()
    gmsh.model.add("disc2d")
    s = gmsh.model.occ.addRectangle(ri, -t / 2, 0, ro - ri, t)
    gmsh.model.occ.synchronize()
    gmsh.model.addPhysicalGroup(2, [s], name="wheel")
    for e in gmsh.model.getBoundary([(2, s)]):
        c = gmsh.model.occ.getCenterOfMass(1, abs(e[1]))
        if abs(c[0] - ri) < 1e-9:
            gmsh.model.addPhysicalGroup(1, [abs(e[1])], name="hub_bore")
    gmsh.option.setNumber("Mesh.MeshSizeMax", h2)
    gmsh.model.mesh.generate(2)
    p2 = tmp / "disc2d.msh"
    gmsh.write(str(p2))
    gmsh.finalize()
    return p3, p2


@pytest.fixture(scope="module")
def steel():
    return materials.solid("wheel_steel")


@pytest.fixture(scope="module")
def cyl(tmp_path_factory, steel):
    """The free cylinder: mesh, matrices and every mode below 6.5 kHz."""
    path = cylinder_mesh(tmp_path_factory.mktemp("cyl") / "cyl.msh")
    s3 = sm.load_solid(path)
    basis, K, M, _ = sm.assemble(s3.mesh, steel)
    f, lam, phi, info = sm.solve_modes(K, M, 6500.0)
    return {"s3": s3, "K": K, "M": M, "f": f, "lam": lam, "phi": phi, "info": info}


def test_modes_are_mass_normalised_and_lambda_is_rayleigh_quotient(cyl):
    phi, K, M, lam = cyl["phi"], cyl["K"], cyl["M"], cyl["lam"]
    assert np.allclose(phi.T @ (M @ phi), np.eye(phi.shape[1]), atol=1e-9)
    ktk = phi.T @ (K @ phi)
    scale = lam.max()
    assert np.allclose(np.diag(ktk), lam, rtol=0, atol=1e-9 * scale)
    assert np.abs(ktk - np.diag(np.diag(ktk))).max() < 1e-8 * scale
    # and they are eigenpairs, to the accuracy the shift-invert solver controls:
    # ‖S φ − ν φ‖_M ≤ 1e-10 ν with S = (K − σM)⁻¹ M, ν = 1/(λ − σ) (pipeline.core.linalg)
    sigma = -(2 * math.pi * 100.0) ** 2
    solve = linalg.factorize((K - sigma * M).tocsr(), "superlu")
    nu = 1.0 / (lam - sigma)
    e = solve(M @ phi) - phi * nu
    res = np.sqrt(np.einsum("ij,ij->j", e, M @ e)) / nu
    assert res.max() < 1e-9


def test_free_solid_has_exactly_six_rigid_body_modes(cyl):
    """Rigid: |f| < 1e-3 f₁ (f₁ the first elastic mode); exactly six, and the 7th is f₁."""
    f = cyl["f"]
    f1 = f[6]
    rigid = np.abs(f) < 1e-3 * f1
    assert rigid.sum() == 6
    assert rigid[:6].all() and f1 > 100.0


def test_torsion_and_longitudinal_modes_match_closed_forms(cyl, steel):
    f = cyl["f"]
    G, E, rho, nu = steel.mu, steel.E, steel.rho, steel.nu
    for k in (1, 2):
        f_t = k / (2 * L_M) * math.sqrt(G / rho)
        # the nearest computed mode is the torsional one (exact closed form)
        assert np.min(np.abs(f - f_t)) / f_t < 5e-4, (k, f_t)
    kappa = math.pi / L_M
    f_l = 1 / (2 * L_M) * math.sqrt(E / rho) / math.sqrt(1 + nu**2 * kappa**2 * A_M**2 / 2)
    assert np.min(np.abs(f - f_l)) / f_l < 1e-3


def test_classification_labels_torsion_and_bending(cyl, steel):
    s3, phi, f = cyl["s3"], cyl["phi"], cyl["f"]
    sampler = hm.section_sampler(s3.mesh, n_theta=24)
    m_nd, n_nc, family, purity, _ = hm.classify_modes(sampler, phi, f, m_max=8)
    f_t = 1 / (2 * L_M) * math.sqrt(steel.mu / steel.rho)
    i = int(np.argmin(np.abs(f - f_t)))
    assert (m_nd[i], family[i]) == (0, "circumferential") and purity[i] > 0.99
    assert (family[:6] == "rigid").all()
    # bending modes of the rod are m = 1 (one nodal diameter), in degenerate twins
    bend = (m_nd == 1) & (family != "rigid") & (f <= 6500.0)  # the last one above is alone
    assert bend.sum() >= 2 and bend.sum() % 2 == 0


def test_pardiso_and_superlu_give_the_same_eigenvalues(cyl):
    pytest.importorskip("pypardiso")
    K, M = cyl["K"], cyl["M"]
    sigma = -(2 * math.pi * 100.0) ** 2
    lam_max = (2 * math.pi * 4000.0) ** 2
    out = {}
    for s in ("pardiso", "superlu"):
        solve = linalg.factorize((K - sigma * M).tocsr(), s, spd=True)
        out[s], _ = linalg.eigh_below(K, M, lam_max, sigma, solve=solve)
    a, b = out["pardiso"], out["superlu"]
    assert a.size == b.size
    el = a > 1.0
    assert np.allclose(a[el], b[el], rtol=1e-10)  # solve round-off
    assert np.abs(a[~el]).max() < 1e-6 * a[el].min() and np.abs(b[~el]).max() < 1e-6 * a[el].min()


def test_block_krylov_agrees_with_arpack(cyl):
    K, M, lam = cyl["K"], cyl["M"], cyl["lam"]
    sigma = -(2 * math.pi * 100.0) ** 2
    lam_a, _ = linalg.eigh_shift_invert(K, M, lam.size, sigma, solver="superlu")
    el = lam > 1.0
    assert np.allclose(lam_a[el], lam[el], rtol=1e-9)


def test_block_assembly_equals_the_forms(cyl, steel):
    mesh = cyl["s3"].mesh
    _, K1, M1, _ = sm.assemble(mesh, steel, method="forms")
    _, K2, M2, _ = sm.assemble(mesh, steel, method="blocks")
    assert abs(K1 - K2).max() <= 1e-12 * abs(K1).max()
    assert abs(M1 - M2).max() <= 1e-12 * abs(M1).max()
    # total mass: uᵀ M u for a unit rigid translation = ρ V (V of the curved P2 mesh)
    u = np.zeros(K1.shape[0])
    u[1::3] = 1.0
    assert u @ (M2 @ u) == pytest.approx(steel.rho * math.pi * A_M**2 * L_M, rel=1e-4)
    assert np.abs(K2 @ u).max() < 1e-6 * abs(K2).max()


def test_3d_and_axisymmetric_agree_and_converge_on_a_disc(tmp_path, steel):
    """Free annular disc to 2 kHz: every axisymmetric mode has a 3D partner with the
    same (m, n, family); the disagreement shrinks when the 3D mesh is refined.

    Tolerance: the section model (P2, h = 10 mm on a 50 mm thick disc) is
    converged to ~0.01 %; the 3D model with 1-2 P2 tetrahedra through the
    thickness is stiff in bending (h = 70 mm and 40 mm); we require < 3 % and
    < 1.5 % at worst, a decrease by at least 1/3, and that 3D is never below the section model
    (both are conforming Ritz approximations of the same solid; the section
    model is the converged one, so the 3D error is from above).
    """
    fmax = 2000.0
    p3c, p2 = disc_meshes(tmp_path, 0.07)
    p3f, _ = disc_meshes(tmp_path, 0.04)
    ax = m3.axisym_reference(p2, steel, fmax)
    worst = []
    for p3 in (p3c, p3f):
        c = m3.run_case(sm.load_solid(p3), steel, fmax * 1.05, m_max=8, n_theta=24)
        rec = m3.case_record(c, fmax, ax)
        assert rec["n_axisym_unmatched"] == 0 and rec["n_compared"] >= 5
        assert rec["n_rigid"] == 6 and rec["min_purity"] > 0.95
        assert rec["unpaired_m_ge_1"] == []
        assert all(d["rel_diff"] > -1e-4 for d in rec["comparison"])  # 3D is stiffer (from above)
        worst.append(rec["max_abs_rel_diff"])
    assert worst[0] < 0.03 and worst[1] < 0.015
    assert worst[1] < (2 / 3) * worst[0]


def test_bad_inputs_give_one_line_errors_and_write_nothing(tmp_path, cyl):
    out = tmp_path / "results" / "modal"
    with pytest.raises(ResultError, match="missing"):
        sr.solve_and_compare(tmp_path / "nope.msh", None, out / "modes_3d.npz")
    with pytest.raises(ParameterError, match="fmax_hz"):
        sr.solve_and_compare(cyl["s3"].path, None, out / "modes_3d.npz", fmax_hz=-5.0)
    with pytest.raises(ResultError, match="hub_bore"):
        sr.solve_and_compare(cyl["s3"].path, None, out / "modes_3d.npz", clamped=True)
    assert not out.exists()
    assert pipeline_main(["modal", "solid3d", "--mesh", str(tmp_path / "nope.msh"),
                          "--out", str(out / "x.npz")]) == 2


def test_vtu_round_trip_and_npz_contract(tmp_path, cyl):
    """The ParaView file reads back (meshio): tetra10 cells, one vector field per mode."""
    import meshio

    s3, phi, f = cyl["s3"], cyl["phi"][:, :8], cyl["f"][:8]
    labels = [f"m{i}" for i in range(8)]
    path = sr.write_vtu(tmp_path / "modes.vtu", s3.mesh, phi, f, labels)
    back = meshio.read(path)
    assert back.cells_dict["tetra10"].shape[1] == 10
    assert len(back.point_data) == 8
    key = sorted(back.point_data)[7]
    u = back.point_data[key]
    assert u.shape == (phi.shape[0] // 3, 3)
    assert np.allclose(u, phi[:, 7].reshape(-1, 3), rtol=1e-6, atol=1e-6 * np.abs(phi[:, 7]).max())
    # the point set is the P2 node set (vertices + mid-edge nodes): volume of the mesh
    assert back.points.shape[0] == phi.shape[0] // 3


def test_p1_modes_lift_exactly_to_p2_and_sit_above_them(cyl, steel):
    """p-refinement on one straight mesh: a P1 field is exactly a P2 field, so the
    lifted P1 modes keep φᵀMφ = 1 and φᵀKφ = λ_P1 in the P2 matrices (to round-off);
    and P1 ⊂ P2 makes every P1 frequency an upper bound of the P2 one (min-max)."""
    s1 = sm.load_solid(cyl["s3"].path, curved=False)
    c1 = m3.run_case(s1, steel, 6000.0, "free", m_max=4, n_theta=12, order=1,
                     keep_matrices=True)
    _, K2, M2, _ = sm.assemble(s1.mesh, steel)
    phi = c1["phi"]
    np.testing.assert_allclose(np.einsum("ij,ij->j", phi, M2 @ phi), 1.0, atol=1e-9)
    np.testing.assert_allclose(np.einsum("ij,ij->j", phi, K2 @ phi), c1["lam"],
                               rtol=1e-9, atol=1e-6 * c1["lam"].max())
    f2, *_ = sm.solve_modes(K2, M2, 6000.0)
    n = np.count_nonzero(c1["f_hz"] > 1.0)
    assert n >= 4
    assert np.all(np.sort(c1["f_hz"])[6:6 + n] > f2[6:6 + n] * (1 + 1e-6))
    with pytest.raises(ParameterError, match="P1"):
        m3.run_case(cyl["s3"], steel, 3000.0, "free", order=1)
