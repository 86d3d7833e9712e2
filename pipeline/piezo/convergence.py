"""Action ``piezo convergence``: mesh convergence of the generalised coupling K² (eq 16).

Family: member h multiplies EVERY element size of params/piezo_mesh.toml
(bulk, tread, web, rim zone, patches, the bonded-face edges and their grading
distance; geometry.patches.mesh_sizes), so the members are geometrically
similar meshes (scaling only some sizes would leave the patch and the rim under
it unrefined, and the successive differences would not shrink).

For each h the short- and open-circuit problems are solved (one factorisation,
pipeline.piezo.fe.modes_short_open), by default on the cyclic sector of one
patch pair reduced exactly to harmonic m for the (m,0) twins (15 identical
sectors; pipeline.piezo.harmonic.cyclic_harmonic; 1/15 of the DOFs, so that the
family can be refined to h = 0.5), with ``--full`` on the whole ring, and
K² = (ω_D² − ω_E²)/ω_E² of (2,0) and (3,0) is recorded (twins averaged) with
the short-circuit frequencies. The production factor is the coarsest h from
which each further refinement changes K² of both modes by less than 2 %; the
stage (mk/piezo.mk, ``piezo run``) solves the very sector mesh of its member
PIEZO_H. The observed order p solves
(K_1 − K_2)/(K_2 − K_3) = (h_1^p − h_2^p)/(h_2^p − h_3^p) (error model
K(h) = K_0 + C h^p) for the three finest members and for every triple of
consecutive or ratio-2 members, with the Richardson extrapolation
K_0 = K_3 + (K_3 − K_2)/((h_2/h_3)^p − 1) (Roache, Verification and Validation
in Computational Science and Engineering, 1998, §5.4). ``asymptotic_*`` is
true only if the finest triple's order is at least 0.5 and within 25 % of the
next coarser triple's; otherwise no asymptotic order has been reached and no
extrapolated value (which would be no error estimate) is written.

Independent check (:data:`GRADED`): the bonded-face edges are lines of a
steel/PZT bimaterial corner with a singular strain and charge field; a mesh
graded toward them (size ∝ distance) removes much of that error. With
``--edge-sizes`` the production member is solved again with only those edges
refined (:func:`edge_refined`). K² keeps falling as the edges are refined, so
these members bound from below how far the production K² is from the converged
one; they give no converged value. (The singularity belongs to the idealised
perfect bond of zero thickness: an adhesive layer of finite stiffness would
remove it.)

Second check (:data:`SIMILAR`): every size finer than the stage's (the bulk,
tread, web, rim and patches too, which matter as much as the edges), the
edges graded at 1 mm per mm over a FIXED distance :data:`SIMILAR_ZONE_M`
(the base family scales that distance with h, so its graded zone shrinks as it
is refined). Its member h has h times member 1's size in the patches, around
their edges and in the rim and web (only the short transitions between two
sizes, one bulk size long, scale with h as in the base family), so its steps
show how K² converges when everything near the patches is refined together;
the summary gives its orders by triple and whether they agree
(``asymptotic_*``), like the base family's.

Output: ``--out``, a JSON table (``results/piezo/convergence.json``).
"""

from __future__ import annotations

import argparse
import math
import resource
import time
from pathlib import Path

import numpy as np

from geometry import patches as gp
from geometry import wheel
from pipeline.core.io import provenance, write_json
from pipeline.modal.richardson import richardson
from pipeline.piezo import fe as pf
from pipeline.piezo import material as pm
from pipeline.piezo import model as piezo
from pipeline.piezo import shunt
from pipeline.piezo.design import TARGETS
from pipeline.piezo.harmonic import cyclic_harmonic

TWO_PI = 2 * math.pi


def k2_at(wp: dict, pz: dict, ms: dict, h_scale: float, k: int = 24) -> dict:
    """Return K², f_E, f_D and sizes for (2,0) and (3,0) at family member ``h_scale``."""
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
    for m, n in TARGETS:
        idx = groups[(m, n, "axial")]
        k2 = [shunt.K2_from_frequencies(f_o[j_open[i]], f_s[i]) for i in idx]
        out[f"K2_{m}_{n}"] = float(np.mean(k2))
        out[f"f_short_hz_{m}_{n}"] = float(np.mean(f_s[idx]))
        out[f"twin_split_rel_{m}_{n}"] = float(np.ptp(f_s[idx]) / np.mean(f_s[idx]))
    out["wall_s"] = time.perf_counter() - t0
    return out


