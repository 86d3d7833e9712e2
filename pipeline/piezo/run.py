"""Action ``piezo run``: the piezo-shunted wheel (paper §2.6, §3, eq 13-17, Tables 5-8).

Steps: read and check the parameters (material and patch layout before any
mesh); mesh and assemble (pipeline.piezo.model); the short- and open-circuit
solves, cyclic sector by default (pipeline.piezo.solve); K², polarity,
capacitances and shunt design (pipeline.piezo.design); the shunted receptances
and Table 8 by the reduced model, and the full-FE check (pipeline.piezo.response);
the result files (pipeline.piezo.outputs). Figures are separate actions
(fig07, fig08, fig12) reading these files.

Inputs: geometry/wheel.toml, params/piezo.toml, params/piezo_mesh.toml (member
``--h-scale`` of its size family). Output: ``--out`` = ``results/piezo/coupling.npz``;
``response.npz``, ``tables.json`` beside it and ``summary.json`` in
``results/piezo/``.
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
from pipeline.core.errors import ParameterError
from pipeline.core.io import provenance, write_npz
from pipeline.core.progress import PeakMemory, Progress
from pipeline.modal.damping import damping_ratios
from pipeline.piezo import design, outputs, response
from pipeline.piezo import material as pm
from pipeline.piezo.model import MESH_TOML, build_model, group_labels
from pipeline.piezo.paper import paper_tables
from pipeline.piezo.solve import SIGMA, frequencies_hz, model_cyclic, model_full

TWO_PI = 2 * math.pi


def _solve(wp, pz, ms, opts: dict) -> dict:
    """Mesh, assemble and solve; return the model, the solved ring, timings and memory."""
    cyclic = opts["cyclic"]
    with Progress("piezo: mesh + assemble"):
        t0 = time.perf_counter()
        geo, mesh, a, mat = build_model(wp, pz, ms, opts["h_scale"], opts["d31_source"],
                                        sector=cyclic)
        t_build = time.perf_counter() - t0
    with Progress("piezo: short + open eigenproblems" + (" (cyclic harmonics)" if cyclic else "")
                  ) as prog, PeakMemory() as mem:
        t0 = time.perf_counter()
        if cyclic:
            ring, labels, full_fe = model_cyclic(a, geo, mesh, opts["modes_per_harmonic"], SIGMA,
                                                 prog, opts["workers"])
        else:
            ring, labels, full_fe = model_full(a, geo, mesh, opts["n_modes"], SIGMA)
        t_solve = time.perf_counter() - t0
    # peak of the process tree (the forked harmonic workers included), and of this process
    rss_gb = max(mem.peak_gb, resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024 / 1e9)
    if ring.f_complete_hz < opts["fmax_K_hz"]:
        raise ParameterError(
            f"the computed modes are complete only up to {ring.f_complete_hz:.0f} Hz, below "
            f"fmax_K_hz = {opts['fmax_K_hz']:.0f} Hz: raise --modes-per-harmonic (or --modes)")
    return {"geo": geo, "a": a, "mat": mat, "ring": ring, "labels": labels, "full_fe": full_fe,
            "t_build": t_build, "t_solve": t_solve, "rss_gb": rss_gb}


def _model_summary(s: dict, f_s: np.ndarray, opts: dict, d31_source: str) -> dict:
    """Return the summary entries that describe the model and its size."""
    ring, a, geo, cyclic = s["ring"], s["a"], s["geo"], opts["cyclic"]
    n_c = ring.CS.shape[0]
    summary = {
        "model": "cyclic sector (exact harmonics)" if cyclic else "full ring",
        "n_dof_u": int(ring.n_dof_u),  # of the whole ring
        "n_dof_phi": int(a.Kpp.shape[0]) * (n_c if cyclic else 1),  # φ lies inside the patches
        "n_dof_u_solved": int(a.n_u),  # per eigenproblem (complex for 0 < k < N/2)
        "n_circuits": n_c,
        "h_scale": opts["h_scale"],
        "n_modes": len(ring.lam_s),  # retained (cyclic: complete below f_complete_hz)
        "d31_source": d31_source,
        "f_max_computed_hz": float(f_s[-1]),
        "f_complete_hz": ring.f_complete_hz,
    }
    summary.update({f"mesh_{k}_size_m": v for k, v in geo["sizes"].items()
                    if k not in ("rim_zone", "edge_zone")})
    return summary


def _write(out: Path, s: dict, summary: dict, res: dict, opts: dict, inputs: list,
           full_fe_points: int, pz: dict, bench, t_start: float) -> None:
    """Write the result files (pipeline.piezo.outputs) and, if asked, the bench record."""
    cyclic = opts["cyclic"]
    params_used = {
        "cyclic": cyclic,
        "h_scale": opts["h_scale"],
        "n_modes": None if cyclic else opts["n_modes"],
        "modes_per_harmonic": opts["modes_per_harmonic"] if cyclic else None,
        "fmax_K_hz": opts["fmax_K_hz"],
        "d31_source": pz["material.d31_source"],
        "full_fe_points": full_fe_points,
    }
    prov = provenance(inputs, params_used)
    outputs.write_coupling(out, res["ring"], res["f_s"], res["f_o"], s["labels"], res["C_eff"],
                           res["theta_c"], prov)
    write_npz(out.with_name("response.npz"), res["response"], prov)
    summary["piezo_build_s"] = s["t_build"]
    summary["piezo_solve_s"] = s["t_solve"]
    summary["piezo_wall_s_total"] = time.perf_counter() - t_start
    outputs.write_stage_summary(out, summary, prov)
    outputs.write_tables(out.with_name("tables.json"), summary, res["table8"], res["kdata"],
                         res["curves"], res["layout"], prov)
    if bench is not None:
        outputs.write_bench(bench, summary, {
            "t_solve": s["t_solve"], "t_build": s["t_build"], "rss_gb": s["rss_gb"],
            "modes_per_harmonic": opts["modes_per_harmonic"] if cyclic else None,
            "workers": opts["workers"] if cyclic else 1}, prov)


def stage(wheel_toml: str | Path, piezo_toml: str | Path, output: str | Path,
          h_scale: float = 1.0, n_modes: int = 45, fmax_K_hz: float = 3000.0,
          d31_source: str | None = None, full_fe_points: int = 5,
          bench: str | Path | None = None, mesh_toml: str | Path = MESH_TOML,
          cyclic: bool = True, modes_per_harmonic: int = 5, workers: int = 2) -> dict:
    """Run the stage; ``output`` is ``results/piezo/coupling.npz``. Returns the summary.

    ``mesh_toml``: the mesh-size family (params/piezo_mesh.toml), member ``h_scale``.
    ``cyclic``: solve the sector of one patch pair harmonic by harmonic
    (pipeline.piezo.cyclic; exact for the 15 identical pairs, 1/15 of the
    dofs per solve), ``modes_per_harmonic`` elastic modes each (plus the
    rigid-body modes), ``workers`` harmonics at a time; else the whole ring
    with ``n_modes`` modes. ``bench``: also write the bench record there.
    """
    t_start = time.perf_counter()
    wp = wheel.load_wheel(wheel_toml)
    pz = pm.load(piezo_toml)
    ms = gp.load_mesh(mesh_toml)
    if d31_source is not None:
        pz["material.d31_source"] = d31_source
    mat0 = pm.from_params(pz)  # validates the material before meshing
    out = Path(output)
    flat = wheel.flat_faces(wp)
    layout_all = gp.layout(pz, flat)  # layout errors before any gmsh call
    opts = {"h_scale": h_scale, "d31_source": d31_source, "cyclic": cyclic, "n_modes": n_modes,
            "modes_per_harmonic": modes_per_harmonic, "workers": workers,
            "fmax_K_hz": fmax_K_hz}
    s = _solve(wp, pz, ms, opts)
    ring = s["ring"]
    f_s, f_o = frequencies_hz(ring.lam_s), frequencies_hz(ring.lam_o)
    m_s, n_s, fam_s, _ = s["labels"]
    lab_s = [(int(m), int(n), str(fm)) for m, n, fm in zip(m_s, n_s, fam_s, strict=True)]
    C_eff = design.effective_capacitance(ring.C_free, ring.Theta, ring.lam_s, SIGMA)
    summary = _model_summary(s, f_s, opts, pz["material.d31_source"])
    kdata, k2_entries = design.k2_table(ring, group_labels(f_s, lab_s), f_s, f_o, C_eff,
                                        fmax_K_hz)
    summary.update(k2_entries)
    summary.update(design.polarity(ring, kdata, pz["circuits.back_polarity"]))
    summary.update(design.capacitances(ring.CS, C_eff, ring.C_free, s["mat"], layout_all,
                                       pz["patches.thickness_m"]))
    summary.update(design.shunt_design(summary["C_eff_circuit_F"], kdata, s["mat"].k31_sq,
                                       paper_tables()))
    model = response.ReducedModel(ring, C_eff, damping_ratios(n_s, fam_s))
    theta_c = np.array([p.theta_c for p in layout_all if p.side == "front"])
    entries, table8, resp_arrays, curves = response.table8(model, kdata, summary, theta_c)
    summary.update(entries)
    t_full = 0.0
    if full_fe_points > 0:
        with Progress("piezo: full FE shunted receptance"):
            t0 = time.perf_counter()
            entries, arrays = response.full_fe_check(model, curves, kdata, s["full_fe"],
                                                     full_fe_points)
            summary.update(entries)
            resp_arrays.update(arrays)
            t_full = time.perf_counter() - t0
    summary["piezo_full_fe_s"] = t_full
    summary["k31_sq_material"] = mat0.k31_sq
    _write(out, s, summary, {"ring": ring, "f_s": f_s, "f_o": f_o, "C_eff": C_eff,
                             "theta_c": theta_c, "table8": table8, "kdata": kdata,
                             "curves": curves, "response": resp_arrays,
                             "layout": outputs.layout_table(layout_all, flat)},
           opts, [wheel_toml, piezo_toml, mesh_toml], full_fe_points, pz, bench, t_start)
    return summary


def add_solve_arguments(ap: argparse.ArgumentParser) -> None:
    """Add the model and solver options shared by ``run`` and ``bench``."""
    ap.add_argument("--wheel", default="geometry/wheel.toml", help="geometry/wheel.toml")
    ap.add_argument("--piezo", default="params/piezo.toml", help="params/piezo.toml")
    ap.add_argument("--mesh", default=str(MESH_TOML), help="params/piezo_mesh.toml (h = 1 sizes)")
    ap.add_argument("--h-scale", type=float, default=1.0,
                    help="member of the mesh-size family: factor on every size of --mesh")
    ap.add_argument("--full-ring", action="store_true",
                    help="solve the whole ring instead of the cyclic sector (same answers, slower)")
    ap.add_argument("--modes", type=int, default=45,
                    help="number of modes per condition (--full-ring)")
    ap.add_argument("--modes-per-harmonic", type=int, default=5,
                    help="elastic modes per cyclic harmonic and condition")
    ap.add_argument("--workers", type=int, default=2,
                    help="cyclic harmonics solved at a time in forked processes")
    ap.add_argument("--d31", choices=("paper", "dataset"), default=None, help="override d31_source")


def check_solve_arguments(a: argparse.Namespace) -> None:
    """Raise ParameterError for option values the solve cannot use."""
    if a.h_scale <= 0 or a.modes < 10 or a.modes_per_harmonic < 2 or a.workers < 1:
        raise ParameterError("--h-scale must be positive, --modes at least 10, "
                             "--modes-per-harmonic at least 2 and --workers at least 1")


def add_arguments(ap: argparse.ArgumentParser) -> None:
    """Options of ``python -m pipeline piezo run``."""
    add_solve_arguments(ap)
    ap.add_argument("--full-fe-points", type=int, default=5,
                    help="full-FE frequencies per mode (0: skip)")
    ap.add_argument("--out", required=True,
                    help="the file results/piezo/coupling.npz (response.npz and tables.json "
                         "are written beside it, summary.json in its folder's parent's piezo/)")


def main(args: argparse.Namespace) -> None:
    """Run the piezo stage."""
    check_solve_arguments(args)
    stage(args.wheel, args.piezo, args.out, h_scale=args.h_scale, n_modes=args.modes,
          d31_source=args.d31, full_fe_points=args.full_fe_points, mesh_toml=args.mesh,
          cyclic=not args.full_ring, modes_per_harmonic=args.modes_per_harmonic,
          workers=args.workers)
