"""Action ``modal mesh-summary``: the per-mesh records merged into results/mesh/summary.json.

Card
----
Reads the records ``wheel_section.json`` and ``wheelset_section.json`` beside
``--out`` (pipeline.modal.mesh), the two meshes every result of ``make all``
comes from. ``summary.json`` is flat: the keys of the section record
unprefixed (``section_area_m2``, ``wheel_volume_m3``, ``wheel_mass_kg``,
``n_nodes``, ``n_elements``, flat rim-face widths, contact point), and those of
the wheelset record prefixed ``wheelset_``; ``rho_kg_m3`` of ``wheel_steel``.
The 3D wheel of the verification keeps its own record (``wheel_solid.json``),
so that this summary never depends on whether ``make verify`` ran.
"""

from __future__ import annotations

import argparse
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from geometry.wheel import load_wheel
from pipeline.core.errors import ParameterError, ResultError
from pipeline.core.io import provenance, read_json, write_summary
from pipeline.core.materials import solid

MESH_NAMES = {"section": "wheel_section", "wheelset_section": "wheelset_section"}


def summary(output: Path, geometry, params: Mapping[str, Any]) -> dict[str, Any]:
    """Merge the per-mesh records found beside ``output`` into a flat summary."""
    folder = output.parent
    values: dict[str, Any] = {}
    inputs = [geometry]
    for kind, prefix in (("section", ""), ("wheelset_section", "wheelset_")):
        rec_path = folder / f"{MESH_NAMES[kind]}.json"
        if not rec_path.exists():
            raise ResultError(f"{rec_path}: missing; build it with "
                              f"`make {folder / MESH_NAMES[kind]}.msh`")
        inputs.append(rec_path)
        rec = read_json(rec_path)
        for k, v in rec.items():
            if k.startswith("_") or isinstance(v, (dict, list)):
                continue
            key = k if prefix == "" or k.startswith(prefix) else prefix + k
            values[key] = v
    values["rho_kg_m3"] = solid("wheel_steel").rho
    prov = provenance(inputs, params)
    write_summary(folder.name, values, prov, results=folder.parent)
    return values


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``modal mesh-summary``."""
    parser.add_argument("--geometry", default="geometry/wheel.toml", help="wheel parameter file")
    parser.add_argument("--out", default="results/mesh/summary.json",
                        help="output file, named summary.json, beside the mesh records")


def main(args: argparse.Namespace) -> None:
    """Run ``modal mesh-summary``."""
    output = Path(args.out)
    if output.name != "summary.json":
        raise ParameterError(f"--out {output}: the summary must be named summary.json")
    summary(output, args.geometry, load_wheel(args.geometry))
