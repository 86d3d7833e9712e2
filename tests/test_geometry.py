"""Wheel(set) geometry: measured area, volume and mass; named groups; contact node; bad input.

Tolerances
----------
* mesh-integrated section area vs the exact (OCC) area: the P2 mesh follows
  lines and arcs exactly and splines to O(h^3) per element; 1e-4 relative.
* Pappus volume of the 2D section vs the volume integrated over the 3D P2
  tetrahedra (independent discretisation, coarse h = 0.05 m): curved P2
  faces follow the CAD to O(h^3), but the few elements whose
  curving had to be relaxed (inverted otherwise) keep straight chords on
  concave fillets, which adds up to ~1e-4; 2e-4.
* OCC's own volume of the revolved solid (BRepGProp with its default
  integration precision) is accurate only to ~3e-4; 1e-3.
* mass of a 920 mm freight wheel: 300-400 kg (a plausibility range).
  The one published figure found is a wheel maker's note that
  a single freight wheel of the 36-inch (914 mm) class weighs 800-900 lb,
  362-408 kg (https://ur.train-wheels.com/news-p19.html; AAR wheels, whose
  rims are heavier than UIC ones); no UIC 920 mm catalogue mass was found, so
  the range is a plausibility bound, not a calibration target.
"""

from __future__ import annotations

import math
import shutil
from pathlib import Path

import numpy as np
import pytest

from geometry import wheel as W
from geometry import wheel_mesh as WM
from pipeline.__main__ import main as pipeline_main
from pipeline.core.errors import ParameterError
from pipeline.modal import mesh as M

GEOM = Path(W.GEOMETRY)
H2D = 0.02     # coarse 2D bulk size for the tests (m)
H3D = 0.05     # coarse 3D bulk size for the tests (m)


@pytest.fixture(scope="module")
def params():
    return W.load_wheel(GEOM)


@pytest.fixture(scope="module")
def section(params, tmp_path_factory):
    out = tmp_path_factory.mktemp("mesh") / "wheel_section.msh"
    info = WM.build_section(params, out, h=H2D)
    return out, info


@pytest.fixture(scope="module")
def wheelset(params, tmp_path_factory):
    out = tmp_path_factory.mktemp("mesh") / "wheelset_section.msh"
    info = WM.build_section(params, out, h=H2D, wheelset=True)
    return out, info


@pytest.fixture(scope="module")
def solid3d(params, tmp_path_factory):
    out = tmp_path_factory.mktemp("mesh") / "wheel_solid.msh"
    info = WM.build_solid(params, out, h=H3D)
    return out, info


def _groups(path):
    with WM.gmsh_session(model="read") as gmsh:
        gmsh.merge(str(path))
        out = {}
        for dim, tag in gmsh.model.getPhysicalGroups():
            out[gmsh.model.getPhysicalName(dim, tag)] = dim
        return out


def test_section_area_volume_mass(params, section):
    out, info = section
    m = M.measure_mesh(out, 2)
    assert m["min_detJ"] > 0
    assert m["measure"] == pytest.approx(info["area_m2"], rel=1e-4)
    assert m["pappus_m3"] == pytest.approx(info["volume_m3"], rel=1e-4)
    rho = 7850.0  # wheel_steel, paper Table 2
    mass = rho * m["pappus_m3"]
    assert 300.0 < mass < 400.0, mass
    # the section's own bounding box: 920 mm class, rim width 135 mm
    segs = W.section_outlines(params)["wheel"]
    pts = np.array([q for s in segs for q in s.points if s.kind != "arc"])
    assert pts[:, 1].max() - pts[:, 1].min() >= params["rim.width_m"]
    r_tip = params["tread.rolling_radius_m"] + params["flange.height_m"]
    assert pts[:, 0].max() == pytest.approx(r_tip, abs=1e-12)


def test_solid_volume_agrees_with_pappus(section, solid3d):
    _, info2 = section
    out3, info3 = solid3d
    m3 = M.measure_mesh(out3, 3)
    assert m3["min_detJ"] > 0
    assert m3["measure"] == pytest.approx(info2["volume_m3"], rel=2e-4)
    assert info3["volume_m3"] == pytest.approx(info2["volume_m3"], rel=1e-3)


