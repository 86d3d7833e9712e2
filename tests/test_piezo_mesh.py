"""Mesh-size family of the patched wheel and the convergence summary (fast, no meshing)."""

import pytest

from geometry import patches as gp
from pipeline.core.errors import ParameterError
from pipeline.piezo.convergence import summarise
from pipeline.piezo.model import MESH_TOML


def test_every_size_scales_with_h():
    """Members of the family are similar meshes: each size (and grading length) is size(1)·h."""
    ms = gp.load_mesh(MESH_TOML)
    s1, s2 = gp.mesh_sizes(ms, 1.0), gp.mesh_sizes(ms, 1.7)
    for k in ("bulk", "tread", "web", "rim", "patch", "edge", "edge_zone"):
        assert s2[k] == pytest.approx(1.7 * s1[k], rel=1e-12), k
    # the refined zones are finer than the bulk, the bonded-face edges finer than the patch
    assert s1["edge"] < s1["patch"] < s1["rim"] <= s1["bulk"]


def test_bad_mesh_file_is_a_one_line_error(tmp_path):
    bad = tmp_path / "piezo_mesh.toml"
    bad.write_text(MESH_TOML.read_text().replace("patch_size_m = 0.010", "patch_size_m = -0.01"))
    with pytest.raises(ParameterError, match="patch_size_m"):
        gp.load_mesh(bad)


def test_summary_recovers_order_and_limit_of_a_power_law():
    """K(h) = K0 + C h^p on the study's ratios: the summary returns p, K0 and the production h."""
    K0, C, p = 0.008, 2e-4, 1.6
    hs = (2.83, 2.38, 2.0, 1.68)
    rows = [{"h_scale": h, "K2_2_0": K0 + C * h**p, "K2_3_0": K0 - 0.5 * C * h**p} for h in hs]
    res = summarise(rows)
    for key in ("K2_2_0", "K2_3_0"):
        assert res[f"observed_order_{key}"] == pytest.approx(p, rel=1e-6)
        assert res[f"extrapolated_{key}"] == pytest.approx(K0, rel=1e-9)
        assert res[f"rel_dev_from_extrapolated_{key}"][-1] == pytest.approx(
            (rows[-1][key] - K0) / K0, rel=1e-9)
    # K2_2_0 steps: 2.9 %, 2.3 %, 1.7 % (by hand: h^1.6 = 5.28, 4.00, 3.03, 2.29), so the
    # coarsest h from which every further step is < 2 % is h = 2.0
    assert res["rel_change_K2_2_0"] == pytest.approx([0.0291, 0.0227, 0.0174], abs=2e-4)
    assert res["production_h_scale"] == 2.0
    # every consecutive triple of an exact power law gives the same order and limit
    trip = res["orders_by_triple_K2_2_0"]
    assert set(trip) == {"2.83,2.38,2", "2.38,2,1.68"}
    for t in trip.values():
        assert t["order"] == pytest.approx(p, rel=1e-6)
        assert t["extrapolated"] == pytest.approx(K0, rel=1e-9)


def test_summary_lists_ratio_two_triples_and_flags_no_order():
    """Equal steps (no asymptotic order) give no order for that triple; ratio-2 triples appear."""
    hs = (2.0, 1.41, 1.0, 0.71, 0.5)
    K = (0.0070, 0.0069, 0.0068, 0.0067, 0.0066)  # equal steps: p → 0
    rows = [{"h_scale": h, "K2_2_0": k, "K2_3_0": k} for h, k in zip(hs, K, strict=True)]
    trip = summarise(rows)["orders_by_triple_K2_2_0"]
    assert set(trip) == {"2,1.41,1", "1.41,1,0.71", "1,0.71,0.5", "2,1,0.5"}
    assert trip["1,0.71,0.5"]["order"] is None or trip["1,0.71,0.5"]["order"] < 0.1
    res = summarise(rows)
    assert res["asymptotic_K2_2_0"] is False and "extrapolated_K2_2_0" not in res


def test_power_law_is_flagged_asymptotic():
    hs = (2.0, 1.41, 1.0, 0.71)
    rows = [{"h_scale": h, "K2_2_0": 0.006 + 1e-4 * h**2, "K2_3_0": 0.007 + 1e-4 * h**2}
            for h in hs]
    res = summarise(rows)
    assert res["asymptotic_K2_2_0"] is True
    assert res["extrapolated_K2_2_0"] == pytest.approx(0.006, rel=1e-9)


def test_a_single_member_gives_its_value_and_no_trend():
    res = summarise([{"h_scale": 1.0, "K2_2_0": 0.0064, "K2_3_0": 0.0075}])
    assert res["rel_change_K2_2_0"] == [] and "finest_two_rel_diff_K2_2_0" not in res
    assert res["production_h_scale"] is None


