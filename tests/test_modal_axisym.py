"""Axisymmetric Fourier-harmonic modal model: physics checks (pipeline.modal.axisym_*, forms).

Closed forms used (each with its tolerance and why):

* thin free circular plate, Kirchhoff theory: the frequency equation of
  Leissa, Vibration of Plates (NASA SP-160, 1969), eq 2.15 / Table 2.4, solved
  here for ν = 0.3. h/a = 0.01, so shear and rotary inertia lower the 3D
  frequencies by about (kh)²/10 < 0.3 % (Mindlin); tolerance 0.5 %.
* thin free ring, in-plane inextensional bending (Love; Soedel, Vibrations of
  Shells and Plates, 3rd ed., §5.4): ω² = E I m²(m²−1)² / (ρ A R⁴ (m²+1)),
  I = b t³/12 about the axial axis; t/R = 0.02, thickness corrections ~ (m t/R)²/12
  < 0.1 %; tolerance 0.5 %.
* free-free solid shaft, torsion (exact in 3D elasticity: u_θ = r cos(nπy/L)):
  f_n = n/(2L) √(G/ρ); tolerance 1e-4 (P2 discretisation of a cosine).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import brentq
from scipy.special import iv, ivp, jv, jvp
from skfem import Basis, ElementTriP2, ElementVector, MeshTri, asm

from pipeline.__main__ import main as pipeline_main
from pipeline.core import forms
from pipeline.modal import axisym_model as am
from pipeline.modal import axisym_solve as asv
from pipeline.modal import damping
from pipeline.modal import run as modal_run
from pipeline.modal.classify import F_RIGID_HZ, classify
from pipeline.modal.richardson import richardson

E, NU, RHO = 200e9, 0.3, 7850.0  # paper Table 2
ROOT = Path(__file__).resolve().parent.parent
G = E / (2 * (1 + NU))


def _rect_section(r0, r1, y0, y1, nr, ny) -> am.Section:
    mesh = MeshTri.init_tensor(np.linspace(r0, r1, nr + 1), np.linspace(y0, y1, ny + 1))
    return am.Section(mesh, {"wheel": np.arange(mesh.t.shape[1])}, {}, {})


def _model(sec, order=2):
    return am.build_model(sec, E, NU, RHO, order)


def _leissa_free_plate(m: int, nu: float = NU, n_roots: int = 2) -> list[float]:
    """Roots λ of Leissa eq 2.15 (free edge); λ² = ω a² √(ρh/D)."""

    def F(x):
        a = x**2 * jv(m, x) + (1 - nu) * (x * jvp(m, x) - m**2 * jv(m, x))
        b = x**3 * ivp(m, x) - (1 - nu) * m**2 * (x * ivp(m, x) - iv(m, x))
        c = x**3 * jvp(m, x) + (1 - nu) * m**2 * (x * jvp(m, x) - jv(m, x))
        d = x**2 * iv(m, x) - (1 - nu) * (x * ivp(m, x) - m**2 * iv(m, x))
        return (a * b - c * d) / iv(m, x) ** 2

    xs = np.linspace(0.5, 12.0, 3000)
    v = F(xs)
    roots = [brentq(F, xs[i], xs[i + 1]) for i in range(xs.size - 1)
             if np.sign(v[i]) != np.sign(v[i + 1])]
    return roots[:n_roots]


@pytest.fixture(scope="module")
def plate():
    a, h = 0.5, 0.005
    return a, h, _model(_rect_section(0.0, a, -h / 2, h / 2, 80, 2))


def test_leissa_values_reproduced_by_the_closed_form():
    # guard the closed form itself: Leissa Table 2.4 (ν = 0.33): (2,0) 5.253, (0,1) 9.084
    assert _leissa_free_plate(2, nu=0.33)[0] ** 2 == pytest.approx(5.253, rel=2e-3)
    assert _leissa_free_plate(0, nu=0.33)[0] ** 2 == pytest.approx(9.084, rel=2e-3)


@pytest.mark.parametrize("m, n", [(0, 1), (1, 1), (2, 0), (3, 0)])
def test_thin_free_plate_against_leissa(plate, m, n):
    a, h, model = plate
    D = E * h**3 / (12 * (1 - NU**2))
    f, phi = asv.solve_harmonic(model, m, 400.0)
    elastic = f > F_RIGID_HZ
    lam2 = 2 * np.pi * f[elastic] * a**2 * math.sqrt(RHO * h / D)
    k = n if m >= 2 else n - 1  # index among the elastic transverse modes of harmonic m
    exact = _leissa_free_plate(m)[k] ** 2
    assert lam2[k] == pytest.approx(exact, rel=5e-3)
    # and the classifier names it
    r, y, wq, _ = asv.sample_fields(model)
    j = np.flatnonzero(elastic)[k]
    U, V, W = asv.quad_fields(model, phi[:, j])
    assert classify(r, y, U, V, W, m, weight=wq, f_hz=f[j]) == (m, n, "axial")


def test_mass_normalised_3d_and_rayleigh_quotient(plate):
    _, _, model = plate
    for m in (0, 2):
        K, M = am.harmonic_matrices(model, m)
        f, phi = asv.solve_harmonic(model, m, 400.0)
        G_ = phi.T @ M @ phi
        assert np.allclose(G_, np.eye(f.size), atol=1e-8)
        R = phi.T @ K @ phi
        w2 = (2 * np.pi * f) ** 2
        scale = w2.max()
        assert np.allclose(R, np.diag(np.diag(R)), atol=1e-8 * scale)  # K-orthogonal
        # rigid modes: λ ~ 1e-4 (rad/s)^2 of round-off either way, hence the absolute term
        assert np.allclose(np.diag(R), w2, rtol=1e-8, atol=1e-9 * scale)


def test_m0_rigid_translation_amplitude_is_one_over_sqrt_mass(plate):
    """c_0 = 2π: the axial rigid mode has W = 1/√(3D mass), the mass by Pappus."""
    a, h, model = plate
    mass = RHO * math.pi * a**2 * h
    f, phi = asv.solve_harmonic(model, 0, 10.0)
    W = phi[model.comp[2]]
    # the two rigid modes (translation, rotation about the axle) may mix: the sum
    # of squares of the W amplitude at a point is the translation's 1/m
    assert f.size == 2
    assert np.sum(W[0] ** 2) == pytest.approx(1.0 / mass, rel=1e-6)


def test_split_form_equals_direct_form():
    model = _model(_rect_section(0.2, 0.4, 0.0, 0.05, 3, 2))
    basis = Basis(model.section.mesh, ElementVector(ElementTriP2(), 3), intorder=5)
    for m in (0, 1, 3):
        K_direct = asm(forms.axisym_stiffness(E * NU / ((1 + NU) * (1 - 2 * NU)), G, m), basis)
        K_split, _ = am.harmonic_matrices(model, m)
        assert abs(K_direct - K_split).max() < 1e-9 * abs(K_direct).max()


@pytest.mark.parametrize("m", [2, 3])
def test_thin_ring_inplane_bending(m):
    R, t, b = 0.5, 0.01, 0.03  # radial thickness t, axial width b (b > t: in-plane lowest)
    model = _model(_rect_section(R - t / 2, R + t / 2, -b / 2, b / 2, 2, 4))
    f, phi = asv.solve_harmonic(model, m, 200.0)
    I, A = b * t**3 / 12, b * t
    omega2 = E * I * m**2 * (m**2 - 1) ** 2 / (RHO * A * R**4 * (m**2 + 1))
    exact = math.sqrt(omega2) / (2 * math.pi)
    r, y, wq, _ = asv.sample_fields(model)
    U, V, W = asv.quad_fields(model, phi[:, 0])
    assert classify(r, y, U, V, W, m, weight=wq, f_hz=f[0])[2] == "radial"
    assert f[0] == pytest.approx(exact, rel=5e-3)


@pytest.fixture(scope="module")
def shaft():
    R, L = 0.08, 0.6
    return R, L, _model(_rect_section(0.0, R, 0.0, L, 2, 40))


def test_shaft_torsion_exact(shaft):
    R, L, model = shaft
    f, phi = asv.solve_harmonic(model, 0, 6000.0)
    r, y, wq, _ = asv.sample_fields(model)
    tors = []
    for j in np.flatnonzero(f > F_RIGID_HZ):
        U, V, W = asv.quad_fields(model, phi[:, j])
        if classify(r, y, U, V, W, 0, weight=wq, f_hz=f[j])[2] == "circumferential":
            tors.append(f[j])
    exact = [n / (2 * L) * math.sqrt(G / RHO) for n in (1, 2)]
    assert tors[:2] == pytest.approx(exact, rel=1e-4)


def test_axis_conditions_are_imposed_and_active(shaft):
    _, _, model = shaft
    on = np.flatnonzero(np.abs(model.sbasis.doflocs[0]) < am.AXIS_TOL_M)
    U, V, W = (c[on] for c in model.comp)
    assert on.size > 0
    for m in range(4):
        f, phi = asv.solve_harmonic(model, m, 30000.0, axis=True)
        if m == 0:
            assert np.abs(phi[U]).max() == 0 and np.abs(phi[V]).max() == 0
        elif m == 1:
            assert np.abs(phi[U] + phi[V]).max() == 0 and np.abs(phi[W]).max() == 0
        else:
            assert max(np.abs(phi[c]).max() for c in (U, V, W)) == 0
        if m >= 2:  # without them the axis DOFs move: the constraint is active ...
            g, psi = asv.solve_harmonic(model, m, 30000.0, axis=False)
            k = min(f.size, g.size, 4)
            viol = np.abs(psi[U, 0]).max() / np.abs(psi[:, 0]).max()
            assert viol > 1e-3
            # ... and relaxing it lowers every eigenvalue (Rayleigh-Ritz on a larger space)
            assert np.all(g[:k] <= f[:k] * (1 + 1e-12))
            assert np.all(g[:k] < f[:k])


def test_classifier_on_synthetic_profiles():
    r = np.linspace(0.1, 0.46, 200)
    y = np.zeros_like(r)
    z = np.zeros_like(r)
    one_circle = np.cos(np.pi * (r - 0.1) / 0.36)  # one sign change
    assert classify(r, y, 0.1 * one_circle, z, one_circle, 3) == (3, 1, "axial")
    assert classify(r, y, z, z, r**2, 2) == (2, 0, "axial")
    assert classify(r, y, r, 0.2 * r, z, 2) == (2, 0, "radial")
    assert classify(r, y, z, r, 0.1 * r, 0)[2] == "circumferential"
    axle = r < 0.3
    assert classify(r, y, z, z, np.where(axle, 1.0, 0.01), 1, axle=axle) == (1, -1, "axle")
    assert classify(r, y, z, z, r, 0, f_hz=1e-3) == (0, -1, "rigid")
    # hysteresis: noise around zero at a node is not counted as extra circles
    noisy = one_circle + 0.02 * np.sin(300 * r)
    assert classify(r, y, z, z, noisy, 3)[1] == 1


def test_damping_eq1():
    assert damping.damping_ratio(0, "axial") == 1e-3
    assert damping.damping_ratio(1, "axial") == 1e-2
    assert damping.damping_ratio(2, "axial") == 1e-4
    assert damping.damping_ratio(5, "radial") == 1e-4
    assert damping.damping_ratio(-1, "axle") == 1e-2
    assert damping.damping_ratio(-1, "rigid") == 0.0


def test_p2_converges_from_above_at_order_about_four():
    """Smooth problem (thick free annular plate, m = 2): λ error O(h^{2p}) = O(h⁴) for P2.

    Square cells 40/k mm, uniform refinement k = 2, 4, 8; the observed order is
    still pre-asymptotic there (below 4, and lower still on coarser cells) and
    rises toward 4, hence the bracket 3-5.
    """
    fs = []
    for k in (2, 4, 8):
        model = _model(_rect_section(0.1, 0.5, -0.02, 0.02, 10 * k, k))
        f, _ = asv.solve_harmonic(model, 2, 400.0)
        fs.append(f[0])
    assert fs[0] > fs[1] > fs[2]  # from above (conforming Rayleigh-Ritz)
    order, finf = richardson(fs, [0.5, 0.25, 0.125])
    assert 3.0 < order < 5.0
    assert finf < fs[2] and (fs[2] - finf) / finf < 1e-4


def test_richardson_recovers_a_known_series():
    h = np.array([0.4, 0.2, 0.1])
    order, finf = richardson(10.0 + 3.0 * h**2.5, h)
    assert order == pytest.approx(2.5, rel=1e-6) and finf == pytest.approx(10.0, rel=1e-9)
    h = np.array([0.3, 0.2, 0.12])  # non-constant ratio
    order, finf = richardson(5.0 + 2.0 * h**4, h)
    assert order == pytest.approx(4.0, rel=1e-6) and finf == pytest.approx(5.0, rel=1e-9)


@pytest.mark.parametrize("order", [1, 2, 3])
def test_vectorised_assembly_equals_the_forms(order):
    """axisym_model._assemble_vectorised reproduces scikit-fem's asm of pipeline.core.forms."""
    sec = _rect_section(0.0, 0.3, 0.0, 0.1, 3, 2)  # touches the axis: 1/r terms at r -> 0
    fast = am.build_model(sec, E, NU, RHO, order, fast=True)
    ref = am.build_model(sec, E, NU, RHO, order, fast=False)
    for name in ("A", "S", "C", "M0"):
        X, Y = getattr(fast, name), getattr(ref, name)
        assert abs(X - Y).max() <= 1e-12 * abs(Y).max(), name
    phi = np.random.default_rng(0).standard_normal(fast.ndof)
    U, V, W = asv.quad_fields(fast, phi)
    u = np.asarray(fast.basis.interpolate(phi))
    assert np.allclose(U, u[0].ravel()) and np.allclose(W, u[2].ravel())


