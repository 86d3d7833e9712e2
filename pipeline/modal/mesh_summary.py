"""Action ``modal mesh-summary``: the per-mesh records merged into results/mesh/summary.json.

Card
----
Reads the records ``wheel_section.json``, ``wheelset_section.json`` and
``wheel_solid.json`` beside ``--out`` (pipeline.modal.mesh; the section one is
required, the others are merged when present). ``summary.json`` is flat: the
keys of the section record unprefixed (``section_area_m2``,
``wheel_volume_m3``, ``wheel_mass_kg``, ``n_nodes``, ``n_elements``, flat
rim-face widths, contact point), and those of the wheelset and solid records
prefixed ``wheelset_`` and ``solid_``; ``rho_kg_m3`` of ``wheel_steel``. Its
Make rule depends on all three meshes, so it is always complete.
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

MESH_NAMES = {"section": "wheel_section", "wheelset_section": "wheelset_section",
              "solid": "wheel_solid"}


def summary(output: Path, geometry, params: Mapping[str, Any]) -> dict[str, Any]:
    """Merge the per-mesh records found beside ``output`` into a flat summary."""
    folder = output.parent
    values: dict[str, Any] = {}
    inputs = [geometry]
    for kind, prefix in (("section", ""), ("wheelset_section", "wheelset_"), ("solid", "solid_")):
        rec_path = folder / f"{MESH_NAMES[kind]}.json"
        if not rec_path.exists():
            if kind == "section":
                raise ResultError(f"{rec_path}: missing; build it with "
                                  f"`make {folder / MESH_NAMES[kind]}.msh`")
            continue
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