SCALES = (2.83, 2.0, 1.41, 1.0, 0.71, 0.5)  # ratio √2 (cyclic sector)


def k2_cyclic_at(wp: dict, pz: dict, ms: dict, h_scale: float, k: int = 2) -> dict:
    """Return K² and f_E of (2,0), (3,0) at member ``h_scale`` from the cyclic sector (exact).

    The sector of patch pair 00 (geometry.patches.build(sector=True)) reduced
    to cyclic harmonic m (pipeline.piezo.harmonic.cyclic_harmonic) has the (m,0)
    twins of the whole wheel as its lowest (complex) mode (checked against
    the full ring made of the 15 copies of the same sector mesh in
    tests/test_piezo_ring.py: identical K² to solver precision).
    """
    t0 = time.perf_counter()
    geo, _, a, _ = piezo.build_model(wp, pz, ms, h_scale, sector=True)
    n = int(pz["patches.count_per_side"])
    sigma = -(TWO_PI * 20.0) ** 2
    out = {"h_scale": h_scale, "n_dof_phi": int(a.Kpp.shape[0]) * n,
           "n_dof_u_sector": int(a.n_u), "model": "cyclic sector"}
    out.update({f"size_{k}_m": v for k, v in geo["sizes"].items() if k != "rim_zone"})
    for m, nn in TARGETS:
        ac = cyclic_harmonic(a, geo["cut_faces"]["master"], geo["cut_faces"]["slave"],
                                geo["sector_angle"], m)
        out["n_dof_u"] = n * ac.T.shape[1]  # the whole ring's (copies less shared planes)
        sol = pf.modes_short_open(ac, k, sigma)
        f_s = float(np.sqrt(sol["short"][0][0])) / TWO_PI
        f_o = float(np.sqrt(sol["open"][0][0])) / TWO_PI
        out[f"K2_{m}_{nn}"] = float(shunt.K2_from_frequencies(f_o, f_s))
        out[f"f_short_hz_{m}_{nn}"] = f_s
    out["wall_s"] = time.perf_counter() - t0
    return out


#: independent check family: the same sizes, but the bonded-face edges graded over a wide
#: zone, size = 1 mm·h at the edge growing at slope (bulk − edge)/zone = 0.4 (element size
#: about 0.4 × the distance from the edge: a mesh graded toward an edge singularity,
#: Szabó & Babuška, Finite Element Analysis, Wiley 1991), so that the singular steel/PZT
#: corner field limits the convergence of K² less (module card: it still does)
GRADED = {"mesh.edge_size_m": 0.001, "mesh.edge_zone_m": 0.0975}
#: members of the graded family that `make convergence` solves: from member 1.0 on, each
#: costs minutes and about half of a 24 GB machine's memory (--graded-scales adds them)
GRADED_SCALES = (2.0, 1.41)
#: growth of the element size away from the bonded-face edges in the graded meshes (m/m)
GRADING_SLOPE = 0.4


#: second check family (module card): sizes at h = 1 (m), each finer than the stage's
SIMILAR = {"mesh.bulk_size_m": 0.025, "mesh.tread_size_m": 0.008, "mesh.web_size_m": 0.012,
           "mesh.rim_size_m": 0.012, "mesh.patch_size_m": 0.006, "mesh.edge_size_m": 0.0015}
#: its grading distance from the bonded-face edges (m), the same for every member: the size
#: grows from the edge size to the bulk size over it (1 mm per mm at h = 1, h mm per mm at h)
SIMILAR_ZONE_M = 0.0235
#: members that `make convergence` solves (about a minute together); member 1.0 takes about
#: 2 minutes and 5 GB, member 0.71 about 6 minutes and 12 GB (--similar-scales adds them)
SIMILAR_SCALES = (2.83, 2.0, 1.41)


def similar_member(ms: dict, h_scale: float) -> dict:
    """Return the sizes of :data:`SIMILAR`'s member ``h_scale`` (to be meshed at ``h_scale``).

    geometry.patches.mesh_sizes multiplies every entry by h, the grading distance
    too; it is divided by h here so that it stays :data:`SIMILAR_ZONE_M`.
    """
    return {**ms, **SIMILAR, "mesh.edge_zone_m": SIMILAR_ZONE_M / h_scale}


def edge_refined(ms: dict, edge_m: float) -> dict:
    """Return the sizes ``ms`` with the bonded-face edges refined to ``edge_m``.

    The size grows at :data:`GRADING_SLOPE` from the edges up to the bulk size;
    every other size is that of ``ms``.
    """
    return {**ms, "mesh.edge_size_m": edge_m,
            "mesh.edge_zone_m": (ms["mesh.bulk_size_m"] - edge_m) / GRADING_SLOPE}


