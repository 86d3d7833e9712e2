"""Action ``modal convergence3d``: h- and p-refinement of the 3D free wheel.

Card
----
For each bulk size h the wheel is meshed by the production builder with
every size scaled by h / ``mesh.solid_size_m`` (tread, web, curvature
sizing; the flange cap dropped: geometry.wheel_mesh.build_solid with
``similar``), curved P2: a geometrically similar family whose member
h = solid_size_m is the production mesh. Each mesh is solved with P2 on the
curved mesh and with P1 on its straight vertices (p-refinement; the P1 modes
are lifted exactly into P2, pipeline.modal.solid_model.lift_p1_to_p2, to be
classified the same way). Per mode of :data:`CONV_MODES` the observed order,
the Richardson value f∞ (pipeline.modal.richardson), each mesh's error
|f − f∞|/f∞ and the size at which the fitted error C h^p drops below 0.1 %
are reported, and (with ``--section``) f∞ against the axisymmetric model.
The meshes are built in a temporary folder, removed afterwards.

Output (``--out``): results/modal/convergence_3d.json.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np

from geometry.wheel import load_wheel
from geometry.wheel_mesh import build_solid
from pipeline.core import materials
from pipeline.core.errors import ParameterError
from pipeline.core.io import provenance, write_json
from pipeline.modal.richardson import observed_order
from pipeline.modal.solid3d import axisym_reference, run_case
from pipeline.modal.solid_model import load_solid

#: The modes of the study: (2,0), (3,0), (4,0) and the two lowest web-bending
#: modes (n = 1), whose error limits the 3D-axisymmetric agreement. (0,0) of
#: the wheelset (the wheels' umbrella mode against the axle) has no elastic
#: counterpart on the free wheel modelled here: m = 0, n = 0 axial is its rigid
#: translation.
CONV_MODES = ((2, 0, "axial"), (3, 0, "axial"), (4, 0, "axial"),
              (0, 1, "axial"), (1, 1, "axial"))


def _mesh_row(params, path: Path, h: float, steel, fmax_hz: float, solver: str) -> dict:
    """Mesh size h, solve it with P2 (curved) and P1 (straight); return the row."""
    t0 = time.perf_counter()
    info = build_solid(params, path, h=h, similar=True)
    row = {"h_m": h, "n_nodes": info["n_nodes"], "mesh_s": time.perf_counter() - t0,
           "n_straightened": info["n_straightened"]}
    for tag, order in (("", 2), ("p1_", 1)):
        s3 = load_solid(path, curved=order == 2)
        c = run_case(s3, steel, fmax_hz * (1.5 if order == 1 else 1.0), "free", solver,
                     m_max=8, n_theta=24, order=order)
        row[f"{tag}n_dof"] = c["n_dof"]
        row[f"{tag}timings_s"] = c["timings"]
        for (m, n, fam) in CONV_MODES:
            sel = (c["m_nd"] == m) & (c["n_nc"] == n) & (c["family"] == fam)
            row[f"{tag}f_hz_{m}_{n}"] = float(c["f_hz"][sel].min()) if sel.any() else None
        print(f"[modal3d converge] P{order}, h = {h:.4f} m, {c['n_dof']} DOF: " + ", ".join(
            f"{k[len(tag) + 5:]} {v:.2f}" for k, v in row.items()
            if k.startswith(f"{tag}f_hz") and v), flush=True)
        del c, s3
    return row


def _study(rows: list[dict], hh: np.ndarray, key: str):
    """Observed order and Richardson value of one mode's sequence; returns (rec, f, ok)."""
    f = np.array([np.nan if r[key] is None else r[key] for r in rows])
    ok = np.isfinite(f)
    rec: dict = {"f_hz": f.tolist()}
    if ok.sum() >= 3:
        p, finf = observed_order(hh[ok], f[ok])
        rec.update({"observed_order_h": p, "f_richardson_hz": finf,
                    "rel_error": ((f - finf) / finf).tolist(),
                    "from_above": bool(np.all(f[ok] >= finf))})
        if np.isfinite(p):
            C = (f[ok][-1] - finf) / hh[ok][-1] ** p
            rec["h_for_0p1_percent_m"] = float((1e-3 * finf / abs(C)) ** (1.0 / p))
    return rec, f, ok


def _against_axisym(rec: dict, ax: dict, m: int, nn: int, fam: str, f, ok) -> None:
    """Add the axisymmetric frequency of (m, nn, fam) and the 3D errors against it."""
    sel = (ax["m_nd"] == m) & (ax["n_nc"] == nn) & (ax["family"] == fam)
    if sel.any():
        fa = float(ax["f_hz"][sel].min())
        rec["f_axisym_hz"] = fa
        rec["finest_vs_axisym_rel"] = (f[-1] - fa) / fa if ok[-1] else None
        if "f_richardson_hz" in rec and np.isfinite(rec["f_richardson_hz"]):
            rec["richardson_vs_axisym_rel"] = (rec["f_richardson_hz"] - fa) / fa


def convergence(geometry: str | Path, sizes_m: list[float], out_json: str | Path,
                section_path: str | Path | None = None, fmax_hz: float = 2200.0,
                solver: str = "auto", work_dir: str | Path | None = None) -> dict:
    """Run the study (module card) and write ``out_json``; return its content."""
    params = load_wheel(geometry)
    steel = materials.solid("wheel_steel")
    with tempfile.TemporaryDirectory(dir=work_dir) as tmp:
        rows = [_mesh_row(params, Path(tmp) / f"solid_{h:.4f}.msh", h, steel, fmax_hz, solver)
                for h in sizes_m]
    ax = axisym_reference(section_path, steel, fmax_hz) if section_path else None
    out: dict = {"geometry": str(geometry), "meshes": rows, "modes": {},
                 "family": "production builder, every size scaled by h / mesh.solid_size_m",
                 "production_h_m": params["mesh.solid_size_m"]}
    hh = np.array([r["h_m"] for r in rows], float)
    for (m, nn, fam) in CONV_MODES:
        key = f"f_hz_{m}_{nn}"
        rec, f, ok = _study(rows, hh, key)
        rec["p1"] = _study(rows, hh, "p1_" + key)[0]
        if ax is not None:
            _against_axisym(rec, ax, m, nn, fam, f, ok)
        out["modes"][key] = rec
    inputs = [geometry] + ([section_path] if section_path else [])
    write_json(out_json, out, provenance(inputs, {"sizes_m": list(sizes_m), "fmax_hz": fmax_hz}))
    return out


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``modal convergence3d``."""
    parser.add_argument("--geometry", default="geometry/wheel.toml", help="wheel parameter file")
    parser.add_argument("--sizes", type=float, nargs="+", required=True,
                        help="bulk element sizes h (m), coarse to fine")
    parser.add_argument("--section", default=None, help="section mesh (axisymmetric check)")
    parser.add_argument("--out", required=True, help="output JSON file")
    parser.add_argument("--fmax-hz", type=float, default=2200.0, help="highest frequency (Hz)")


def main(args: argparse.Namespace) -> None:
    """Run ``modal convergence3d``."""
    if any(not 0.005 <= h <= 0.2 for h in args.sizes):
        raise ParameterError(f"--sizes {args.sizes}: each h must lie in [0.005, 0.2] m")
    convergence(args.geometry, args.sizes, args.out, args.section, args.fmax_hz)
