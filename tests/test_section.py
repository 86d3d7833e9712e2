"""Section properties by FE (pipeline.track.section) against closed forms and the 60E1 standard."""

import numpy as np
import pytest
from skfem import MeshTri

from geometry import rail
from pipeline.core.errors import ParameterError
from pipeline.track import section


def test_rectangle_closed_forms():
    b, h = 0.10, 0.02
    m = MeshTri.init_tensor(np.linspace(-b / 2, b / 2, 41), np.linspace(-h / 2, h / 2, 11))
    p = section.properties(m.p.T, m.t.T, nu=0.0)
    assert p.area_m2 == pytest.approx(b * h, rel=1e-12)
    assert p.I_vertical_bending_m4 == pytest.approx(b * h**3 / 12, rel=1e-10)
    assert p.I_lateral_bending_m4 == pytest.approx(h * b**3 / 12, rel=1e-10)
    # Saint-Venant J: Timoshenko & Goodier series; P2 on this mesh converges to < 1e-4
    assert p.J_torsion_m4 == pytest.approx(section.rectangle_torsion_constant(b, h), rel=2e-4)
    # ν = 0: exact flexure stress is parabolic -> κ = 5/6 in both directions
    assert p.kappa_vertical == pytest.approx(5 / 6, rel=1e-6)
    assert p.kappa_lateral == pytest.approx(5 / 6, rel=1e-6)
    assert abs(p.shear_centre_y_m) < 1e-9 and abs(p.shear_centre_z_m) < 1e-9


def _circle_kappa(nu):
    """Energy shear coefficient of a solid circle from Timoshenko & Goodier's exact flexure stress
    (§124): τ_xz ∝ c1 (r² − z² − c2 y²), τ_xy ∝ −c3 y z, integrated in closed form over the disc."""
    c1 = (3 + 2 * nu) / (8 * (1 + nu))
    c2 = (1 - 2 * nu) / (3 + 2 * nu)
    c3 = (1 + 2 * nu) / (4 * (1 + nu))
    return 1 / (16 * (c1**2 * (5 / 8 - 5 * c2 / 12 + c2**2 / 8) + c3**2 / 24))


def test_circle_torsion_and_shear():
    r = 0.03
    m = MeshTri.init_circle(5).scaled((r, r))
    nu = 0.3
    p = section.properties(m.p.T, m.t.T, nu=nu)
    # the mesh is an inscribed polygon: compare with the polygon's own area scaling
    a_ratio = p.area_m2 / (np.pi * r**2)
    assert a_ratio == pytest.approx(1, abs=5e-4)
    assert p.J_torsion_m4 == pytest.approx(np.pi * r**4 / 2 * a_ratio**2, rel=2e-4)
    assert p.I_vertical_bending_m4 == pytest.approx(np.pi * r**4 / 4 * a_ratio**2, rel=2e-4)
    assert _circle_kappa(0.0) == pytest.approx(6 / 7)
    assert p.kappa_vertical == pytest.approx(_circle_kappa(nu), rel=5e-4)
    assert p.kappa_lateral == pytest.approx(_circle_kappa(nu), rel=5e-4)


def _i_section(b1, b2, tf, tw, h):
    """Outline of an I-section: top flange b1, bottom flange b2, both tf thick, web tw, height h."""
    return np.array([(-b2 / 2, 0), (b2 / 2, 0), (b2 / 2, tf), (tw / 2, tf), (tw / 2, h - tf),
                     (b1 / 2, h - tf), (b1 / 2, h), (-b1 / 2, h), (-b1 / 2, h - tf),
                     (-tw / 2, h - tf), (-tw / 2, tf), (-b2 / 2, tf)])


def test_i_section():
    b, tf, tw, h = 0.10, 0.008, 0.006, 0.20
    poly = _i_section(b, b, tf, tw, h)
    pts, tri = rail.mesh_polygon(poly, 0.003)
    p = section.properties(pts, tri, nu=0.3)
    exact = section.polygon_properties(poly)
    for k in ("area_m2", "centroid_z_m", "I_vertical_bending_m4", "I_lateral_bending_m4"):
        assert getattr(p, k) == pytest.approx(exact[k], rel=1e-9)
    # J: at least the three separate plates (monotone in the domain, Prandtl), and
    # the thin-walled sum Σ b t³/3 corrected for the free ends within 10 %
    plates = 2 * section.rectangle_torsion_constant(b, tf) + \
        section.rectangle_torsion_constant(h - 2 * tf, tw)
    assert plates < p.J_torsion_m4 < 1.10 * plates
    # doubly symmetric: shear centre at the centroid; Γ = I_f h0²/2 (thin-walled, Vlasov)
    assert p.shear_centre_z_m == pytest.approx(h / 2, abs=1e-6)
    gamma_thin = tf * b**3 / 12 * (h - tf) ** 2 / 2
    assert p.warping_constant_m6 == pytest.approx(gamma_thin, rel=0.03)


