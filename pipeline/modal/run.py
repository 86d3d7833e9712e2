"""Action ``modal run``: the bare wheel(set) modes of the three variants, written to disk.

Card
----
Solves (pipeline.modal.axisym_model, pipeline.modal.axisym_solve) the free
wheelset (production: the paper's model of the squealing wheel on its axle),
the free wheel and the hub-clamped wheel to ``--f-max`` and writes into the
folder ``--out`` (pipeline.core.contracts): ``modes.npz`` (free wheelset),
``modes_free_wheel.npz``, ``modes_clamped.npz``, ``modes_section.vtu``
(ParaView, the free wheelset) and ``summary.json``.

Inputs: the wheelset and wheel section meshes (pipeline.modal.mesh),
``params/materials.toml`` (``wheel_steel``, paper Table 2), the geometry file
(its calibration knobs are copied into the summary, pipeline.modal.knobs).

Summary counting: ``n_modes_below_6khz`` counts stored modes (each harmonic
m ≥ 1 once, its sin/cos twin omitted as in the contract), rigid modes
excluded; ``n_modes_below_6khz_with_twins`` counts every m ≥ 1 mode twice (the
3D count). Keys of the free wheel and the clamped wheel carry the prefixes
``free_wheel_`` and ``clamped_``.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from pipeline.core import materials
from pipeline.core.contracts import check_modes
from pipeline.core.errors import ParameterError
from pipeline.core.io import provenance, write_json, write_npz, write_summary
from pipeline.core.params import flatten, read_toml
from pipeline.core.progress import Progress
from pipeline.modal.axisym_model import build_model, load_section
from pipeline.modal.axisym_outputs import axial_table, variant_arrays, write_vtu
from pipeline.modal.axisym_solve import Variant, solve_variant
from pipeline.modal.knobs import REPORTED_KNOBS

VARIANTS = (("modes.npz", "wheelset", "free"), ("modes_free_wheel.npz", "wheel", "free"),
            ("modes_clamped.npz", "wheel", "clamped"))


def _knobs(geometry: str | Path | None) -> dict[str, float]:
    """Return the calibration knobs' values from the geometry file (for the summary)."""
    if geometry is None or not Path(geometry).exists():
        return {}
    flat = flatten(read_toml(geometry))
    return {f"calib_{k.replace('.', '_')}": float(flat[k]) for k in REPORTED_KNOBS if k in flat}


def _variant_summary(fname: str, var: Variant, f_max_hz: float) -> dict[str, float | int]:
    """Summary keys of one variant (prefixed for the free and the clamped wheel)."""
    tag = "" if fname == "modes.npz" else ("free_wheel_" if var.bc == "free" else "clamped_")
    out: dict[str, float | int] = {tag + k: v for k, v in axial_table(var).items()}
    elastic = var.family != "rigid"
    below = elastic & (var.f_hz <= f_max_hz)
    out[tag + "n_modes_below_6khz"] = int(below.sum())
    out[tag + "n_modes_below_6khz_with_twins"] = int(
        below.sum() + (below & (var.m_nd >= 1)).sum())
    out[tag + "n_rigid_modes"] = int((~elastic).sum())
    out[tag + "m_max_harmonic"] = int(var.m_max)
    out[tag + "ndof"] = int(var.model.ndof)
    out[tag + "assemble_s"] = var.timings["assemble_s"]
    out[tag + "solve_s"] = var.timings["solve_s"]
    out[tag + "solve_and_classify_cpu_s"] = var.timings["solve_and_classify_cpu_s"]
    return out


def solve_all(wheelset_mesh: str | Path, wheel_mesh: str | Path, out_dir: str | Path,
              geometry: str | Path | None = None, f_max_hz: float = 6000.0, order: int = 2,
              material: str = "wheel_steel", solver: str = "superlu",
              workers: int = 2) -> dict[str, float]:
    """Solve the three variants and write them into ``out_dir`` (module card).

    ``workers``: harmonics solved at a time (pipeline.modal.axisym_solve.solve_variant).
    Returns the summary.
    """
    if not 100.0 <= f_max_hz <= 50e3:
        raise ParameterError(f"f_max_hz = {f_max_hz}: outside [100, 50000] Hz")
    out_dir = Path(out_dir)
    steel = materials.solid(material)
    inputs = [str(wheelset_mesh), str(wheel_mesh), str(materials.MATERIALS)]
    if geometry is not None:
        inputs.append(str(geometry))
    params = {"f_max_hz": f_max_hz, "order": order, "material": material,
              "E_Pa": steel.E, "nu": steel.nu, "rho_kg_m3": steel.rho, "solver": solver}
    sections = {"wheelset": load_section(wheelset_mesh), "wheel": load_section(wheel_mesh)}
    prov = provenance(inputs, params)
    summary: dict[str, float | int | str] = {}
    results = {}
    t_all = time.perf_counter()
    models = {}
    for fname, which, bc in VARIANTS:
        if which not in models:
            models[which] = build_model(sections[which], steel.E, steel.nu, steel.rho, order)
        with Progress(f"modal {which} {bc}") as prog:
            var = solve_variant(models[which], bc, f_max_hz, solver=solver, progress=prog,
                                workers=workers)
        arrays = variant_arrays(var)
        check_modes(arrays, fname)
        results[fname] = (var, arrays)
        summary.update(_variant_summary(fname, var, f_max_hz))
    summary["wall_s"] = time.perf_counter() - t_all
    summary["element_order"] = order
    summary["f_max_hz"] = f_max_hz
    summary.update(_knobs(geometry))
    for fname, (_, arrays) in results.items():
        write_npz(out_dir / fname, arrays, prov)
    write_vtu(out_dir / "modes_section.vtu", results["modes.npz"][0])
    if out_dir.name == "modal":
        write_summary("modal", summary, prov, results=out_dir.parent)
    else:
        write_json(out_dir / "summary.json", summary, prov)
    return summary


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``modal run``."""
    parser.add_argument("--wheelset", default="results/mesh/wheelset_section.msh",
                        help="section mesh of the free wheelset (.msh)")
    parser.add_argument("--wheel", default="results/mesh/wheel_section.msh",
                        help="section mesh of the wheel (.msh)")
    parser.add_argument("--geometry", default="geometry/wheel.toml",
                        help="wheel parameter file (its calibration knobs go into the summary)")
    parser.add_argument("--out", default="results/modal",
                        help="output folder (modes*.npz, modes_section.vtu, summary.json)")
    parser.add_argument("--f-max", type=float, default=6000.0, help="highest frequency (Hz)")
    parser.add_argument("--order", type=int, default=2, help="element order 1, 2 or 3")
    parser.add_argument("--solver", default="superlu", choices=("superlu", "pardiso", "auto"))
    parser.add_argument("--workers", type=int, default=2,
                        help="harmonics solved at a time in worker processes (1: serial)")


def main(args: argparse.Namespace) -> None:
    """Run ``modal run``."""
    solve_all(args.wheelset, args.wheel, args.out, geometry=args.geometry, f_max_hz=args.f_max,
              order=args.order, solver=args.solver, workers=args.workers)
