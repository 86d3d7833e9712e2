"""Action ``modal bench-worker``: one timed task of the modal benchmark, in its own process.

Card
----
Run by ``modal bench`` (pipeline.modal.bench) as a subprocess, so that the
peak resident memory (``resource.getrusage(RUSAGE_SELF).ru_maxrss``) belongs
to one task only. Tasks (positional ``task``):

``axisym``   the axisymmetric free wheelset to ``fmax`` (all harmonics) on its
             section mesh: assembly + every harmonic's factorisation and
             Lanczos (pipeline.modal.axisym_solve.solve_variant), wall time;
             with two harmonics at a time in two worker processes
             (``axisym_wall_s``, the production default) and serial
             (``axisym_serial_wall_s``, same modes checked).
``assembly`` the 3D stiffness with ``pipeline.core.forms.elastic_stiffness`` at
             quadrature degree 2 and 4, and the component-block assembly used
             in production (pipeline.modal.solid_model.assemble).
``solve``    the 3D free wheel to ``fmax`` with one sparse solver
             (``pardiso`` or ``superlu``): load, assembly, factorisation of
             K − σM, block shift-invert Krylov to ``fmax``, classification;
             with ``--arpack`` also ARPACK (single-vector Lanczos) on the same
             factor, the alternative the block method replaced.

Output (``--out``): the task's record as plain JSON.
"""

from __future__ import annotations

import argparse
import json
import resource
import time
from pathlib import Path

import numpy as np
from skfem import Basis, ElementTetP2, ElementVector

from pipeline.core import linalg, materials
from pipeline.core.forms import elastic_stiffness
from pipeline.modal.axisym_model import build_model, load_section
from pipeline.modal.axisym_solve import solve_variant
from pipeline.modal.solid3d import run_case
from pipeline.modal.solid_model import assemble, load_solid


def _peak_rss_gb() -> float:
    """Peak resident set size of this process (GB; Linux reports ru_maxrss in KiB)."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024 / 1e9


def work_axisym(section: str, fmax_hz: float) -> dict:
    """Time the axisymmetric model of ``section`` (free) to ``fmax_hz``."""
    t0 = time.perf_counter()
    steel = materials.solid("wheel_steel")
    sec = load_section(section)
    model = build_model(sec, steel.E, steel.nu, steel.rho, order=2)
    t1 = time.perf_counter()
    # production: two harmonics at a time in worker processes (modal run --workers 2)
    var = solve_variant(model, "free", f_max_hz=fmax_hz, solver="auto", workers=2)
    t2 = time.perf_counter()
    var1 = solve_variant(model, "free", f_max_hz=fmax_hz, solver="auto", workers=1)
    t3 = time.perf_counter()
    same = var1.f_hz.size == var.f_hz.size and bool(np.allclose(var1.f_hz, var.f_hz, rtol=1e-8))
    return {"axisym_wall_s": t2 - t0, "axisym_assembly_s": t1 - t0, "axisym_solve_s": t2 - t1,
            "axisym_serial_wall_s": (t1 - t0) + (t3 - t2),
            "axisym_serial_same_modes": same,
            "axisym_ndof_per_harmonic": int(model.ndof), "axisym_n_modes": int(var.f_hz.size),
            "axisym_m_max": int(var.m_max), "axisym_peak_rss_gb": _peak_rss_gb()}


def work_assembly(mesh: str) -> dict:
    """Time the 3D stiffness assembly: forms at quadrature degree 2 and 4, and blocks."""
    steel = materials.solid("wheel_steel")
    s3 = load_solid(mesh)
    out = {}
    for q in (2, 4):
        t0 = time.perf_counter()
        b = Basis(s3.mesh, ElementVector(ElementTetP2()), intorder=q)
        elastic_stiffness(steel.lam, steel.mu).assemble(b)
        out[f"assembly_stiffness_forms_q{q}_s"] = time.perf_counter() - t0
        del b
    _, K, _, t = assemble(s3.mesh, steel, intorder=2, method="blocks")
    out["assembly_stiffness_blocks_q2_s"] = t["assembly_stiffness_s"]
    out["assembly_mass_blocks_q4_s"] = t["assembly_mass_s"]
    out["assembly_dofs"] = int(K.shape[0])
    return out


def work_solve(mesh: str, solver: str, fmax_hz: float, arpack: bool) -> dict:
    """Solve the 3D free wheel to ``fmax_hz`` with ``solver``; return timings and peak RSS."""
    t0 = time.perf_counter()
    steel = materials.solid("wheel_steel")
    s3 = load_solid(mesh)
    t_load = time.perf_counter() - t0
    c = run_case(s3, steel, fmax_hz, "free", solver, m_max=16, n_theta=48, keep_matrices=arpack)
    wall = time.perf_counter() - t0
    tm = c["timings"]
    out = {"wall_s": wall, "load_s": t_load, "dofs": c["n_dof"],
           "n_modes": int(c["f_hz"].size), "n_rigid": int((c["family"] == "rigid").sum()),
           "peak_rss_gb": _peak_rss_gb(), "f_hz": c["f_hz"].tolist(), **tm}
    if arpack:
        K, M = c["K"], c["M"]
        del c
        sigma = -(2 * np.pi * 100.0) ** 2
        t1 = time.perf_counter()
        solve = linalg.factorize((K - sigma * M).tocsr(), solver, spd=True)
        t2 = time.perf_counter()
        lam, _ = linalg.eigh_shift_invert(K, M, out["n_modes"], sigma, solve=solve)
        out["arpack_factorisation_s"] = t2 - t1
        out["arpack_lanczos_s"] = time.perf_counter() - t2
        f = np.sign(lam) * np.sqrt(np.abs(lam)) / (2 * np.pi)
        el = np.asarray(out["f_hz"]) > 1.0
        fb = np.asarray(out["f_hz"])
        out["arpack_vs_block_max_rel_diff"] = float(np.max(np.abs(f[el] - fb[el]) / fb[el]))
    return out


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``modal bench-worker``."""
    parser.add_argument("task", choices=["axisym", "assembly", "solve"])
    parser.add_argument("--out", required=True, help="output JSON file (the task's record)")
    parser.add_argument("--section", help="section mesh (axisym)")
    parser.add_argument("--mesh", help="3D mesh (assembly, solve)")
    parser.add_argument("--solver", default="pardiso")
    parser.add_argument("--fmax-hz", type=float, default=6000.0)
    parser.add_argument("--arpack", action="store_true")


def main(args: argparse.Namespace) -> None:
    """Run one task of ``modal bench-worker``."""
    if args.task == "axisym":
        rec = work_axisym(args.section, args.fmax_hz)
    elif args.task == "assembly":
        rec = work_assembly(args.mesh)
    else:
        rec = work_solve(args.mesh, args.solver, args.fmax_hz, args.arpack)
    Path(args.out).write_text(json.dumps(rec))
