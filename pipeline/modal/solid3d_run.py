"""Action ``modal solid3d``: 3D free and hub-clamped wheel modes, compared with the axisymmetric.

Card
----
For the free and (unless ``--no-clamped``) the hub-clamped wheel: the 3D
modes a little beyond ``--fmax-hz`` (so that every axisymmetric mode below
it has its 3D partner), labelled, and compared with the axisymmetric model of
the same wheel's section (pipeline.modal.solid3d). Progress is reported per
boundary condition and step (assembly, eigensolve, classification).

Inputs: the 3D mesh (``--mesh``, volume ``wheel``, surface ``hub_bore``), the
section mesh (``--section``) for the comparison, ``params/materials.toml``.
Outputs (nothing is written unless every case succeeded): ``--out``, the
free wheel's ``modes_3d.npz`` (frequencies, labels, harmonic energies,
contact displacements, mode shapes at the P2 nodes), ``<stem>_clamped.npz``
beside it, ``--vtu`` (ParaView, one point-data vector field per free-wheel
mode), ``--json`` (the comparison record) and ``results/modal3d/summary.json``
(beside the JSON's folder).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import meshio
import numpy as np
from skfem import Basis, ElementTetP2

from pipeline.core import materials
from pipeline.core.errors import ParameterError, ResultError
from pipeline.core.io import atomic_path, provenance, write_json, write_npz, write_summary
from pipeline.core.progress import Progress
from pipeline.modal.solid3d import (
    FMAX_MARGIN,
    axisym_reference,
    case_record,
    contact_displacement,
    label_strings,
    run_case,
)
from pipeline.modal.solid_model import load_solid


def write_vtu(path: str | Path, mesh, phi: np.ndarray, f_hz: np.ndarray, labels: list[str]) -> Path:
    """Write the modes as a ParaView-readable VTU (quadratic tetrahedra, one vector field per mode).

    Points are the P2 nodes (vertices and mid-edge nodes; skfem's P2 edge
    order (01, 12, 02, 03, 13, 23) is VTK's ``tetra10`` order). Each field
    ``mode_<i>_<m>_<n>_<family>_<f>Hz`` is the mass-normalised displacement
    (m per unit modal coordinate, kg^-1/2), float32.
    """
    sb = Basis(mesh, ElementTetP2(), intorder=1)
    pts = sb.doflocs.T
    cells = [("tetra10", sb.element_dofs.T.astype(np.int64))]
    data = {}
    for i in range(phi.shape[1]):
        key = f"mode_{i:03d}_{labels[i]}_{f_hz[i]:.1f}Hz"
        data[key] = phi[:, i].reshape(-1, 3).astype(np.float32)
    path = Path(path)
    with atomic_path(path) as tmp:
        meshio.write(str(tmp), meshio.Mesh(pts, cells, point_data=data), file_format="vtu")
    return path


def _case_arrays(s3, c: dict) -> dict[str, np.ndarray]:
    """Return the modes_3d.npz arrays of one case."""
    return {"f_hz": c["f_hz"], "m_nd": c["m_nd"], "n_nc": c["n_nc"],
            "family": c["family"].astype("U16"), "purity": c["purity"], "twin": c["twin"],
            "harmonic_energy": c["energy"], "phi_contact": contact_displacement(s3, c["phi"]),
            "dof_xyz": c["basis"].doflocs[:, 0::3].T, "phi": c["phi"].astype(np.float32)}


def _free_summary(c: dict, rec: dict) -> dict:
    """Summary keys of the free case: DOFs, rigid modes, the lowest (m, 0) axial modes."""
    out = {"solid3d_dofs": c["n_dof"], "n_rigid_3d_free": rec["n_rigid"]}
    for (m, n) in ((0, 0), (2, 0), (3, 0), (4, 0)):
        sel = (c["m_nd"] == m) & (c["n_nc"] == n) & (c["family"] == "axial")
        if sel.any():
            out[f"f_hz_{m}_{n}_3d"] = float(c["f_hz"][sel].min())
    return out


def solve_and_compare(mesh_path: str | Path, section_path: str | Path | None,
                      out_npz: str | Path, out_vtu: str | Path | None = None,
                      out_json: str | Path | None = None, fmax_hz: float = 6000.0,
                      solver: str = "auto", clamped: bool = True, axisym_order: int = 2,
                      curved: bool = True, block: int = 12) -> dict:
    """Solve, compare and write every case (module card); return the comparison record."""
    if not 0 < fmax_hz <= 20000:
        raise ParameterError(f"fmax_hz = {fmax_hz} Hz is outside (0, 20000] Hz")
    steel = materials.solid("wheel_steel")
    s3 = load_solid(mesh_path, curved=curved)
    if clamped and "hub_bore" not in s3.groups:
        raise ResultError(f"{mesh_path}: no surface 'hub_bore' for the clamped variant")
    inputs = [mesh_path, materials.MATERIALS] + ([section_path] if section_path else [])
    params = {"fmax_hz": fmax_hz, "solver": solver,
              "axisym_order": axisym_order, "curved": s3.curved, "block": block}
    prov = provenance(inputs, params)
    record: dict = {"mesh": str(mesh_path), "section": str(section_path) if section_path else None,
                    "fmax_hz": fmax_hz, "curved_geometry": s3.curved}
    summary: dict = {}
    files = []
    for bc in ("free", "clamped") if clamped else ("free",):
        with Progress(f"modal3d {bc}", total=3) as prog:
            c = run_case(s3, steel, fmax_hz * (1.0 + FMAX_MARGIN), bc, solver, block=block,
                         progress=prog)
        ax = axisym_reference(section_path, steel, fmax_hz, bc, axisym_order, solver) \
            if section_path else None
        rec = case_record(c, fmax_hz, ax)
        record[bc] = rec
        summary[f"n_modes_3d_below_fmax_{bc}"] = rec["n_modes_below_fmax"]
        if rec.get("max_abs_rel_diff") is not None:
            summary[f"max_abs_rel_diff_3d_axisym_{bc}"] = rec["max_abs_rel_diff"]
        path = Path(out_npz)
        if bc != "free":
            path = path.with_name(path.stem + f"_{bc}.npz")
        files.append((path, _case_arrays(s3, c)))
        if bc == "free":
            summary.update(_free_summary(c, rec))
            record["solid3d_dofs"] = c["n_dof"]
            free = c
        else:
            del c
    for path, arrays in files:
        write_npz(path, arrays, prov)
    if out_vtu:
        write_vtu(out_vtu, s3.mesh, free["phi"], free["f_hz"],
                  label_strings(free["m_nd"], free["n_nc"], free["family"]))
    if out_json:
        write_json(out_json, record, prov)
        write_summary("modal3d", summary, prov, results=Path(out_json).parent.parent)
    return record


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``modal solid3d``."""
    parser.add_argument("--mesh", required=True, help="3D gmsh mesh of the wheel (volume 'wheel')")
    parser.add_argument("--section", default=None,
                        help="2D section mesh for the axisymmetric comparison")
    parser.add_argument("--out", required=True,
                        help="output file: the free wheel's modes (modes_3d.npz); the clamped "
                             "wheel's <stem>_clamped.npz is written beside it")
    parser.add_argument("--vtu", default=None, help="output: ParaView file of the free-wheel modes")
    parser.add_argument("--json", default=None, help="output: 3D-vs-axisymmetric comparison")
    parser.add_argument("--fmax-hz", type=float, default=6000.0, help="highest frequency (Hz)")
    parser.add_argument("--solver", default="auto", choices=["auto", "pardiso", "superlu"])
    parser.add_argument("--no-clamped", action="store_true", help="skip the hub-clamped variant")
    parser.add_argument("--straight", action="store_true", help="straight tetrahedra (MeshTet1)")


def main(args: argparse.Namespace) -> None:
    """Run ``modal solid3d``."""
    solve_and_compare(args.mesh, args.section, args.out, args.vtu, args.json,
                      fmax_hz=args.fmax_hz, solver=args.solver, clamped=not args.no_clamped,
                      curved=not args.straight)