def test_section_groups(section):
    g = _groups(section[0])
    assert g["wheel"] == 2 and g["contact"] == 0
    for name in W.WHEEL_CURVES:
        assert g[name] == 1, name


def test_wheelset_groups_and_shared_bore(wheelset):
    out, _ = wheelset
    g = _groups(out)
    for name in ("wheel_1", "wheel_2", "axle"):
        assert g[name] == 2
    for name in W.WHEEL_CURVES:
        assert g[name] == 1 and g[name + "_2"] == 1, name
    assert g["axle_surface"] == 1 and g["axis"] == 1 and g["contact"] == 0
    # conforming: the bore nodes are nodes of both the wheel's and the axle's triangles
    with WM.gmsh_session(model="read") as gmsh:
        gmsh.merge(str(out))
        tags = {gmsh.model.getPhysicalName(d, t): (d, t) for d, t in gmsh.model.getPhysicalGroups()}
        bore = set(gmsh.model.mesh.getNodesForPhysicalGroup(*tags["hub_bore"])[0])
        wheel = set(gmsh.model.mesh.getNodesForPhysicalGroup(*tags["wheel_1"])[0])
        axle = set(gmsh.model.mesh.getNodesForPhysicalGroup(*tags["axle"])[0])
        axis_nodes = gmsh.model.mesh.getNodesForPhysicalGroup(*tags["axis"])[1].reshape(-1, 3)
    assert bore and bore <= wheel and bore <= axle
    assert np.allclose(axis_nodes[:, 0], 0.0)


@pytest.mark.parametrize("which", ["section", "wheelset", "solid3d"])
def test_every_boundary_entity_is_named(request, which):
    """No unnamed boundary: the acoustic/modal stages refer to faces only by name."""
    path = request.getfixturevalue(which)[0]
    with WM.gmsh_session(model="read") as gmsh:
        gmsh.merge(str(path))
        dim = 3 if which == "solid3d" else 2
        for _, t in gmsh.model.getEntities(dim):
            for d, b in gmsh.model.getBoundary([(dim, t)], oriented=False):
                assert len(gmsh.model.getPhysicalGroupsForEntity(d, abs(b))) == 1, (which, b)


def test_solid_groups(solid3d):
    g = _groups(solid3d[0])
    assert g["wheel"] == 3 and g["contact"] == 0 and g["contact_circle"] == 1
    for name in W.WHEEL_CURVES:
        assert g[name] == 2, name


def test_contact_node(params, section, solid3d):
    rc, yc = W.contact_point(params)
    assert yc == params["contact.x_c_m"]
    assert rc == pytest.approx(params["tread.rolling_radius_m"] - params["tread.conicity"] * yc)
    for path, expect in ((section[0], (rc, yc, 0.0)), (solid3d[0], (0.0, yc, rc))):
        with WM.gmsh_session(model="read") as gmsh:
            gmsh.merge(str(path))
            tags = {gmsh.model.getPhysicalName(d, t): (d, t)
                    for d, t in gmsh.model.getPhysicalGroups()}
            node_tags, xyz = gmsh.model.mesh.getNodesForPhysicalGroup(*tags["contact"])
            tread_nodes = set(gmsh.model.mesh.getNodesForPhysicalGroup(*tags["tread"])[0])
        assert len(node_tags) == 1
        assert np.allclose(xyz, expect, atol=1e-9)
        assert node_tags[0] in tread_nodes          # a node of the tread mesh


def test_sessions_nest(params):
    with WM.gmsh_session(model="outer") as gmsh:
        gmsh.model.occ.addPoint(0, 0, 0)
        gmsh.model.occ.synchronize()
        with WM.gmsh_session(model="inner"):
            WM.add_wheel_solid(params)
        assert gmsh.model.getCurrent() == "outer"
        assert len(gmsh.model.getEntities(0)) == 1
        assert gmsh.isInitialized()


