"""Figs 7, 8 and 12 are drawn from the piezo stage's result files alone (no solve)."""

import math

import numpy as np

from pipeline.__main__ import main as pipeline_main
from pipeline.core.io import provenance, write_json, write_npz
from pipeline.piezo import shunt


def _results(d):
    """Write a response.npz and tables.json of the shape `piezo run` writes (single-mode model)."""
    arrays, tuned = {}, {}
    for key, case, f0 in (("2_0", 1, 363.0), ("3_0", 2, 972.0)):
        w = 2 * math.pi * np.linspace(0.85 * f0, 1.15 * f0, 301)
        we, K2 = 2 * math.pi * f0, 0.01
        R, L = shunt.RL_shunt(1e-7, we, K2)

        def h(z, w=w, we=we, K2=K2):
            return shunt.single_mode_receptance(w, we, K2, z, zeta=1e-3, C=1e-7)

        H = h(lambda x, R=R, L=L: R + 1j * x * L)
        arrays.update({f"w_{key}": w, f"H_case{case}_{key}": H, f"undamped_H_{key}": H,
                       f"short_H_{key}": h(0.0), f"open_H_{key}": h(1e12),
                       f"full_f_hz_{key}": np.array([f0]), f"full_H_{key}": H[[150]],
                       f"half_power_{key}": np.array(shunt.half_power_damping(w, H))})
        tuned[key] = {"case": case, "label": f"case {case}: RL"}
    patches = [{"index": j, "side": s, "theta_c": 2 * math.pi * j / 15, "dtheta": 0.3,
                "r_in": 0.39, "r_out": 0.45} for j in range(15) for s in ("front", "back")]
    faces = {"rim_face_field": {"r_lo": 0.389, "r_hi": 0.451, "y": 0.0},
             "rim_face_flange": {"r_lo": 0.389, "r_hi": 0.474, "y": -0.1}}
    prov = provenance()
    write_npz(d / "response.npz", arrays, prov)
    write_json(d / "tables.json", {"tuned_case": tuned,
                                   "layout": {"patches": patches, "rim_faces": faces}}, prov)


def test_figure_actions_draw_from_the_result_files(tmp_path):
    _results(tmp_path)
    r, t = str(tmp_path / "response.npz"), str(tmp_path / "tables.json")
    for action, extra in (("fig07", ["--response", r]), ("fig08", ["--response", r]),
                          ("fig12", [])):
        out = tmp_path / f"{action}.png"
        assert pipeline_main(["piezo", action, *extra, "--tables", t, "--out", str(out)]) == 0
        assert out.stat().st_size > 10_000
