"""Stage ``mesh``: the wheel(set) meshes, their measured size and mass, and Fig 0.

Card
----
Inputs: ``geometry/wheel.toml`` (validated by :func:`geometry.wheel.load_wheel`
before gmsh runs), ``params/materials.toml`` (``wheel_steel`` density ρ,
paper Table 2).

Kinds (``--kind``):

``section``           2D meridional section of the free wheel, x = r, y = axial (m),
                      P2 triangles -> ``results/mesh/wheel_section.msh``
``wheelset_section``  the free wheelset section (two wheels + axle)
                      -> ``results/mesh/wheelset_section.msh``
``solid``             the 3D free wheel, P2 tetrahedra -> ``results/mesh/wheel_solid.msh``
``summary``           merges the per-mesh records into ``results/mesh/summary.json``
``figure``            Fig 0, the section with its named faces
                      -> ``results/figures/fig00_wheel_section.png``

Every mesh ``<name>.msh`` is written atomically together with a record
``<name>.json`` (provenance: hashes of the geometry file and parameters) of
what was measured on it:

* section area A (m²), exact geometry (OCC) and integrated over the P2 mesh
  (Gauss quadrature of the element Jacobians);
* wheel volume by Pappus' second theorem V = 2π ∫ r dA (m³) on the mesh, and
  for the solid ∫ dV over the P2 tetrahedra;
* mass m = ρ V (kg), ρ of ``wheel_steel``;
* node and element counts.

``summary.json`` is flat: the keys of the section record unprefixed
(``section_area_m2``, ``wheel_volume_m3``, ``wheel_mass_kg``, ``n_nodes``,
``n_elements``, flat rim-face widths, contact point), and those of the
wheelset and solid records prefixed ``wheelset_`` and ``solid_``. Its Make
rule depends on all three meshes, so it is always complete.

Command line::

    python -m pipeline.modal.mesh --geometry geometry/wheel.toml --kind section \
        --out results/mesh/wheel_section.msh [--h 0.01] [--order 2]
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from pipeline.core.cli import run
from pipeline.core.errors import ParameterError, ResultError
from pipeline.core.io import provenance, read_json, write_json, write_summary
from pipeline.core.materials import MATERIALS, solid

KINDS = ("section", "wheelset_section", "solid", "summary", "figure")
MESH_NAMES = {"section": "wheel_section", "wheelset_section": "wheelset_section",
              "solid": "wheel_solid"}


def measure_mesh(path: str | Path, dim: int) -> dict[str, float]:
    """Integrate 1 and r over the mesh of dimension ``dim`` (Gauss, element Jacobians).

    Returns ``measure`` (area m² for dim 2, volume m³ for dim 3), ``pappus_m3``
    (2π ∫ r dA, dim 2) and ``min_detJ`` (> 0 for valid curved elements).
    """
    from geometry.wheel import gmsh_session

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


def main(geometry: str | Path, kind: str, output: str | Path, h: float | None = None,
         order: int = 2) -> dict[str, Any]:
    """Build one mesh kind (or the summary, or the figure) and write it to ``output``."""
    from geometry.wheel import build_section, build_solid, load_wheel

    if kind not in KINDS:
        raise ParameterError(f"--kind {kind!r}: expected one of {', '.join(KINDS)}")
    if h is not None and not 1e-4 <= h <= 0.2:
        hint = " (looks like millimetres; sizes are in metres)" if 1.0 <= h <= 200.0 else ""
        raise ParameterError(f"--h = {h} m is outside [0.0001, 0.2] m{hint}")
    if order not in (1, 2):
        raise ParameterError(f"--order = {order}: expected 1 or 2")
    params = load_wheel(geometry)          # validates everything before gmsh runs
    rho = solid("wheel_steel").rho
    output = Path(output)
    if kind == "summary":
        if output.name != "summary.json":
            raise ParameterError(f"--out {output}: the summary must be named summary.json")
        return _summary(output, geometry, params)
    if kind == "figure":
        return _figure(output, geometry, params)
    if output.suffix != ".msh":
        raise ParameterError(f"--out {output}: a mesh file must end in .msh")
    prov = provenance([geometry, MATERIALS], {**params, "h_m": h, "order": order, "kind": kind})
    if kind == "solid":
        info = build_solid(params, output, h=h, order=order)
        m = measure_mesh(output, 3)
        rec = {"wheel_volume_occ_m3": info["volume_m3"], "wheel_volume_m3": m["measure"],
               "wheel_mass_kg": rho * m["measure"], "min_detJ": m["min_detJ"],
               "n_nodes": info["n_nodes"], "n_elements": info["n_elements"]}
    else:
        ws = kind == "wheelset_section"
        info = build_section(params, output, h=h, order=order, wheelset=ws)
        m = measure_mesh(output, 2)
        rec = {"n_nodes": info["n_nodes"], "n_elements": info["n_elements"],
               "min_detJ": m["min_detJ"]}
        if not ws:
            rec.update(section_area_occ_m2=info["area_m2"], centroid_r_m=info["centroid_r_m"],
                       contact_r_m=info["contact_r_m"], contact_y_m=info["contact_y_m"])
            for name, (lo, hi, y) in info["flat_faces"].items():
                rec[f"{name}_flat_width_m"] = hi - lo
                rec[f"{name}_r_lo_m"] = lo
                rec[f"{name}_y_m"] = y
        if ws:  # the mesh integrates both wheels and the axle
            rec["wheelset_area_m2"] = m["measure"]
            rec["wheelset_volume_m3"] = m["pappus_m3"]
            rec["wheelset_mass_kg"] = rho * m["pappus_m3"]
            rec["axle_volume_m3"] = info["axle_volume_m3"]
            rec["wheel_volume_m3"] = info["volume_m3"]
            rec["wheel_mass_kg"] = rho * info["volume_m3"]
        else:
            rec["section_area_m2"] = m["measure"]
            rec["wheel_volume_m3"] = m["pappus_m3"]
            rec["wheel_volume_occ_m3"] = info["volume_m3"]
            rec["wheel_mass_kg"] = rho * m["pappus_m3"]
    h_key = "mesh.solid_size_m" if kind == "solid" else "mesh.size_m"
    rec["h_m"] = h if h is not None else params[h_key]
    rec["n_straightened"] = info["n_straightened"]
    rec["order"] = order
    write_json(output.with_suffix(".json"), rec, prov)
    return rec


def _summary(output: Path, geometry, params: Mapping[str, Any]) -> dict[str, Any]:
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


def _figure(output: Path, geometry, params: Mapping[str, Any]) -> dict[str, Any]:
    """Draw Fig 0: (a) the wheel section by physical group; (b) the free wheelset section.

    Panel (a) also marks the flat rim faces (with the patch widths they must
    carry, Table 6) and the contact point (Table 1).
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from geometry.wheel import (
        _sample_segment,
        contact_point,
        flat_faces,
        mirror_plane_y,
        section_outlines,
    )

    from pipeline.core.io import atomic_path

    segs = section_outlines(params)["wheel"]
    names = list(dict.fromkeys(s.name for s in segs))
    cmap = plt.get_cmap("tab20")
    fig, (ax, bx) = plt.subplots(2, 1, figsize=(7.0, 10.0), height_ratios=[3.2, 1.0])
    for i, name in enumerate(names):
        col = cmap(i % 20)
        first = True
        for s in segs:
            if s.name != name:
                continue
            pts = _sample_segment(s, 200)
            ax.plot(pts[:, 1] * 1e3, pts[:, 0] * 1e3, color=col, lw=2.2,
                    label=name if first else None)
            first = False
    rc, yc = contact_point(params)
    ax.plot([yc * 1e3], [rc * 1e3], "k*", ms=12, label=f"contact (y = x_c = {yc * 1e3:.1f} mm)")
    for name, (lo, hi, y) in flat_faces(params).items():
        need = params["rim.patch_width_field_m" if "field" in name else "rim.patch_width_flange_m"]
        off = 4.0 if "field" in name else -4.0
        ax.annotate("", xy=(y * 1e3 + off, hi * 1e3), xytext=(y * 1e3 + off, lo * 1e3),
                    arrowprops={"arrowstyle": "<->", "color": "0.3"})
        ax.text(y * 1e3 + 2 * off, 0.5 * (lo + hi) * 1e3,
                f"flat {1e3 * (hi - lo):.1f} mm\n(patch {1e3 * need:.0f} mm)",
                ha="left" if off > 0 else "right", va="center", fontsize=8)
    ax.axhline(params["tread.rolling_radius_m"] * 1e3, color="0.6", ls=":", lw=0.8)
    ax.axvline(0.0, color="0.6", ls=":", lw=0.8)
    ax.set_xlabel("axial coordinate y (mm), +y toward the field side")
    ax.set_ylabel("radius r (mm)")
    ax.set_title("(a) UIC 920 mm freight wheel: meridional section and named faces", fontsize=10)
    ax.set_aspect("equal")
    ax.set_xlim(-190, 190)
    ax.legend(fontsize=7, loc="center right", ncol=1, frameon=True)
    ax.grid(True, lw=0.3, alpha=0.5)
    # (b) the wheelset
    ws = section_outlines(params, wheelset=True)
    colours = {"wheel_1": "C3", "wheel_2": "C0", "axle": "0.35"}
    for sname, ssegs in ws.items():
        pts = np.vstack([_sample_segment(s, 60) for s in ssegs])
        bx.fill(pts[:, 1] * 1e3, pts[:, 0] * 1e3, color=colours[sname], alpha=0.35, lw=0)
        bx.plot(pts[:, 1] * 1e3, pts[:, 0] * 1e3, color=colours[sname], lw=0.8, label=sname)
    ym = mirror_plane_y(params)
    bx.axvline(ym * 1e3, color="0.5", ls="--", lw=0.8)
    bx.text(ym * 1e3, 30, " symmetry plane", fontsize=7, color="0.3")
    bx.plot([yc * 1e3], [rc * 1e3], "k*", ms=8)
    bx.set_aspect("equal")
    bx.set_xlabel("axial coordinate y (mm)")
    bx.set_ylabel("r (mm)")
    bx.set_title(f"(b) free wheelset section, back-to-back "
                 f"{params['wheelset.back_to_back_m'] * 1e3:.0f} mm", fontsize=10)
    bx.legend(fontsize=7, loc="upper center", ncol=3)
    bx.set_ylim(0, 560)
    bx.grid(True, lw=0.3, alpha=0.5)
    fig.tight_layout()
    with atomic_path(output) as tmp:
        fig.savefig(tmp, dpi=200, format="png")
    plt.close(fig)
    return {"figure": str(output)}


def cli(argv: list[str] | None = None) -> dict[str, Any]:
    """Parse the command line and run :func:`main`."""
    ap = argparse.ArgumentParser(prog="python -m pipeline.modal.mesh", description=__doc__.split("\n")[0])
    ap.add_argument("--geometry", default="geometry/wheel.toml", help="wheel parameter file")
    ap.add_argument("--kind", required=True, choices=KINDS)
    ap.add_argument("--out", required=True, help="output file (.msh, summary.json or .png)")
    ap.add_argument("--h", type=float, default=None, help="bulk element size override (m)")
    ap.add_argument("--order", type=int, default=2, help="element order (1 or 2)")
    a = ap.parse_args(argv)
    return main(a.geometry, a.kind, a.out, h=a.h, order=a.order)


if __name__ == "__main__":
    raise SystemExit(run(cli))