# ---------------------------------------------------------------------------
# the stage end to end, on coarse meshes of the real geometry
# ---------------------------------------------------------------------------

@pytest.fixture(scope="module")
def coarse_run(tmp_path_factory):
    wheel = pytest.importorskip("geometry.wheel")
    wheel_mesh = pytest.importorskip("geometry.wheel_mesh")
    tmp = tmp_path_factory.mktemp("modal")
    params = wheel.load_wheel(ROOT / "geometry" / "wheel.toml")
    ws, w = tmp / "wheelset_section.msh", tmp / "wheel_section.msh"
    wheel_mesh.build_section(params, ws, h=0.05, wheelset=True)
    wheel_mesh.build_section(params, w, h=0.05)
    summary = modal_run.solve_all(ws, w, tmp / "modal", geometry=ROOT / "geometry" / "wheel.toml",
                         f_max_hz=1200.0)
    return tmp, summary


def test_the_squeal_cutoff_only_drops_low_axle_bending_modes_of_the_wheelset(coarse_run):
    """On a modal run of the real wheelset (coarse mesh): below the squeal stage's f_min
    lie only m = 1 / axle modes coupled to the contact, and (0,0) lies above f_min.

    Fails if the modal model or params/curving.toml's f_min change so that the cut-off
    would remove a wheel-web mode. (A coarse mesh stiffens the modes: it moves (0,0)
    away from f_min, but could lift an axle mode above it, which this test would not
    see at this mesh.)
    """
    from pipeline.core.io import read_npz
    from pipeline.squeal import inputs as sq_inputs

    tmp, _ = coarse_run
    md, _ = read_npz(tmp / "modal" / "modes.npz")
    f_min = sq_inputs.load_params()["simulation.f_min_hz"]
    f, fam, m = md["f_hz"], md["family"].astype(str), md["m_nd"]
    coupled = np.abs(md["phi_contact"]).max(axis=1) > 1e-9 * np.abs(md["phi_contact"]).max()
    low = coupled & (fam != "rigid") & (f > 1.0) & (f < f_min)
    assert np.any(low)  # the axle-bending modes the cut-off exists for are there
    assert np.all((m[low] == 1) | (fam[low] == "axle"))
    f00 = f[(fam == "axial") & (m == 0) & (md["n_nc"] == 0)]
    assert f00.size and f00.min() > f_min


