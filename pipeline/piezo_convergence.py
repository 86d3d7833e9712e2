"""Mesh convergence of the generalised coupling K² (eq 16) of the piezo wheel (issue 3, item 8).

Family: member h multiplies EVERY element size of params/piezo_mesh.toml
(bulk, tread, web, rim zone, patches, the bonded-face edges and their grading
distance; geometry.patches.mesh_sizes), so the members are geometrically
similar meshes. (An earlier family scaled only geometry/wheel.toml's sizes and
kept the patch size at min(t_p, h·size_tread) = t_p for h = 4..2: the patch and
the rim under it did not refine, and the successive differences did not shrink.)

For each h the short- and open-circuit problems are solved (one factorisation,
pipeline.piezo_fe.modes_short_open), by default on the cyclic sector of one
patch pair reduced exactly to harmonic m for the (m,0) twins (15 identical
sectors; pipeline.piezo_fe.cyclic_harmonic; 1/15 of the DOFs, so that the
family can be refined to h = 0.71), with ``--full`` on the whole ring, and
K² = (ω_D² − ω_E²)/ω_E² of (2,0) and (3,0) is recorded (twins averaged) with
the short-circuit frequencies and the twin split. The production factor is the
coarsest h from which each further refinement changes K² of both modes by
less than 2 % (the criterion of the issue). From the three finest members the
observed order p solves (K_1 − K_2)/(K_2 − K_3) = (h_1^p − h_2^p)/(h_2^p − h_3^p)
(error model K(h) = K_0 + C h^p), and the Richardson extrapolation
K_0 = K_3 + (K_3 − K_2)/((h_2/h_3)^p − 1) (Roache, Verification and Validation
in Computational Science and Engineering, 1998, §5.4) is reported with each
member's deviation from it (the remaining discretisation error).

Output: a JSON table (``results/piezo/convergence.json``).
"""

from __future__ import annotations

import argparse
import math
import resource
import time
from pathlib import Path

import numpy as np

from . import piezo_fe as pf
from . import piezo_material as pm
from . import shunt
from .cli import run
from .io import provenance, write_json

TWO_PI = 2 * math.pi


def k2_at(wp: dict, pz: dict, ms: dict, h_scale: float, k: int = 24) -> dict:
    """Return K², f_E, f_D and sizes for (2,0) and (3,0) at family member ``h_scale``."""
    from . import piezo

    t0 = time.perf_counter()
    geo, mesh, a, _ = piezo.build_model(wp, pz, ms, h_scale)
    sigma = -(TWO_PI * 20.0) ** 2
    sol = pf.modes_short_open(a, k, sigma)
    lam_s, phi_s = sol["short"]
    lam_o, phi_o = sol["open"]
    f_s = np.sqrt(np.abs(lam_s)) / TWO_PI
    f_o = np.sqrt(np.abs(lam_o)) / TWO_PI
    m_s, n_s, fam_s, _ = piezo.label_modes(mesh, geo, phi_s, f_s)
    labels = [(int(m), int(n), str(f)) for m, n, f in zip(m_s, n_s, fam_s, strict=True)]
    groups = piezo.group_labels(f_s, labels)
    j_open, _ = piezo.pair_open(phi_s, phi_o, a.M)
    out = {"h_scale": h_scale, "n_dof_u": int(a.n_u), "n_dof_phi": int(a.Kpp.shape[0])}
    out.update({f"size_{k}_m": v for k, v in geo["sizes"].items() if k != "rim_zone"})
    for m, n in piezo.TARGETS:
        idx = groups[(m, n, "axial")]
        k2 = [shunt.K2_from_frequencies(f_o[j_open[i]], f_s[i]) for i in idx]
        out[f"K2_{m}_{n}"] = float(np.mean(k2))
        out[f"f_short_hz_{m}_{n}"] = float(np.mean(f_s[idx]))
        out[f"twin_split_rel_{m}_{n}"] = float(np.ptp(f_s[idx]) / np.mean(f_s[idx]))
    out["wall_s"] = time.perf_counter() - t0
    return out


SCALES = (2.83, 2.0, 1.41, 1.0, 0.71)  # ratio √2 (cyclic sector; the finest: 87k DOF, 2.9 GB)


def k2_cyclic_at(wp: dict, pz: dict, ms: dict, h_scale: float, k: int = 4) -> dict:
    """Return K² and f_E of (2,0), (3,0) at member ``h_scale`` from the cyclic sector (exact).

    The sector of patch pair 00 (geometry.patches.build(sector=True)) reduced
    to cyclic harmonic m (pipeline.piezo_fe.cyclic_harmonic) has the (m,0)
    twins of the whole wheel as its lowest eigenvalue pair (checked against
    the full ring made of the 15 copies of the same sector mesh in
    tests/test_piezo_cyclic.py: identical K² to solver precision).
    """
    from . import piezo

    t0 = time.perf_counter()
    geo, _, a, _ = piezo.build_model(wp, pz, ms, h_scale, sector=True)
    n = int(pz["patches.count_per_side"])
    sigma = -(TWO_PI * 20.0) ** 2
    out = {"h_scale": h_scale, "n_dof_u": int(a.n_u) * n, "n_dof_phi": int(a.Kpp.shape[0]) * n,
           "n_dof_u_sector": int(a.n_u), "model": "cyclic sector"}
    out.update({f"size_{k}_m": v for k, v in geo["sizes"].items() if k != "rim_zone"})
    for m, nn in piezo.TARGETS:
        ac = pf.cyclic_harmonic(a, geo["cut_faces"]["master"], geo["cut_faces"]["slave"],
                                geo["sector_angle"], m)
        sol = pf.modes_short_open(ac, k, sigma)
        f_s = np.sqrt(sol["short"][0][:2]) / TWO_PI
        f_o = np.sqrt(sol["open"][0][:2]) / TWO_PI
        out[f"K2_{m}_{nn}"] = float(np.mean([shunt.K2_from_frequencies(o, s_)
                                             for o, s_ in zip(f_o, f_s, strict=True)]))
        out[f"f_short_hz_{m}_{nn}"] = float(np.mean(f_s))
        out[f"twin_split_rel_{m}_{nn}"] = float(np.ptp(f_s) / np.mean(f_s))
    out["wall_s"] = time.perf_counter() - t0
    return out


