"""Result files of the piezo stage.

* ``coupling.npz`` (pipeline.core.contracts): short/open frequencies, labels,
  Θ, the capacitances (``CS_F``/``CS_matrix_F`` hold C_eff, the capacitance of
  the reduced model; ``CS_clamped_F`` the clamped one), circuit angles;
* ``response.npz``: the receptances of Table 8's cases, the short/open/undamped
  curves of the tuned cases, eq 17's construction, the full-FE check;
* ``tables.json``: Table 7 and Table 8 ours beside the paper's (from
  params/paper_values.toml), K², the patch layout and the rim faces (Fig 12), the
  case shown per target (Fig 7);
* ``summary.json``: flat SI headline numbers;
* the bench record (wall time, peak memory, problem size).
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from pipeline.core.io import write_json, write_npz, write_summary
from pipeline.piezo.paper import paper_tables


def write_coupling(out: Path, ring, f_s: np.ndarray, f_o: np.ndarray, labels,
                   C_eff: np.ndarray, theta_c: np.ndarray, prov: dict) -> Path:
    """Write ``coupling.npz`` (module card); f_s, f_o the short/open frequencies (Hz)."""
    m_s, n_s, fam_s, pur_s = labels
    return write_npz(out, {
        "f_short_hz": f_s,
        "f_open_hz": f_o,
        "m_nd": m_s,
        "n_nc": n_s,
        "family": np.array([str(x) for x in fam_s]),
        "phi_contact": ring.phi_c,
        "Theta": ring.Theta,
        "CS_F": np.diag(C_eff).copy(),
        "CS_matrix_F": C_eff,
        "CS_clamped_F": ring.CS,
        "C_free_F": ring.C_free,
        "purity": pur_s,
        "circuit_theta_rad": theta_c,
    }, prov)


def layout_table(layout_all, flat: dict) -> dict:
    """Return the patch layout and the flat rim faces as JSON-able data (Fig 12)."""
    patches = [{"index": p.index, "side": p.side, "theta_c": p.theta_c, "dtheta": p.dtheta,
                "r_in": p.r_in, "r_out": p.r_out} for p in layout_all]
    faces = {k: {"r_lo": v[0], "r_hi": v[1], "y": v[2]} for k, v in flat.items()}
    return {"patches": patches, "rim_faces": faces}


def write_tables(path: Path, summary: dict, table8: dict, kdata: dict, curves: dict,
                 layout: dict, prov: dict) -> Path:
    """Write ``tables.json`` (module card)."""
    paper = paper_tables()
    return write_json(path, {
        "table7_ours": {k: v for k, v in summary.items() if k.startswith(("R_opt", "L_opt"))},
        "table7_paper": paper["table7"],
        "table8_ours_peak_eq17": {f"case{c}_{m}_{n}": v for (c, m, n), v in table8.items()},
        "table8_paper": paper["table8"],
        "K2": {f"{m}_{n}": d["K2"] for (m, n), d in kdata.items()},
        "tuned_case": {f"{m}_{n}": {"case": c["case_no"], "label": c["label_case"]}
                       for (m, n), c in curves.items()},
        "layout": layout,
    }, prov)


def write_stage_summary(out: Path, summary: dict, prov: dict) -> Path:
    """Write ``summary.json`` next to ``out``'s folder (``results/piezo/summary.json``)."""
    for k, v in list(summary.items()):
        if isinstance(v, (np.floating, np.integer)):
            summary[k] = v.item()
    return write_summary("piezo", summary, prov, results=out.parent.parent)


def write_bench(path: str | Path, summary: dict, run: dict, prov: dict) -> Path:
    """Write the bench record: wall time and peak memory of the short + open solves."""
    return write_json(path, {
        "piezo_wall_s": run["t_solve"],
        "piezo_peak_rss_gb": run["rss_gb"],
        "piezo_build_s": run["t_build"],
        "n_dof_u": summary["n_dof_u"],
        "n_dof_phi": summary["n_dof_phi"],
        "n_dof_u_solved": summary["n_dof_u_solved"],
        "model": summary["model"],
        "h_scale": summary["h_scale"],
        "n_modes": summary["n_modes"],
        "modes_per_harmonic": run["modes_per_harmonic"],
        "workers": run["workers"],
        "solver": "pardiso (pipeline.core.linalg auto)",
        "load_average_1min": os.getloadavg()[0],
    }, prov)