def study(wheel_toml, piezo_toml, output, scales=SCALES, mesh_toml=None, cyclic=True,
         production_h: float | None = None, graded_scales=GRADED_SCALES,
         edge_sizes=(), similar_scales=SIMILAR_SCALES) -> dict:
    """Run the refinement study and write ``output`` (JSON).

    ``production_h``: the stage's member (PIEZO_H): its K² (the very mesh the
    stage solves) and its deviation from the extrapolated value and from the
    graded check family (:data:`GRADED`, members ``graded_scales``).
    ``edge_sizes`` (m, at h = 1 like every size of the family): the production
    member with only its bonded-face edges refined (:func:`edge_refined`), finest
    last: how much of the production K²'s error sits at the singular edges.
    ``similar_scales``: members of the second check family (:func:`similar_member`).
    """
    mesh_toml = piezo.MESH_TOML if mesh_toml is None else mesh_toml
    wp = wheel.load_wheel(wheel_toml)
    pz = pm.load(piezo_toml)
    ms = gp.load_mesh(mesh_toml)
    rows = _solve([(f"h = {h}", ms, h) for h in sorted(scales, reverse=True)], wp, pz, cyclic)
    res = summarise(rows)
    if production_h is not None:
        # the stage (mk/piezo.mk, --cyclic) solves this very sector mesh: its K² is this row's
        row = next((r for r in rows if abs(r["h_scale"] - production_h) < 1e-12), None)
        if row is None:
            row = _solve([(f"h = {production_h}", ms, production_h)], wp, pz, cyclic)[0]
        res["production"] = row
        res["production_h_stage"] = production_h
        for key in ("K2_2_0", "K2_3_0"):
            if f"extrapolated_{key}" in res:
                k0 = res[f"extrapolated_{key}"]
                res[f"production_rel_dev_from_extrapolated_{key}"] = (row[key] - k0) / k0
    if graded_scales and cyclic:
        grows = _solve([(f"graded h = {h}", {**ms, **GRADED}, h)
                        for h in sorted(graded_scales, reverse=True)], wp, pz)
        res["graded_check"] = {"sizes_changed": GRADED, **summarise(grows)}
        _deviation(res, grows, "graded_finest")
    if similar_scales and cyclic:
        srows = _solve([(f"similar h = {h}", similar_member(ms, h), h)
                        for h in sorted(similar_scales, reverse=True)], wp, pz)
        res["similar_check"] = {"sizes_at_h1": SIMILAR, "edge_zone_m": SIMILAR_ZONE_M,
                                **summarise(srows)}
        _deviation(res, srows, "similar_finest")
    if edge_sizes and cyclic and "production" in res:
        erows = _solve([(f"edges {e * production_h * 1e3:g} mm", edge_refined(ms, e),
                         production_h) for e in edge_sizes], wp, pz)
        res["edge_refinement"] = {"h_scale": production_h, "grading_slope": GRADING_SLOPE,
                                  "edge_sizes_m": list(edge_sizes), "rows": erows}
        _deviation(res, erows, "finest_edges")
    write_json(output, res,
               provenance([wheel_toml, piezo_toml, mesh_toml],
                          {"scales": list(scales), "cyclic": cyclic,
                           "edge_sizes_m": list(edge_sizes),
                           "graded_scales": list(graded_scales),
                           "similar_scales": list(similar_scales)}))
    return res