def test_name_surfaces_matches_construction(params):
    with WM.gmsh_session(model="names") as gmsh:
        w = WM.add_wheel_solid(params)
        named = WM.name_surfaces(params, gmsh.model.getEntities(2))
    assert None not in named
    assert ({k: sorted(v) for k, v in named.items()}
            == {k: sorted(v) for k, v in w["surfaces"].items()})


def test_flat_faces_fit_the_patches(params):
    ff = W.flat_faces(params)
    lo, hi, y = ff["rim_face_field"]
    assert hi - lo >= 0.058 and y == pytest.approx(-0.070 + 0.135)
    lo, hi, y = ff["rim_face_flange"]
    assert hi - lo >= 0.040 and y == pytest.approx(-0.070)


@pytest.mark.parametrize("edits", [
    {"shape": '"curved"', "sagitta_m": "0.015"},      # curved web with fillets
    {"fillet_radius_m": "0.0"},                        # sharp web corners
    {"field_chamfer_m": "0.0", "axle_journal_length_m": "0.0"},
])
def test_variants_build_valid_meshes(tmp_path, edits):
    text = GEOM.read_text()
    for k, v in edits.items():
        text = _edit(text, k, v)
    geo = tmp_path / "wheel.toml"
    geo.write_text(text)
    p = W.load_wheel(geo)
    for ws in (False, True):
        out = tmp_path / f"s{int(ws)}.msh"
        info = WM.build_section(p, out, h=0.03, wheelset=ws)
        m = M.measure_mesh(out, 2)
        assert m["min_detJ"] > 0
        if not ws:
            assert m["measure"] == pytest.approx(info["area_m2"], rel=1e-4)
            assert 300 < 7850.0 * info["volume_m3"] < 400


# ------------------------------------------------------------------ bad input
def _edit(text: str, key: str, value: str | None) -> str:
    """Replace (or delete with None) the line ``key = ...`` of a TOML text."""
    out = []
    done = False
    for line in text.splitlines():
        if line.split("=")[0].strip() == key and not done:
            done = True
            if value is not None:
                out.append(f"{key} = {value}")
            continue
        out.append(line)
    assert done, key
    return "\n".join(out) + "\n"


BAD = [
    ("height_m", None, "missing parameter 'flange.height_m'"),
    ("depth_m", "0.070\nbogus_m = 1.0", "unknown parameter 'rim.bogus_m'"),
    ("width_m", "-0.135", "rim.width_m = -0.135"),
    ("rim_position_m", "0.060", "web.rim_position_m"),          # web outside the rim
    ("bore_diameter_m", "0.29", "hub.bore_diameter_m"),        # bore larger than hub
    ("x_c_m", "13.4", "looks like millimetres"),                # mm where m expected
    ("depth_m", "0.050", "rim.depth_m"),                        # flat face too small for patches
    ("height_m", "0.040", "flange.height_m"),                   # flange taller than allowed
    ("shape", '"wavy"', "web.shape"),
    ("offset_m", "0.12", "web.offset_m"),                       # web outside the hub
]


@pytest.mark.parametrize("key, value, match", BAD)
def test_bad_geometry_one_line_error_nothing_written(tmp_path, capsys, key, value, match):
    bad = tmp_path / "wheel.toml"
    bad.write_text(_edit(GEOM.read_text(), key, value))
    with pytest.raises(ParameterError, match=match.replace("(", r"\(")):
        W.load_wheel(bad)
    results = tmp_path / "results"
    results.mkdir()
    rc = pipeline_main(["modal", "mesh", "--geometry", str(bad), "--kind", "section",
                        "--out", str(results / "mesh" / "wheel_section.msh")])
    err = capsys.readouterr().err
    assert rc == 2
    assert err.count("\n") == 1 and err.startswith("error: ") and match in err
    assert not any(results.iterdir())


