"""Action ``modal bench``: wall time and peak memory of the modal stage (``make bench``).

Card
----
Runs each task of pipeline.modal.bench_tasks (axisymmetric wheelset, 3D
assembly, 3D solve with PARDISO and with SuperLU) in its own subprocess
(``python -m pipeline modal bench-worker``) so that each peak memory belongs
to one task. Both solver runs work on the same mesh and the same matrices,
one after the other: ``solver_speedup_vs_superlu`` is the ratio of their
factorisation + eigensolver times. SuperLU's factor of the 3D wheel needs
several times PARDISO's memory; if less memory than ``superlu_min_free_gb``
is available (or ``--superlu-h`` is given) it is measured on a coarser mesh
(default 1.5 h), PARDISO is run again on that mesh for the ratio, and the
JSON says so (``superlu_same_mesh_as_solid3d``). The benchmark meshes have
one uniform element size (:func:`uniform_solid_mesh`): the production builder
refines the tread and flange to a size capped by the flange thickness, which
puts a floor under the DOF count of its 3D meshes, while the benchmark needs
a wheel of a chosen size.

Goals: the axisymmetric wheelset within 5 s, the 3D wheel of about 160k DOF
within 60 s and 3 GB (targets set for the stage; ``goal_*_met`` says whether
each holds on this machine).

Output (``--out``): results/bench/modal.json (pipeline.core.io.write_json,
atomic), flat keys in SI units (``*_s`` seconds, ``*_gb`` 10⁹ bytes).
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import psutil

from geometry.wheel import load_wheel
from geometry.wheel_mesh import add_wheel_solid, gmsh_session, straighten_inverted
from pipeline.core.errors import ParameterError, ResultError
from pipeline.core.io import provenance, write_json

GOAL_AXISYM_S = 5.0
GOAL_SOLID3D_S = 60.0
GOAL_SOLID3D_GB = 3.0


def uniform_solid_mesh(params, out_msh: str | Path, h: float, curved: bool = False) -> int:
    """Mesh the wheel solid (geometry.wheel_mesh.add_wheel_solid) with one uniform size ``h`` (m).

    Quadratic tetrahedra with straight edges (``Mesh.SecondOrderLinear``: no
    curved element can invert at coarse sizes); the solver cost depends only
    on the graph. ``curved=True`` (convergence studies) puts the mid-edge
    nodes on the CAD surfaces and relaxes any element this inverts back to
    straight edges (the production builder's own repair). Returns the number
    of nodes.
    """
    with gmsh_session(False, "bench_solid") as gmsh:
        w = add_wheel_solid(params)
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
            straighten_inverted(gmsh, 3)
        gmsh.write(str(out_msh))
        return int(len(gmsh.model.mesh.getNodes()[0]))


def _run_worker(args: list[str]) -> dict:
    """Run ``python -m pipeline modal bench-worker ...`` and return its JSON record."""
    with tempfile.NamedTemporaryFile(suffix=".json", delete=False) as tmp:
        path = tmp.name
    cmd = [sys.executable, "-m", "pipeline", "modal", "bench-worker", *args, "--out", path]
    res = subprocess.run(cmd, capture_output=True, text=True)
    if res.returncode != 0:
        raise ResultError(f"bench worker {' '.join(args)} failed:\n{res.stderr[-2000:]}")
    rec = json.loads(Path(path).read_text())
    Path(path).unlink()
    return rec


def _solid_runs(params, out: dict, h_m: float, fmax_hz: float, superlu_h_m: float | None,
                superlu_min_free_gb: float) -> tuple[dict, dict, dict, float, bool]:
    """3D assembly and solves; returns (pardiso, superlu, pardiso on SuperLU's mesh, h, same)."""
    fm = ["--fmax-hz", str(fmax_hz)]
    with tempfile.TemporaryDirectory() as tmp:
        mesh = Path(tmp) / "solid.msh"
        out["solid3d_mesh_nodes"] = uniform_solid_mesh(params, mesh, h_m)
        out.update(_run_worker(["assembly", "--mesh", str(mesh)]))
        pard = _run_worker(["solve", "--mesh", str(mesh), "--solver", "pardiso", *fm, "--arpack"])
        free_gb = psutil.virtual_memory().available / 1e9
        slu_mesh, slu_h = mesh, h_m
        out["available_memory_gb_before_superlu"] = free_gb
        if superlu_h_m is not None or free_gb < superlu_min_free_gb:
            slu_h = superlu_h_m or 1.5 * h_m
            slu_mesh = Path(tmp) / "solid_superlu.msh"
            uniform_solid_mesh(params, slu_mesh, slu_h)
        slu = _run_worker(["solve", "--mesh", str(slu_mesh), "--solver", "superlu", *fm])
        if slu_mesh != mesh:  # PARDISO on the same (coarser) matrices for the ratio
            pard_small = _run_worker(["solve", "--mesh", str(slu_mesh), "--solver", "pardiso",
                                      *fm])
        else:
            pard_small = pard
    return pard, slu, pard_small, slu_h, slu_mesh == mesh


def _solid_keys(pard: dict, slu: dict, pard_small: dict, slu_h: float, same: bool) -> dict:
    """Return the flat keys of the 3D runs."""
    return {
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
        "superlu_same_mesh_as_solid3d": same,
        "pardiso_at_superlu_mesh_factorisation_s": pard_small["factorisation_s"],
        "pardiso_at_superlu_mesh_eigensolver_s": pard_small["eigensolver_s"],
        "pardiso_at_superlu_mesh_peak_rss_gb": pard_small["peak_rss_gb"],
    }


def _ratios(slu: dict, pard_small: dict) -> dict:
    """SuperLU against PARDISO on the same matrices: agreement, speed and memory."""
    a = np.asarray(pard_small["f_hz"])
    b = np.asarray(slu["f_hz"])
    el = a > 1.0
    return {
        "superlu_vs_pardiso_max_rel_diff": float(np.max(np.abs(a[el] - b[el]) / a[el]))
        if a.size == b.size else None,
        "solver_speedup_vs_superlu": (slu["factorisation_s"] + slu["eigensolver_s"]) / (
            pard_small["factorisation_s"] + pard_small["eigensolver_s"]),
        "factorisation_speedup_vs_superlu": slu["factorisation_s"] / pard_small["factorisation_s"],
        "memory_ratio_superlu_over_pardiso": slu["peak_rss_gb"] / pard_small["peak_rss_gb"],
    }


def run_bench(geometry: str | Path, wheelset_section: str | Path, output: str | Path,
              h_m: float = 0.02, fmax_hz: float = 6000.0, superlu_h_m: float | None = None,
              superlu_min_free_gb: float = 16.0) -> dict:
    """Run every benchmark task and write ``output`` (results/bench/modal.json)."""
    if not 0.01 <= h_m <= 0.2:
        raise ParameterError(f"h_m = {h_m} m is outside [0.01, 0.2] m")
    params = load_wheel(geometry)
    out: dict = {"fmax_hz": fmax_hz, "solid3d_h_m": h_m, "goal_axisym_s": GOAL_AXISYM_S,
                 "goal_solid3d_s": GOAL_SOLID3D_S, "goal_solid3d_gb": GOAL_SOLID3D_GB,
                 "cpu_count": psutil.cpu_count(), "load_avg_1min_at_start": psutil.getloadavg()[0]}
    out.update(_run_worker(["axisym", "--section", str(wheelset_section), "--fmax-hz",
                            str(fmax_hz)]))
    pard, slu, pard_small, slu_h, same = _solid_runs(params, out, h_m, fmax_hz, superlu_h_m,
                                                     superlu_min_free_gb)
    out.update(_solid_keys(pard, slu, pard_small, slu_h, same))
    out.update(_ratios(slu, pard_small))
    out["goal_axisym_met"] = out["axisym_wall_s"] <= GOAL_AXISYM_S
    out["goal_solid3d_time_met"] = out["solid3d_wall_s"] <= GOAL_SOLID3D_S
    out["goal_solid3d_memory_met"] = out["solid3d_peak_rss_gb"] <= GOAL_SOLID3D_GB
    write_json(output, out, provenance([geometry, wheelset_section],
                                       {"h_m": h_m, "fmax_hz": fmax_hz, "superlu_h_m": slu_h}))
    return out


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``modal bench``."""
    parser.add_argument("--geometry", default="geometry/wheel.toml", help="wheel parameter file")
    parser.add_argument("--wheelset-section", required=True, help="wheelset section mesh (.msh)")
    parser.add_argument("--out", required=True, help="output JSON file (results/bench/modal.json)")
    parser.add_argument("--h", type=float, default=0.02,
                        help="uniform 3D element size (m); 0.02 gives about 160k DOF")
    parser.add_argument("--fmax-hz", type=float, default=6000.0, help="highest frequency (Hz)")
    parser.add_argument("--superlu-h", type=float, default=None,
                        help="measure SuperLU on a coarser mesh of this size (m)")


def main(args: argparse.Namespace) -> None:
    """Run ``modal bench``."""
    run_bench(args.geometry, args.wheelset_section, args.out, h_m=args.h, fmax_hz=args.fmax_hz,
              superlu_h_m=args.superlu_h)