def _solve(members: list[tuple[str, dict, float]], wp: dict, pz: dict,
           cyclic: bool = True) -> list[dict]:
    """Rows of K² for each (label, mesh sizes, h) member, with the peak memory so far."""
    rows = []
    for label, sizes, h in members:
        rows.append(k2_cyclic_at(wp, pz, sizes, h) if cyclic else k2_at(wp, pz, sizes, h))
        rows[-1]["peak_rss_gb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024**2
        print(f"[piezo convergence] {label}: " + ", ".join(
            f"{k} = {v:.5g}" for k, v in rows[-1].items() if k.startswith(("K2", "n_dof"))),
            flush=True)
    return rows


def _deviation(res: dict, rows: list[dict], name: str) -> None:
    """Add the production K²'s relative deviation from the last (finest) of ``rows``."""
    if "production" in res:
        for key in ("K2_2_0", "K2_3_0"):
            k = rows[-1][key]
            res[f"production_rel_dev_from_{name}_{key}"] = (res["production"][key] - k) / k


def summarise(rows: list[dict]) -> dict:
    """Return the convergence table: relative changes, observed order, production factor."""
    res: dict = {"rows": rows}
    h = [r["h_scale"] for r in rows]
    for m, n in ((2, 0), (3, 0)):
        key = f"K2_{m}_{n}"
        K = np.array([r[key] for r in rows])
        rel = np.abs(np.diff(K)) / np.abs(K[1:])
        res[f"rel_change_{key}"] = rel.tolist()
        if rel.size:
            res[f"finest_two_rel_diff_{key}"] = float(rel[-1])
        if len(K) >= 3:
            p, k0 = richardson(K.tolist(), h)
            p_prev = richardson(K[:-1].tolist(), h[:-1])[0] if len(K) >= 4 else p
            # asymptotic only if the finest triple's order is credible (≥ 0.5) and agrees
            # with the next coarser triple's within 25 %; else K0 is no error estimate
            asym = bool(math.isfinite(p) and math.isfinite(p_prev) and p >= 0.5
                        and abs(p - p_prev) <= 0.25 * p)
            res[f"asymptotic_{key}"] = asym
            if math.isfinite(p):
                res[f"observed_order_{key}"] = p
            if asym:
                res[f"extrapolated_{key}"] = k0
                res[f"rel_dev_from_extrapolated_{key}"] = ((K - k0) / k0).tolist()
            # every triple of consecutive members, and every ratio-2 triple (h, h/2, h/4
            # within 2 %): the order is only meaningful if these agree
            trip = {}
            for i in range(len(K) - 2):
                for j in range(i + 1, len(K) - 1):
                    for m in range(j + 1, len(K)):
                        hh = (h[i], h[j], h[m])
                        consecutive = (j == i + 1 and m == j + 1)
                        ratio2 = (abs(hh[0] / hh[1] - 2) < 0.04 and abs(hh[1] / hh[2] - 2) < 0.04)
                        if consecutive or ratio2:
                            pp, kk = richardson([K[i], K[j], K[m]], list(hh))
                            trip[",".join(f"{x:g}" for x in hh)] = {
                                "order": pp if math.isfinite(pp) else None,
                                "extrapolated": kk if math.isfinite(pp) else None}
            res[f"orders_by_triple_{key}"] = trip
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


def add_arguments(ap: argparse.ArgumentParser) -> None:
    """Options of ``python -m pipeline piezo convergence``."""
    ap.add_argument("--wheel", default="geometry/wheel.toml", help="geometry/wheel.toml")
    ap.add_argument("--piezo", default="params/piezo.toml", help="params/piezo.toml")
    ap.add_argument("--mesh", default=None, help="params/piezo_mesh.toml (sizes at h = 1)")
    ap.add_argument("--scales", type=float, nargs="+", default=list(SCALES),
                    help="members of the mesh-size family to solve")
    ap.add_argument("--full", action="store_true",
                    help="solve the full ring instead of the cyclic sector (slow)")
    ap.add_argument("--production-h", type=float, default=None,
                    help="the stage's member (PIEZO_H): its K2 and deviations")
    ap.add_argument("--graded-scales", type=float, nargs="*", default=list(GRADED_SCALES),
                    help="members of the edge-graded check family (none: skip)")
    ap.add_argument("--similar-scales", type=float, nargs="*", default=list(SIMILAR_SCALES),
                    help="members of the second check family, every size finer and the edges "
                         "graded over a fixed distance (none: skip; member 1.0 takes about "
                         "5 GB, 0.71 about 12 GB)")
    ap.add_argument("--edge-sizes", type=float, nargs="*", default=[],
                    help="bonded-face edge sizes (m, at h = 1: the member's h multiplies "
                         "them), finest last, at the production member with everything else "
                         "unchanged (needs --production-h; memory grows fast: at h = 1, "
                         "1 mm takes about 11 GB and 0.5 mm about 22 GB)")
    ap.add_argument("--out", required=True, help="the file results/piezo/convergence.json")


def main(args: argparse.Namespace) -> None:
    """Run the refinement study."""
    study(args.wheel, args.piezo, Path(args.out), tuple(args.scales), args.mesh,
          cyclic=not args.full, production_h=args.production_h,
          graded_scales=tuple(args.graded_scales), edge_sizes=tuple(args.edge_sizes),
          similar_scales=tuple(args.similar_scales))
