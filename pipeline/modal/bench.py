"""Benchmark of the modal stage: wall time and peak memory (``make bench``).

What is measured (issue 2, item 8), each in its own subprocess so that peak
resident memory (``resource.getrusage(RUSAGE_SELF).ru_maxrss``) belongs to one
task only:

``axisym``   the axisymmetric free wheelset to ``fmax`` (all harmonics) on its
             section mesh: assembly + every harmonic's factorisation and
             Lanczos (:func:`pipeline.modal.axisym.solve_variant`), wall time; with two
             harmonics at a time in two worker processes (``axisym_wall_s``, the
             production default and the goal) and serial
             (``axisym_serial_wall_s``, same modes checked).
``assembly`` the 3D stiffness with ``pipeline.core.forms.elastic_stiffness`` at
             quadrature degree 2 and 4, and the component-block assembly used
             in production (:func:`pipeline.modal.solid3d.assemble`).
``solve``    the 3D free wheel to ``fmax`` with one sparse solver
             (``pardiso`` or ``superlu``): load, assembly, factorisation of
             K − σM, block shift-invert Krylov to ``fmax``, classification;
             for PARDISO also ARPACK (single-vector Lanczos) on the same
             factor, the alternative the block method replaced.

Both solver runs work on the same mesh and the same matrices, one after the
other in one ``make bench``: ``solver_speedup_vs_superlu`` is the ratio of
their factorisation + eigensolver times. SuperLU needs ~10 GB at 160k DOF
(DESIGN.md §7); if less memory than ``superlu_min_free_gb`` is available it
is measured on a coarser mesh (``superlu_h_m``, default 1.5 h), PARDISO is
run again on that mesh for the ratio, and the JSON says so
(``superlu_same_mesh_as_solid3d``). The benchmark meshes have one uniform
element size (:func:`uniform_solid_mesh`; h = 0.02 m gives 160k DOF).

Output: ``results/bench/modal.json`` (pipeline.core.io.write_json, atomic), flat
keys in SI units (``*_s`` seconds, ``*_gb`` 10⁹ bytes), including the goals
(``goal_*``) and whether each is met.
"""

from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from pipeline.core.errors import ParameterError

GOAL_AXISYM_S = 5.0      # issue 2, item 8
GOAL_SOLID3D_S = 60.0
GOAL_SOLID3D_GB = 3.0