def test_unequal_i_shear_centre():
    """Thin-walled shear centre: distance from the top flange = h0 I2/(I1 + I2)."""
    b1, b2, tf, tw, h = 0.06, 0.12, 0.006, 0.005, 0.20
    pts, tri = rail.mesh_polygon(_i_section(b1, b2, tf, tw, h), 0.003)
    p = section.properties(pts, tri, nu=0.3)
    I1, I2 = tf * b1**3 / 12, tf * b2**3 / 12
    h0 = h - tf
    z_sc = (h - tf / 2) - h0 * I2 / (I1 + I2)
    assert p.shear_centre_z_m == pytest.approx(z_sc, abs=0.01 * h0)
    assert abs(p.shear_centre_y_m) < 1e-6  # the mesh is not exactly symmetric


@pytest.fixture(scope="module")
def uic60():
    prm = rail.load()
    pts, tri, reg, o = rail.build_mesh(prm)
    return prm, pts, tri, reg, o


def test_uic60_regions_exist_and_tile_the_section(uic60):
    prm, pts, tri, reg, o = uic60
    assert set(np.unique(reg)) == {0, 1, 2} and rail.REGIONS == ("head", "web", "foot")
    whole = section.properties(pts, tri, nu=0.3)
    parts = [section.properties(pts, tri[reg == k], nu=0.3) for k in range(3)]
    assert sum(q.area_m2 for q in parts) == pytest.approx(whole.area_m2, rel=1e-12)
    # every region is symmetric about y = 0, so lateral second moments add
    assert sum(q.I_lateral_bending_m4 for q in parts) == pytest.approx(
        whole.I_lateral_bending_m4, rel=1e-9)
    # web region is the straight plate: its width is the web thickness
    web = pts[np.unique(tri[reg == 1])]
    assert np.ptp(web[:, 0]) == pytest.approx(prm["web_thickness_m"], rel=1e-9)


def test_uic60_against_published(uic60):
    """EN 13674-1 60E1: A = 76.70 cm², I_y = 3038.3 cm⁴, I_z = 512.3 cm⁴, 60.21 kg/m.

    Note: three shape parameters of geometry/rail_uic60.toml were calibrated to
    A, I_y, I_z, so these three are consistency checks of the mesh and integrals
    (the independent check of the integrals is the exact polygon formula below).
    """
    prm, pts, tri, reg, o = uic60
    p = section.properties(pts, tri, nu=0.3)
    assert p.area_m2 == pytest.approx(76.70e-4, rel=0.01)
    assert p.I_vertical_bending_m4 == pytest.approx(3038.3e-8, rel=0.01)
    assert p.I_lateral_bending_m4 == pytest.approx(512.3e-8, rel=0.01)
    assert 7850 * p.area_m2 == pytest.approx(60.21, rel=0.01)
    exact = section.polygon_properties(rail.polygon(o, 256))
    for k in ("area_m2", "centroid_z_m", "I_vertical_bending_m4", "I_lateral_bending_m4"):
        assert getattr(p, k) == pytest.approx(exact[k], rel=2e-3)  # chords of the arcs
    # Not calibrated: shear centre between the foot and the centroid, near the
    # AREMA value for a similar rail (38 mm above the base for 119RE); κ_vert ≈ 0.4
    assert 0.02 < p.shear_centre_z_m < p.centroid_z_m
    assert 0.3 < p.kappa_vertical < 0.5


@pytest.mark.parametrize("key, value, match", [
    ("head.width_m", 0.2, "head.width_m < foot.width_m"),
    ("head.gauge_corner_radius_m", 0.04, "gauge_corner_radius_m"),
    ("foot.web_fillet_radius_m", 0.09, "web_fillet_radius_m is too large"),
    ("head.depth_at_web_m", 0.16, "head.depth_at_web_m"),
    ("foot.width_m", -0.15, "foot.width_m = -0.15 m is outside"),
])
def test_malformed_profile_is_refused(tmp_path, key, value, match):
    text = rail.PROFILE.read_text()
    table, name = key.split(".") if "." in key else (None, key)
    lines, section_now = [], None
    for line in text.splitlines():
        s = line.strip()
        if s.startswith("["):
            section_now = s.strip("[]")
        if s.startswith(name + " ") and section_now == table:
            line = f"{name} = {value}"
        lines.append(line)
    bad = tmp_path / "bad.toml"
    bad.write_text("\n".join(lines) + "\n")
    with pytest.raises(ParameterError, match=match):
        rail.load(bad)


def test_bad_mesh_is_refused():
    with pytest.raises(ParameterError, match="triangles"):
        section.properties(np.zeros((4, 2)), np.zeros((0, 3), int), 0.3)
    with pytest.raises(ParameterError, match="degenerate"):
        section.properties(np.array([[0, 0], [1, 0], [2, 0.0]]), np.array([[0, 1, 2]]), 0.3)


@pytest.mark.slow
def test_uic60_mesh_convergence():
    """Halving the element size twice changes J, I, κ and Γ by < 0.2 % (2 mm production mesh)."""
    prm = rail.load()
    vals = []
    for h in (0.002, 0.001, 0.0005):
        pts, tri, reg, o = rail.build_mesh(prm, h)
        vals.append(section.properties(pts, tri, nu=0.3))
    for k in ("J_torsion_m4", "I_vertical_bending_m4", "I_lateral_bending_m4",
              "kappa_vertical", "kappa_lateral", "warping_constant_m6"):
        a, c = getattr(vals[0], k), getattr(vals[-1], k)
        assert a == pytest.approx(c, rel=2e-3), k