def test_stage_writes_mesh_record_summary_and_figure(tmp_path):
    res = tmp_path / "results"
    geo = tmp_path / "wheel.toml"
    shutil.copy(GEOM, geo)
    for kind, name in (("section", "wheel_section"), ("wheelset_section", "wheelset_section")):
        assert pipeline_main(["modal", "mesh", "--geometry", str(geo), "--kind", kind,
                              "--h", "0.03", "--out", str(res / "mesh" / f"{name}.msh")]) == 0
    assert pipeline_main(["modal", "mesh-summary", "--geometry", str(geo),
                          "--out", str(res / "mesh" / "summary.json")]) == 0
    from pipeline.core.io import read_json

    s = read_json(res / "mesh" / "summary.json")
    assert 300 < s["wheel_mass_kg"] < 400
    assert s["wheelset_wheel_mass_kg"] == pytest.approx(s["wheel_mass_kg"], rel=1e-3)
    assert s["wheelset_mass_kg"] > 2 * s["wheel_mass_kg"]
    assert math.isfinite(s["section_area_m2"]) and "_provenance" in s
    assert not list((res / "mesh").glob(".*part*"))     # no temporary left behind
    fig = res / "figures" / "fig00_wheel_section.png"
    assert pipeline_main(["modal", "fig00", "--geometry", str(geo), "--out", str(fig)]) == 0
    assert fig.stat().st_size > 10_000


def test_make_rules_depend_on_the_geometry():
    """The mesh files are rebuilt when the geometry, its builder or the stage change."""
    import subprocess

    root = Path(__file__).resolve().parent.parent
    db = subprocess.run(["make", "-pq", "-C", str(root), "help"], capture_output=True,
                        text=True).stdout
    rules = {}
    for line in db.splitlines():
        if line.startswith("results/mesh/") or line.startswith("results/figures/fig00"):
            target, _, prereqs = line.partition(":")
            if prereqs and not prereqs.startswith("="):
                rules.setdefault(target.strip(), set()).update(prereqs.replace("|", " ").split())
    for name in ("wheel_section", "wheelset_section", "wheel_solid"):
        deps = rules[f"results/mesh/{name}.msh"]
        assert {"geometry/wheel.toml", "geometry/wheel.py", "geometry/wheel_mesh.py",
                "pipeline/modal/mesh.py", "params/materials.toml"} <= deps
        # the summary is of the meshes `make all` uses; the 3D one belongs to `make verify`
        assert (f"results/mesh/{name}.msh" in rules["results/mesh/summary.json"]) == (
            name != "wheel_solid")
    assert "geometry/wheel.toml" in rules["results/figures/fig00_wheel_section.png"]


def test_coarse_axle_keeps_the_wheel_meshes_and_saves_elements(params, tmp_path):
    """``mesh.size_axle_m`` coarsens only the axle: the two wheels' triangles are the
    same (gmsh Restrict keeps their size fields), the axle has fewer."""
    import meshio

    def cells(path):
        m = meshio.read(path)
        out = {}
        for name, per_block in m.cell_sets_dict.items():
            if name in ("wheel_1", "wheel_2", "axle"):
                tri = [m.points[m.cells_dict[t][i]] for t, i in per_block.items()
                       if t.startswith("triangle")]
                out[name] = np.concatenate(tri)
        return out

    fine = dict(params, **{"mesh.size_axle_m": None})
    coarse = dict(params, **{"mesh.size_axle_m": 4 * params["mesh.size_m"]})
    a, b = tmp_path / "a.msh", tmp_path / "b.msh"
    WM.build_section(fine, a, h=H2D, wheelset=True)
    WM.build_section(coarse, b, h=H2D, wheelset=True)
    ca, cb = cells(a), cells(b)
    for name in ("wheel_1", "wheel_2"):
        key = lambda x: np.lexsort(np.round(x.reshape(len(x), -1), 9).T)  # noqa: E731
        assert ca[name].shape == cb[name].shape
        np.testing.assert_allclose(ca[name][key(ca[name])], cb[name][key(cb[name])], atol=1e-12)
    assert len(cb["axle"]) < 0.8 * len(ca["axle"])
