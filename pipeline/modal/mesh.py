"""Action ``modal mesh``: one wheel(set) mesh with the record of what was measured on it.

Card
----
Inputs: ``geometry/wheel.toml`` (validated by :func:`geometry.wheel.load_wheel`
before gmsh runs), ``params/materials.toml`` (``wheel_steel`` density ρ,
paper Table 2). Builders: geometry.wheel_mesh.

Kinds (``--kind``):

``section``           2D meridional section of the free wheel, x = r, y = axial (m),
                      P2 triangles -> ``results/mesh/wheel_section.msh``
``wheelset_section``  the free wheelset section (two wheels + axle)
                      -> ``results/mesh/wheelset_section.msh``
``solid``             the 3D free wheel, P2 tetrahedra -> ``results/mesh/wheel_solid.msh``

Every mesh ``--out <name>.msh`` is written atomically together with a record
``<name>.json`` (provenance: hashes of the geometry file and parameters) of
what was measured on it:

* section area A (m²), exact geometry (OCC) and integrated over the P2 mesh
  (Gauss quadrature of the element Jacobians);
* wheel volume by Pappus' second theorem V = 2π ∫ r dA (m³) on the mesh, and
  for the solid ∫ dV over the P2 tetrahedra;
* mass m = ρ V (kg), ρ of ``wheel_steel``;
* node and element counts.

The records are merged by the action ``mesh-summary`` (pipeline.modal.mesh_summary).
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from geometry.wheel import load_wheel
from geometry.wheel_mesh import build_section, build_solid, gmsh_session
from pipeline.core.errors import ParameterError
from pipeline.core.io import provenance, write_json
from pipeline.core.materials import MATERIALS, solid

KINDS = ("section", "wheelset_section", "solid")


def measure_mesh(path: str | Path, dim: int) -> dict[str, float]:
    """Integrate 1 and r over the mesh of dimension ``dim`` (Gauss, element Jacobians).

    Returns ``measure`` (area m² for dim 2, volume m³ for dim 3), ``pappus_m3``
    (2π ∫ r dA, dim 2) and ``min_detJ`` (> 0 for valid curved elements).
    """
    with gmsh_session(model="measure") as gmsh:
        gmsh.merge(str(path))
        tot = totr = 0.0
        mindet = math.inf
        for et in gmsh.model.mesh.getElementTypes(dim):
            lc, w = gmsh.model.mesh.getIntegrationPoints(et, "Gauss6")
            _, det, pts = gmsh.model.mesh.getJacobians(et, lc)
            det = det.reshape(-1, len(w))
            pts = pts.reshape(-1, len(w), 3)
            tot += float((det * w).sum())
            totr += float((det * w * pts[:, :, 0]).sum())
            mindet = min(mindet, float(det.min()))
    return {"measure": tot, "pappus_m3": 2 * math.pi * totr, "min_detJ": mindet}


def check_options(kind: str, output: Path, h: float | None, order: int) -> None:
    """Raise ParameterError for an unknown kind, an implausible size or order, a wrong suffix."""
    if kind not in KINDS:
        raise ParameterError(f"--kind {kind!r}: expected one of {', '.join(KINDS)}")
    if h is not None and not 1e-4 <= h <= 0.2:
        hint = " (looks like millimetres; sizes are in metres)" if 1.0 <= h <= 200.0 else ""
        raise ParameterError(f"--h = {h} m is outside [0.0001, 0.2] m{hint}")
    if order not in (1, 2):
        raise ParameterError(f"--order = {order}: expected 1 or 2")
    if output.suffix != ".msh":
        raise ParameterError(f"--out {output}: a mesh file must end in .msh")


def _solid_record(params: Mapping[str, Any], output: Path, h, order, rho) -> dict[str, Any]:
    """Build the 3D wheel and measure it."""
    info = build_solid(params, output, h=h, order=order)
    m = measure_mesh(output, 3)
    rec = {"wheel_volume_occ_m3": info["volume_m3"], "wheel_volume_m3": m["measure"],
           "wheel_mass_kg": rho * m["measure"], "min_detJ": m["min_detJ"],
           "n_nodes": info["n_nodes"], "n_elements": info["n_elements"]}
    return rec, info


def _section_record(params: Mapping[str, Any], output: Path, h, order, rho,
                    wheelset: bool) -> dict[str, Any]:
    """Build a wheel or wheelset section and measure it."""
    info = build_section(params, output, h=h, order=order, wheelset=wheelset)
    m = measure_mesh(output, 2)
    rec = {"n_nodes": info["n_nodes"], "n_elements": info["n_elements"],
           "min_detJ": m["min_detJ"]}
    if wheelset:  # the mesh integrates both wheels and the axle
        rec["wheelset_area_m2"] = m["measure"]
        rec["wheelset_volume_m3"] = m["pappus_m3"]
        rec["wheelset_mass_kg"] = rho * m["pappus_m3"]
        rec["axle_volume_m3"] = info["axle_volume_m3"]
        rec["wheel_volume_m3"] = info["volume_m3"]
        rec["wheel_mass_kg"] = rho * info["volume_m3"]
        return rec, info
    rec.update(section_area_occ_m2=info["area_m2"], centroid_r_m=info["centroid_r_m"],
               contact_r_m=info["contact_r_m"], contact_y_m=info["contact_y_m"])
    for name, (lo, hi, y) in info["flat_faces"].items():
        rec[f"{name}_flat_width_m"] = hi - lo
        rec[f"{name}_r_lo_m"] = lo
        rec[f"{name}_y_m"] = y
    rec["section_area_m2"] = m["measure"]
    rec["wheel_volume_m3"] = m["pappus_m3"]
    rec["wheel_volume_occ_m3"] = info["volume_m3"]
    rec["wheel_mass_kg"] = rho * m["pappus_m3"]
    return rec, info


def build_mesh(geometry: str | Path, kind: str, output: str | Path, h: float | None = None,
               order: int = 2) -> dict[str, Any]:
    """Build one mesh kind into ``output`` (.msh) with its record ``.json``; return the record."""
    output = Path(output)
    check_options(kind, output, h, order)
    params = load_wheel(geometry)          # validates everything before gmsh runs
    rho = solid("wheel_steel").rho
    prov = provenance([geometry, MATERIALS], {**params, "h_m": h, "order": order, "kind": kind})
    if kind == "solid":
        rec, info = _solid_record(params, output, h, order, rho)
    else:
        rec, info = _section_record(params, output, h, order, rho, kind == "wheelset_section")
    h_key = "mesh.solid_size_m" if kind == "solid" else "mesh.size_m"
    rec["h_m"] = h if h is not None else params[h_key]
    rec["n_straightened"] = info["n_straightened"]
    rec["order"] = order
    write_json(output.with_suffix(".json"), rec, prov)
    return rec


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``modal mesh``."""
    parser.add_argument("--geometry", default="geometry/wheel.toml", help="wheel parameter file")
    parser.add_argument("--kind", required=True, choices=KINDS)
    parser.add_argument("--out", required=True,
                        help="output mesh file (.msh); its record <name>.json is written beside")
    parser.add_argument("--h", type=float, default=None, help="bulk element size override (m)")
    parser.add_argument("--order", type=int, default=2, help="element order (1 or 2)")


def main(args: argparse.Namespace) -> None:
    """Run ``modal mesh``."""
    build_mesh(args.geometry, args.kind, args.out, h=args.h, order=args.order)
