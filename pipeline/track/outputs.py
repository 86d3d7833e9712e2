"""The track stage's result files: state space, receptances, section mesh, summary.

Card
----
* ``statespace.npz``: the fitted contact-point state spaces (A, B, C per model:
  ``vert``, ``lat``, ``lat_bending``) and the computed contact receptances; its
  contract is in ``pipeline/core/contracts.py``.
* ``receptance.npz``: every computed receptance (mid-span, above a sleeper, at
  the contact) of the three rail models, their fits and decay rates.
* ``section.npz``: the FE mesh of the rail section (points, triangles, region of
  each triangle, the head/foot cut heights) and the main profile dimensions, for
  Fig 1.
* ``summary.json``: flat SI headline numbers (:func:`summary`), including the
  track-model pinned-pinned frequencies that Fig 11 marks, and the published
  60E1 values beside the computed ones.

Inputs: the dict of ``pipeline.track.solve.compute``. Outputs: the files above,
each written atomically with its provenance.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from pipeline.core import io, materials

DIRS = ("vert", "lat")
PUBLISHED = {  # EN 13674-1 60E1 (see geometry/rail_uic60.toml for the sources)
    "rail_area_m2": 76.70e-4,
    "rail_I_vertical_bending_m4": 3038.3e-8,
    "rail_I_lateral_bending_m4": 512.3e-8,
    "rail_mass_kg_per_m": 60.21,
}


def interp_abs(f, H, f0):
    """|H| at f0, interpolated linearly in log |H| over log f."""
    return float(np.exp(np.interp(np.log(f0), np.log(f), np.log(np.abs(H)))))


def summary(r: dict) -> dict:
    """Flat SI headline numbers of the stage."""
    w, f = r["whole"], r["f"]
    out = {
        "rail_area_m2": w["area_m2"],
        "rail_I_vertical_bending_m4": w["I_vertical_bending_m4"],
        "rail_I_lateral_bending_m4": w["I_lateral_bending_m4"],
        "rail_J_torsion_m4": w["J_torsion_m4"],
        "rail_mass_kg_per_m": r["solid"].rho * w["area_m2"],
        "rail_centroid_height_m": w["centroid_z_m"],
        "rail_shear_centre_height_m": w["shear_centre_z_m"],
        "rail_warping_constant_m6": w["warping_constant_m6"],
        "rail_kappa_vertical": w["kappa_vertical"],
        "rail_kappa_lateral": w["kappa_lateral"],
        "f_pinned_pinned_vertical_hz": r["fpp_v"],
        "f_pinned_pinned_lateral_hz": r["fpp_l"],
        "f_pinned_pinned_vertical_track_model_hz": r["fpp_v_track"],
        "f_pinned_pinned_lateral_track_model_hz": r["fpp_l_track"],
        "receptance_vertical_1khz_m_per_n": interp_abs(f, r["Hv"]["contact"], 1000.0),
        "receptance_lateral_1khz_m_per_n": interp_abs(f, r["Hl"]["contact"], 1000.0),
        "decay_rate_vertical_1khz_db_per_m": float(np.interp(1000.0, f, r["dec_v"])),
        "decay_rate_lateral_1khz_db_per_m": float(np.interp(1000.0, f, r["dec_l"])),
        "fit_max_err_db": max(r["fits"][d]["max_err_db"] for d in ("vert", "lat")),
        "fit_max_err_deg": max(r["fits"][d]["max_err_deg"] for d in ("vert", "lat")),
        "fit_max_pole_real_part_1_per_s": max(r["fits"][d]["max_pole_real"] for d in DIRS),
        "fit_min_re_mobility_m_per_n_s": min(r["fits"][d]["min_re_mobility"] for d in DIRS),
        "fit_order_vertical": int(r["fits"]["vert"]["A"].shape[0]),
        "fit_order_lateral": int(r["fits"]["lat"]["A"].shape[0]),
        "contact_position_in_bay": r["p"]["contact.position_in_bay"],
        "sleeper_spacing_m": r["p"]["sleeper_spacing_m"],
    }
    for name in ("head", "web", "foot"):
        q = r["regions"][name]
        out[f"{name}_area_m2"] = q["area_m2"]
        out[f"{name}_centroid_height_m"] = q["centroid_z_m"]
        out[f"{name}_I_lateral_bending_m4"] = q["I_lateral_bending_m4"]
        out[f"{name}_I_vertical_bending_m4"] = q["I_vertical_bending_m4"]
        out[f"{name}_J_torsion_m4"] = q["J_torsion_m4"]
        out[f"{name}_kappa_lateral"] = q["kappa_lateral"]
    for k, v in PUBLISHED.items():
        out[k + "_published"] = v
    out.update(r["length"])
    out["lateral_multibeam_shear_centre_height_m"] = r["extra"]["multibeam_shear_centre_height_m"]
    out["lateral_multibeam_warping_constant_m6"] = r["extra"]["multibeam_warping_constant_m6"]
    out["lateral_multibeam_web_height_m"] = r["extra"]["web_height_m"]
    out["least_decay_vertical_min_db_per_m"] = float(np.min(r["least_v"]))
    out["least_decay_lateral_min_db_per_m"] = float(np.min(r["least_l"]))
    out["fit_max_pole_modulus_hz"] = max(float(np.abs(np.linalg.eigvals(r["fits"][d]["A"])).max())
                                         for d in DIRS) / (2 * np.pi)
    # the bending-only lateral rail (no head roll) next to the multiple-beam one
    fb = r["fits"]["lat_bending"]
    out.update({
        "fit_order_lateral_bending": int(fb["A"].shape[0]),
        "fit_max_err_db_lateral_bending": fb["max_err_db"],
        "fit_max_err_deg_lateral_bending": fb["max_err_deg"],
        "fit_min_re_mobility_lateral_bending_m_per_n_s": fb["min_re_mobility"],
        "f_pinned_pinned_lateral_bending_track_model_hz": r["fpp_lb_track"],
    })
    out["receptance_lateral_200hz_m_per_n"] = interp_abs(f, r["Hl"]["contact"], 200.0)
    for f0, tag in ((200.0, "200hz"), (1000.0, "1khz")):
        hb = interp_abs(f, r["Hb"]["contact"], f0)
        out[f"receptance_lateral_bending_{tag}_m_per_n"] = hb
        out[f"receptance_lateral_head_roll_over_bending_{tag}"] = \
            out[f"receptance_lateral_{tag}_m_per_n"] / hb
    out.update({k: float(v) for k, v in r["timings"].items()})
    return out


def arrays(r: dict) -> tuple[dict, dict, dict]:
    """Return the arrays of statespace.npz, receptance.npz and section.npz."""
    f = r["f"]
    ss = {"f_hz": f, "H_lat": r["Hl"]["contact"], "H_vert": r["Hv"]["contact"]}
    for d in ("lat", "vert", "lat_bending"):
        ss[f"A_{d}"] = r["fits"][d]["A"]
        ss[f"B_{d}"] = r["fits"][d]["B"]
        ss[f"C_{d}"] = r["fits"][d]["C"]
    rec = {"f_hz": f, "decay_vertical_db_per_m": r["dec_v"], "decay_lateral_db_per_m": r["dec_l"],
           "least_decay_vertical_db_per_m": r["least_v"],
           "least_decay_lateral_db_per_m": r["least_l"],
           "H_fit_vert": r["fits"]["vert"]["H_fit"], "H_fit_lat": r["fits"]["lat"]["H_fit"]}
    for name in ("midspan", "sleeper", "contact"):
        rec[f"H_vert_{name}"] = r["Hv"][name]
        rec[f"H_lat_{name}"] = r["Hl"][name]
    rec.update({f"H_lat_bending_{name}": r["Hb"][name]
                for name in ("midspan", "sleeper", "contact")})
    rec["H_fit_lat_bending"] = r["fits"]["lat_bending"]["H_fit"]
    rec["decay_lateral_bending_db_per_m"] = r["dec_b"]
    rec["least_decay_lateral_bending_db_per_m"] = r["least_b"]
    pts, tri, reg, o = r["mesh"]
    prm = r["prm"]
    sec = {"points_m": np.asarray(pts, float), "triangles": np.asarray(tri, int),
           "region": np.asarray(reg, int), "z_head_cut_m": np.array(o.z_head),
           "z_foot_cut_m": np.array(o.z_foot), "height_m": np.array(prm["height_m"]),
           "head_width_m": np.array(prm["head.width_m"]),
           "foot_width_m": np.array(prm["foot.width_m"]),
           "web_thickness_m": np.array(prm["web_thickness_m"])}
    return ss, rec, sec


def provenance(r: dict, track: Path, profile: Path) -> dict:
    """Provenance of every track result: the three input files and their parameters."""
    return io.provenance([track, profile, materials.MATERIALS],
                         {"track": r["p"], "profile": r["prm"]})


def write(r: dict, track: Path, profile: Path, out: Path) -> dict:
    """Write the four result files of the stage into ``out``; return the summary."""
    prov = provenance(r, track, profile)
    ss, rec, sec = arrays(r)
    out = Path(out)
    io.write_npz(out / "statespace.npz", ss, prov)
    io.write_npz(out / "receptance.npz", rec, prov)
    io.write_npz(out / "section.npz", sec, prov)
    summ = summary(r)
    io.write_json(out / "summary.json", summ, prov)
    return summ