def _peak_rss_gb() -> float:
    """Peak resident set size of this process (GB; Linux reports ru_maxrss in KiB)."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024 / 1e9


def work_axisym(section: str, fmax_hz: float) -> dict:
    """Time the axisymmetric model of ``section`` (free) to ``fmax_hz``."""
    from pipeline.core import materials
    from pipeline.modal import axisym as modal

    t0 = time.perf_counter()
    steel = materials.solid("wheel_steel")
    sec = modal.load_section(section)
    model = modal.build_model(sec, steel.E, steel.nu, steel.rho, order=2)
    t1 = time.perf_counter()
    # production: two harmonics at a time in worker processes (pipeline.modal.axisym run --workers 2)
    var = modal.solve_variant(model, "free", f_max_hz=fmax_hz, solver="auto", workers=2)
    t2 = time.perf_counter()
    var1 = modal.solve_variant(model, "free", f_max_hz=fmax_hz, solver="auto", workers=1)
    t3 = time.perf_counter()
    same = var1.f_hz.size == var.f_hz.size and bool(np.allclose(var1.f_hz, var.f_hz, rtol=1e-8))
    return {"axisym_wall_s": t2 - t0, "axisym_assembly_s": t1 - t0, "axisym_solve_s": t2 - t1,
            "axisym_serial_wall_s": (t1 - t0) + (t3 - t2),
            "axisym_serial_same_modes": same,
            "axisym_ndof_per_harmonic": int(model.ndof), "axisym_n_modes": int(var.f_hz.size),
            "axisym_m_max": int(var.m_max), "axisym_peak_rss_gb": _peak_rss_gb()}


def work_assembly(mesh: str) -> dict:
    """Time the 3D stiffness assembly: forms at quadrature degree 2 and 4, and blocks."""
    from skfem import Basis, ElementTetP2, ElementVector

    from pipeline.core import materials
    from pipeline.modal import solid3d as m3
    from pipeline.core.forms import elastic_stiffness

    steel = materials.solid("wheel_steel")
    s3 = m3.load_solid(mesh)
    out = {}
    for q in (2, 4):
        t0 = time.perf_counter()
        b = Basis(s3.mesh, ElementVector(ElementTetP2()), intorder=q)
        elastic_stiffness(steel.lam, steel.mu).assemble(b)
        out[f"assembly_stiffness_forms_q{q}_s"] = time.perf_counter() - t0
        del b
    _, K, _, t = m3.assemble(s3.mesh, steel, intorder=2, method="blocks")
    out["assembly_stiffness_blocks_q2_s"] = t["assembly_stiffness_s"]
    out["assembly_mass_blocks_q4_s"] = t["assembly_mass_s"]
    out["assembly_dofs"] = int(K.shape[0])
    return out


def work_solve(mesh: str, solver: str, fmax_hz: float, arpack: bool) -> dict:
    """Solve the 3D free wheel to ``fmax_hz`` with ``solver``; return timings and peak RSS."""
    from pipeline.core import linalg
    from pipeline.core import materials
    from pipeline.modal import solid3d as m3

    t0 = time.perf_counter()
    steel = materials.solid("wheel_steel")
    s3 = m3.load_solid(mesh)
    t_load = time.perf_counter() - t0
    c = m3.run_case(s3, steel, fmax_hz, "free", solver, m_max=16, n_theta=48, keep_matrices=arpack)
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


def uniform_solid_mesh(params, out_msh: str | Path, h: float, curved: bool = False) -> int:
    """Mesh the wheel solid (geometry.wheel.add_wheel_solid) with one uniform size ``h`` (m).

    The production builder refines the tread and flange to a size capped by
    the flange thickness, which puts a floor of ~2e5 DOF under its 3D meshes;
    the benchmark needs a wheel of a given size (~160k DOF, the goal of issue
    2; and a smaller one for SuperLU's memory). Quadratic tetrahedra with
    straight edges (``Mesh.SecondOrderLinear``: no curved element can
    invert at coarse sizes); the solver cost depends only on the graph.
    ``curved=True`` (convergence studies) puts the mid-edge nodes on the CAD
    surfaces and relaxes any element this inverts back to straight edges
    (the production builder's own repair, geometry.wheel). Returns the
    number of nodes.
    """
    from geometry import wheel

    with wheel.gmsh_session(False, "bench_solid") as gmsh:
        w = wheel.add_wheel_solid(params)
        gmsh.model.addPhysicalGroup(3, [w["volume"]], name="wheel")
        gmsh.option.setNumber("Mesh.MeshSizeMax", h)
        gmsh.option.setNumber("Mesh.MeshSizeMin", 0.5 * h)
        gmsh.option.setNumber("Mesh.MeshSizeFromCurvature", 0)
        gmsh.option.setNumber("Mesh.MeshSizeExtendFromBoundary", 0)
        gmsh.option.setNumber("Mesh.MeshSizeFromPoints", 0)
        gmsh.option.setNumber("Mesh.SecondOrderLinear", 0 if curved else 1)
        gmsh.option.setNumber("Mesh.SaveAll", 0)
        gmsh.model.mesh.generate(3)
        gmsh.model.mesh.setOrder(2)
        if curved:
            wheel._straighten_inverted(gmsh, 3)
        gmsh.write(str(out_msh))
        return int(len(gmsh.model.mesh.getNodes()[0]))


def _run_worker(args: list[str]) -> dict:
    """Run ``python -m pipeline.modal.bench worker ...`` and return its JSON record."""
    with tempfile.NamedTemporaryFile(suffix=".json", delete=False) as tmp:
        path = tmp.name
    cmd = [sys.executable, "-m", "pipeline.modal.bench", "worker", "--record", path, *args]
    res = subprocess.run(cmd, capture_output=True, text=True)
    if res.returncode != 0:
        raise RuntimeError(f"bench worker {' '.join(args)} failed:\n{res.stderr[-2000:]}")
    rec = json.loads(Path(path).read_text())
    Path(path).unlink()
    return rec


def main(geometry: str | Path, wheelset_section: str | Path, output: str | Path,
         h_m: float = 0.02, fmax_hz: float = 6000.0, superlu_h_m: float | None = None,
         superlu_min_free_gb: float = 16.0) -> dict:
    """Run every benchmark task and write ``output`` (results/bench/modal.json)."""
    import psutil

    from geometry import wheel

    from pipeline.core.io import provenance, write_json

    if not 0.01 <= h_m <= 0.2:
        raise ParameterError(f"h_m = {h_m} m is outside [0.01, 0.2] m")
    params = wheel.load_wheel(geometry)
    out: dict = {"fmax_hz": fmax_hz, "solid3d_h_m": h_m, "goal_axisym_s": GOAL_AXISYM_S,
                 "goal_solid3d_s": GOAL_SOLID3D_S, "goal_solid3d_gb": GOAL_SOLID3D_GB,
                 "cpu_count": psutil.cpu_count(), "load_avg_1min_at_start": psutil.getloadavg()[0]}
    out.update(_run_worker(["axisym", "--section", str(wheelset_section), "--fmax-hz",
                            str(fmax_hz)]))
    with tempfile.TemporaryDirectory() as tmp:
        mesh = Path(tmp) / "solid.msh"
        out["solid3d_mesh_nodes"] = uniform_solid_mesh(params, mesh, h_m)
        out.update(_run_worker(["assembly", "--mesh", str(mesh)]))
        pard = _run_worker(["solve", "--mesh", str(mesh), "--solver", "pardiso", "--fmax-hz",
                            str(fmax_hz), "--arpack"])
        free_gb = psutil.virtual_memory().available / 1e9
        slu_mesh, slu_h = mesh, h_m
        out["available_memory_gb_before_superlu"] = free_gb
        if superlu_h_m is not None or free_gb < superlu_min_free_gb:
            slu_h = superlu_h_m or 1.5 * h_m
            slu_mesh = Path(tmp) / "solid_superlu.msh"
            uniform_solid_mesh(params, slu_mesh, slu_h)
        slu = _run_worker(["solve", "--mesh", str(slu_mesh), "--solver", "superlu", "--fmax-hz",
                           str(fmax_hz)])
        if slu_mesh != mesh:  # PARDISO on the same (coarser) matrices for the ratio
            pard_small = _run_worker(["solve", "--mesh", str(slu_mesh), "--solver", "pardiso",
                                      "--fmax-hz", str(fmax_hz)])
        else:
            pard_small = pard
    out.update({
        "solid3d_wall_s": pard["wall_s"], "solid3d_peak_rss_gb": pard["peak_rss_gb"],
        "solid3d_dofs": pard["dofs"], "solid3d_n_modes": pard["n_modes"],
        "solid3d_n_rigid": pard["n_rigid"],
        "solid3d_load_s": pard["load_s"],
        "solid3d_assembly_stiffness_s": pard["assembly_stiffness_s"],
        "solid3d_assembly_mass_s": pard["assembly_mass_s"],
        "solid3d_factorisation_s": pard["factorisation_s"],
        "solid3d_eigensolver_s": pard["eigensolver_s"],
        "solid3d_classification_s": pard["classification_s"],
        "solid3d_krylov_dim": pard["krylov_dim"], "solid3d_block": pard["block"],
        "solid3d_factor_nnz": pard["nnz_factor"],
        "solid3d_factor_memory_gb": pard["factor_memory_gb"],
        "solid3d_arpack_lanczos_s": pard.get("arpack_lanczos_s"),
        "solid3d_arpack_vs_block_max_rel_diff": pard.get("arpack_vs_block_max_rel_diff"),
        "superlu_h_m": slu_h, "superlu_dofs": slu["dofs"], "superlu_wall_s": slu["wall_s"],
        "superlu_factorisation_s": slu["factorisation_s"],
        "superlu_eigensolver_s": slu["eigensolver_s"], "superlu_peak_rss_gb": slu["peak_rss_gb"],
        "superlu_same_mesh_as_solid3d": slu_mesh == mesh,
        "pardiso_at_superlu_mesh_factorisation_s": pard_small["factorisation_s"],
        "pardiso_at_superlu_mesh_eigensolver_s": pard_small["eigensolver_s"],
        "pardiso_at_superlu_mesh_peak_rss_gb": pard_small["peak_rss_gb"],
    })
    a = np.asarray(pard_small["f_hz"])
    b = np.asarray(slu["f_hz"])
    el = a > 1.0
    out["superlu_vs_pardiso_max_rel_diff"] = float(np.max(np.abs(a[el] - b[el]) / a[el])) \
        if a.size == b.size else None
    out["solver_speedup_vs_superlu"] = (slu["factorisation_s"] + slu["eigensolver_s"]) / (
        pard_small["factorisation_s"] + pard_small["eigensolver_s"])
    out["factorisation_speedup_vs_superlu"] = slu["factorisation_s"] / pard_small["factorisation_s"]
    out["memory_ratio_superlu_over_pardiso"] = slu["peak_rss_gb"] / pard_small["peak_rss_gb"]
    out["goal_axisym_met"] = out["axisym_wall_s"] <= GOAL_AXISYM_S
    out["goal_solid3d_time_met"] = out["solid3d_wall_s"] <= GOAL_SOLID3D_S
    out["goal_solid3d_memory_met"] = out["solid3d_peak_rss_gb"] <= GOAL_SOLID3D_GB
    write_json(output, out, provenance([geometry, wheelset_section],
                                       {"h_m": h_m, "fmax_hz": fmax_hz, "superlu_h_m": slu_h}))
    return out


def cli(argv: list[str] | None = None) -> None:
    """Command line (see the module docstring)."""
    if argv is None:
        argv = sys.argv[1:]
    if argv and argv[0] == "worker":
        wp = argparse.ArgumentParser(prog="python -m pipeline.modal.bench worker")
        wp.add_argument("task", choices=["axisym", "assembly", "solve"])
        wp.add_argument("--record", required=True)
        wp.add_argument("--section")
        wp.add_argument("--mesh")
        wp.add_argument("--solver", default="pardiso")
        wp.add_argument("--fmax-hz", type=float, default=6000.0)
        wp.add_argument("--arpack", action="store_true")
        w = wp.parse_args(argv[1:])
        if w.task == "axisym":
            rec = work_axisym(w.section, w.fmax_hz)
        elif w.task == "assembly":
            rec = work_assembly(w.mesh)
        else:
            rec = work_solve(w.mesh, w.solver, w.fmax_hz, w.arpack)
        Path(w.record).write_text(json.dumps(rec))
        return
    ap = argparse.ArgumentParser(prog="python -m pipeline.modal.bench",
                                 description="modal-stage benchmark -> results/bench/modal.json")
    ap.add_argument("--geometry", required=True, help="geometry/wheel.toml")
    ap.add_argument("--wheelset-section", required=True, help="wheelset section mesh (.msh)")
    ap.add_argument("--out", required=True, help="results/bench/modal.json")
    ap.add_argument("--h", type=float, default=0.02,
                    help="uniform 3D element size (m); 0.02 gives 160k DOF")
    ap.add_argument("--fmax-hz", type=float, default=6000.0)
    ap.add_argument("--superlu-h", type=float, default=None,
                    help="measure SuperLU on a coarser mesh of this size (m)")
    a = ap.parse_args(argv)
    main(a.geometry, a.wheelset_section, a.out, h_m=a.h, fmax_hz=a.fmax_hz,
         superlu_h_m=a.superlu_h)


if __name__ == "__main__":
    from pipeline.core.cli import run

    sys.exit(run(cli))