def test_edge_refined_sizes_grow_at_the_graded_slope_and_change_nothing_else():
    """Only the bonded-face edges change: size e at the edge, bulk at (bulk − e)/slope."""
    from pipeline.piezo.convergence import GRADED, GRADING_SLOPE, edge_refined

    ms = gp.load_mesh(MESH_TOML)
    r = edge_refined(ms, 5e-4)
    assert r["mesh.edge_size_m"] == 5e-4
    reach = r["mesh.edge_size_m"] + GRADING_SLOPE * r["mesh.edge_zone_m"]
    assert reach == pytest.approx(ms["mesh.bulk_size_m"], rel=1e-12)
    assert {k: v for k, v in r.items() if not k.startswith("mesh.edge_")} == \
        {k: v for k, v in ms.items() if not k.startswith("mesh.edge_")}
    # the graded check family's member 1 is the production member with 1 mm edges
    assert edge_refined(ms, 1e-3) == pytest.approx({**ms, **GRADED}, rel=1e-12)


def test_study_reports_the_edge_refinement_against_the_production_member(tmp_path,
                                                                         monkeypatch):
    """The study's edge block solves the production member with each edge size and
    reports the production K²'s deviation from the finest (the solve is stubbed: the
    bookkeeping is checked, not the FE, which tests/test_piezo_ring.py checks)."""
    import json

    from pipeline.piezo import convergence as cv

    def fake(_wp, _pz, ms, h):  # K² falls as the edges are refined
        e = ms["mesh.edge_size_m"] * h
        return {"h_scale": h, "K2_2_0": 0.0060 + 0.2 * e, "K2_3_0": 0.0070 + 0.1 * e}

    monkeypatch.setattr(cv, "k2_cyclic_at", fake)
    res = cv.study("geometry/wheel.toml", "params/piezo.toml", tmp_path / "c.json",
                   scales=(1.0,), production_h=1.0, graded_scales=(),
                   edge_sizes=(1e-3, 5e-4))
    prod = 0.0060 + 0.2 * 0.0025
    assert res["production"]["K2_2_0"] == pytest.approx(prod, rel=1e-12)
    assert [r["K2_2_0"] for r in res["edge_refinement"]["rows"]] == pytest.approx(
        [0.0062, 0.0061], rel=1e-12)
    assert res["production_rel_dev_from_finest_edges_K2_2_0"] == pytest.approx(
        (prod - 0.0061) / 0.0061, rel=1e-12)
    assert json.loads((tmp_path / "c.json").read_text())["edge_refinement"]["edge_sizes_m"] \
        == [1e-3, 5e-4]


def test_similar_member_scales_every_size_and_keeps_the_grading_distance():
    """Member h of the second check family: every size h times its h = 1 value, finer than the
    stage's, and the distance over which the edge size grows to the bulk size the same for
    every member (the base family scales it)."""
    from pipeline.piezo.convergence import SIMILAR, SIMILAR_ZONE_M, similar_member

    ms = gp.load_mesh(MESH_TOML)
    for k, v in SIMILAR.items():
        assert v < ms[k], k
    for h in (2.83, 1.0, 0.71):
        sz = gp.mesh_sizes(similar_member(ms, h), h)
        assert sz["edge_zone"] == pytest.approx(SIMILAR_ZONE_M, rel=1e-12)
        assert sz["edge"] == pytest.approx(SIMILAR["mesh.edge_size_m"] * h, rel=1e-12)
        assert sz["patch"] == pytest.approx(SIMILAR["mesh.patch_size_m"] * h, rel=1e-12)
        assert sz["rim_zone"] == ms["mesh.rim_zone_m"]


def test_study_summarises_the_similar_family_and_the_production_deviation(tmp_path,
                                                                          monkeypatch):
    """The second check family's rows, its orders and the production K²'s deviation from its
    finest member (stubbed solve with K² = K0 + C h: the observed order is 1)."""
    from pipeline.piezo import convergence as cv

    def fake(_wp, _pz, ms, h):
        fine = ms["mesh.patch_size_m"] < 0.008   # a member of the second family
        k = 0.0060 + (0.0002 if fine else 0.0005) * h
        return {"h_scale": h, "K2_2_0": k, "K2_3_0": k + 0.001}

    monkeypatch.setattr(cv, "k2_cyclic_at", fake)
    res = cv.study("geometry/wheel.toml", "params/piezo.toml", tmp_path / "c.json",
                   scales=(1.0,), production_h=1.0, graded_scales=(),
                   similar_scales=(2.0, 1.41, 1.0))
    sim = res["similar_check"]
    assert [r["h_scale"] for r in sim["rows"]] == [2.0, 1.41, 1.0]
    assert sim["observed_order_K2_2_0"] == pytest.approx(1.0, rel=1e-9)
    assert res["production_rel_dev_from_similar_finest_K2_2_0"] == pytest.approx(
        0.0003 / 0.0062, rel=1e-9)