def test_stage_outputs_follow_the_contract(coarse_run):
    from pipeline.core.contracts import check_modes
    from pipeline.core.io import read_json, read_npz

    tmp, summary = coarse_run
    for name in ("modes.npz", "modes_free_wheel.npz", "modes_clamped.npz"):
        arrays, prov = read_npz(tmp / "modal" / name)
        check_modes(arrays, name)
        assert prov["params"]["f_max_hz"] == 1200.0
    a, _ = read_npz(tmp / "modal" / "modes.npz")
    assert set(a["surf_face"]) >= {"tread", "flange", "rim_face_field", "web_face_field"}
    assert "hub_bore" not in set(a["surf_face"])  # wheel-axle interface: not radiating
    assert np.all(np.abs(np.linalg.norm(a["surf_normal"], axis=1) - 1) < 1e-9)
    assert (tmp / "modal" / "modes_section.vtu").stat().st_size > 0
    s = read_json(tmp / "modal" / "summary.json")
    for key in ("f_hz_2_0", "f_hz_3_0", "n_modes_below_6khz", "n_modes_below_6khz_with_twins",
                "calib_web_thickness_hub_m", "calib_rim_depth_m"):
        assert key in s
    # (2,0) and (3,0) of the wheelset: wheel-1 mode and its wheel-2 twin
    i = np.flatnonzero((a["m_nd"] == 2) & (a["n_nc"] == 0) & (a["family"] == "axial"))
    assert i.size == 2 and a["twin"][i[0]] == i[1]
    assert abs(a["f_hz"][i[0]] - a["f_hz"][i[1]]) < 1e-3 * a["f_hz"][i[0]]
    # the twin pair shares wheel 1's contact: Σ φ² over the pair is a property of the pair
    assert np.sum(a["phi_contact"][i, 0] ** 2) > 0