def main(wheel_toml, piezo_toml, output, scales=SCALES, mesh_toml=None, cyclic=True,
         production_h: float | None = None) -> dict:
    """Run the refinement study and write ``output`` (JSON).

    ``production_h``: also solve the full ring at this member (the stage's
    PIEZO_H) and report its K² and deviation from the extrapolated value.
    """
    from geometry import patches as gp
    from geometry import wheel

    from . import piezo

    mesh_toml = piezo.MESH_TOML if mesh_toml is None else mesh_toml
    wp = wheel.load_wheel(wheel_toml)
    pz = pm.load(piezo_toml)
    ms = gp.load_mesh(mesh_toml)
    rows = []
    for h in sorted(scales, reverse=True):
        rows.append(k2_cyclic_at(wp, pz, ms, h) if cyclic else k2_at(wp, pz, ms, h))
        rows[-1]["peak_rss_gb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024**2
        print(f"[piezo convergence] h = {h}: " + ", ".join(
            f"{k} = {v:.5g}" for k, v in rows[-1].items() if k.startswith(("K2", "n_dof"))),
            flush=True)
    res = summarise(rows)
    if production_h is not None:
        row = k2_at(wp, pz, ms, production_h)
        row["peak_rss_gb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024**2
        res["production_full_ring"] = row
        for key in ("K2_2_0", "K2_3_0"):
            if f"extrapolated_{key}" in res:
                k0 = res[f"extrapolated_{key}"]
                res[f"production_rel_dev_from_extrapolated_{key}"] = (row[key] - k0) / k0
    write_json(output, res,
               provenance([wheel_toml, piezo_toml, mesh_toml],
                                     {"scales": list(scales), "cyclic": cyclic}))
    return res


def summarise(rows: list[dict]) -> dict:
    """Return the convergence table: relative changes, observed order, production factor."""
    from .modal import richardson

    res: dict = {"rows": rows}
    h = [r["h_scale"] for r in rows]
    for m, n in ((2, 0), (3, 0)):
        key = f"K2_{m}_{n}"
        K = np.array([r[key] for r in rows])
        rel = np.abs(np.diff(K)) / np.abs(K[1:])
        res[f"rel_change_{key}"] = rel.tolist()
        res[f"finest_two_rel_diff_{key}"] = float(rel[-1])
        if len(K) >= 3:
            p, k0 = richardson(K.tolist(), h)
            if math.isfinite(p):
                res[f"observed_order_{key}"] = p
                res[f"extrapolated_{key}"] = k0
                res[f"rel_dev_from_extrapolated_{key}"] = ((K - k0) / k0).tolist()
    # production: the coarsest h from which every further refinement changes K² of both
    # modes by less than 2 % (None when the finest pair still differs by more)
    small = [all(abs(rows[i][k] - rows[i - 1][k]) / abs(rows[i][k]) < 0.02
                 for k in ("K2_2_0", "K2_3_0")) for i in range(1, len(rows))]
    prod = None
    for i in range(len(small)):
        if all(small[i:]):
            prod = rows[i]["h_scale"]
            break
    res["production_h_scale"] = prod
    res["criterion"] = ("coarsest h from which each further refinement changes K2 of (2,0) and "
                       "(3,0) by < 2 %")
    return res


def cli(argv: list[str] | None = None) -> dict:
    """Command line: ``python -m pipeline.piezo_convergence WHEEL PIEZO -o OUT [--scales ...]``."""
    ap = argparse.ArgumentParser(prog="python -m pipeline.piezo_convergence")
    ap.add_argument("wheel")
    ap.add_argument("piezo")
    ap.add_argument("-o", "--output", required=True)
    ap.add_argument("--scales", type=float, nargs="+", default=list(SCALES))
    ap.add_argument("--mesh", default=None, help="params/piezo_mesh.toml (sizes at h = 1)")
    ap.add_argument("--full", action="store_true",
                    help="solve the full ring instead of the cyclic sector (slow)")
    ap.add_argument("--production-h", type=float, default=None,
                    help="also solve the full ring at this member (PIEZO_H)")
    a = ap.parse_args(argv)
    return main(a.wheel, a.piezo, Path(a.output), tuple(a.scales), a.mesh, cyclic=not a.full,
                production_h=a.production_h)


if __name__ == "__main__":
    raise SystemExit(run(cli))
