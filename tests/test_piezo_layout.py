"""Patch layout (geometry/patches.py) and stage input errors: clear messages, nothing written."""

import math

import pytest

from geometry import patches as gp
from pipeline.core.errors import ParameterError
from pipeline.piezo import material as pm

FACES = {"rim_face_field": (0.39, 0.4514, 0.065), "rim_face_flange": (0.39, 0.474, -0.07)}


@pytest.fixture()
def pz():
    return dict(pm.load())


def test_default_layout_is_table6(pz):
    ps = gp.layout(pz, FACES)
    assert len(ps) == 30
    front = [p for p in ps if p.side == "front"]
    back = [p for p in ps if p.side == "back"]
    assert len(front) == len(back) == 15
    for p in front:
        assert p.r_out - p.r_in == pytest.approx(0.058)
        assert p.y_free - p.y_bond == pytest.approx(0.02)      # outward, +y on the field side
        assert p.poling[1] == 1.0
        assert p.dtheta * p.r_c == pytest.approx(0.163)        # arc length at mid-radius
    for p in back:
        assert p.r_out - p.r_in == pytest.approx(0.040)
        assert p.y_free - p.y_bond == pytest.approx(-0.02)
        assert p.poling[1] == -1.0
    th = sorted(p.theta_c for p in front)
    assert all(b - a == pytest.approx(2 * math.pi / 15) for a, b in zip(th, th[1:], strict=False))
    assert front[7].name == "patch_07_front"


@pytest.mark.parametrize("key, value, match", [
    ("patches.count_per_side", 16, "must be odd"),
    ("patches.length_m", 0.19, "overlap"),
    ("patches.width_front_m", 0.07, "outside its rim face"),
    ("patches.radial_inset_back_m", 0.005, "outside its rim face"),
])
def test_layout_errors(pz, key, value, match):
    pz[key] = value
    with pytest.raises(ParameterError, match=match):
        gp.layout(pz, FACES)


def test_stage_rejects_bad_layout_before_meshing(tmp_path):
    from pipeline.__main__ import main as pipeline_main

    bad = tmp_path / "piezo.toml"
    bad.write_text(pm.PIEZO.read_text().replace("count_per_side = 15", "count_per_side = 14"))
    out = tmp_path / "results" / "piezo" / "coupling.npz"
    assert pipeline_main(["piezo", "run", "--wheel", "geometry/wheel.toml", "--piezo", str(bad),
                          "--out", str(out)]) == 2
    assert not (tmp_path / "results").exists()


def test_table8_cases_match_the_scenario_files():
    """Table 8's circuit groups (defined in the piezo stage) equal params/scenarios/case*.toml."""
    from pathlib import Path

    import numpy as np

    from pipeline.piezo import design as piezo
    from pipeline.scenarios import schema as scenarios

    theta = 2 * np.pi * np.arange(15) / 15
    files = {1: "case1_rl_2_0.toml", 2: "case2_rl_3_0.toml", 3: "case3_r_2_0.toml",
             4: "case4_rl_multi.toml"}
    for case, name in files.items():
        sc = scenarios.load(Path("params/scenarios") / name)
        from_file = sorted((g.shunt, tuple(g.mode), sorted(g.circuits)) for g in sc.groups)
        ours = sorted((k, m, sorted(c)) for k, m, c in piezo.case_groups(case, theta))
        assert ours == from_file, name
    design = {"R_opt_RL_2_0_ohm": 1e3, "L_opt_RL_2_0_H": 10.0, "R_opt_RL_3_0_ohm": 2e3,
              "L_opt_RL_3_0_H": 1.0, "R_opt_R_2_0_ohm": 1e4}
    Y, _ = piezo.case_admittances(4, design, theta)
    y = Y(2 * np.pi * 363.0)
    assert y.shape == (15,) and np.all(np.isfinite(y)) and np.all(y != 0)
    with pytest.raises(ValueError, match="cases 1-4"):
        piezo.case_groups(5, theta)