def test_rigid_axial_mode_sees_the_whole_wheelset_mass(coarse_run):
    """φᵀMφ = 1 as a 3D field: Σ over the m = 0 rigid modes of W(contact)² = 1/mass (kg⁻¹)."""
    from pipeline.core import materials
    from pipeline.core.io import read_npz

    tmp, _ = coarse_run
    a, _ = read_npz(tmp / "modal" / "modes.npz")
    sec = am.load_section(tmp / "wheelset_section.msh")
    model = am.build_model(sec, E, NU, RHO, 2)
    _, _, wq, _ = asv.sample_fields(model)
    mass = materials.solid("wheel_steel").rho * 2 * np.pi * wq.sum()  # Pappus, kg
    rigid0 = (a["family"] == "rigid") & (a["m_nd"] == 0)
    assert rigid0.sum() == 2
    assert np.sum(a["phi_contact"][rigid0, 0] ** 2) == pytest.approx(1.0 / mass, rel=1e-6)


def test_two_workers_give_the_serial_modes(coarse_run):
    """The harmonics are independent: solving two at a time in worker processes gives
    the serial spectrum (same labels; frequencies to the Lanczos tolerance) and stops
    at the same first empty harmonic."""
    tmp, _ = coarse_run
    model = am.build_model(am.load_section(tmp / "wheelset_section.msh"), E, NU, RHO, 2)
    a = asv.solve_variant(model, "free", 1200.0, workers=1)
    b = asv.solve_variant(model, "free", 1200.0, workers=2)
    assert a.m_max == b.m_max and a.f_hz.size == b.f_hz.size > 10
    assert list(a.m_nd) == list(b.m_nd) and list(a.family) == list(b.family)
    np.testing.assert_allclose(b.f_hz, a.f_hz, rtol=1e-9, atol=1e-6)


def test_missing_mesh_is_a_one_line_error_and_writes_nothing(tmp_path):
    out = tmp_path / "modal"
    code = pipeline_main(["modal", "run", "--wheelset", str(tmp_path / "nope.msh"),
                          "--wheel", str(tmp_path / "nope.msh"), "--out", str(out)])
    assert code == 2
    assert not out.exists()


def test_vtu_reads_back_with_one_field_per_mode(coarse_run):
    import meshio

    from pipeline.core.io import read_npz

    tmp, _ = coarse_run
    a, _ = read_npz(tmp / "modal" / "modes.npz")
    mesh = meshio.read(tmp / "modal" / "modes_section.vtu")
    assert len(mesh.point_data) == a["f_hz"].size
    assert "triangle6" in mesh.cells_dict
    name = sorted(mesh.point_data)[10]
    assert mesh.point_data[name].shape == (mesh.points.shape[0], 3)
    assert f"m{a['m_nd'][10]}_" in name and f"{a['f_hz'][10]:.1f}Hz" in name


def test_figure_actions_draw_from_the_mode_file(coarse_run):
    """Figs 9 and 10 are their own actions: each reads modes.npz and writes one PNG."""
    tmp, _ = coarse_run
    for action, name in (("fig09", "fig09_axial_modes.png"), ("fig10", "fig10_mobility.png")):
        out = tmp / "figures" / name
        assert pipeline_main(["modal", action, "--modes", str(tmp / "modal" / "modes.npz"),
                              "--out", str(out)]) == 0
        assert out.stat().st_size > 10_000
