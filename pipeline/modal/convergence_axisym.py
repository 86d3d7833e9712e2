"""Action ``modal convergence``: h- and p-refinement of the axisymmetric free wheelset.

Card
----
The modes (0,0), (2,0), (3,0), (4,0) (lowest axial, no nodal circle) of the
free wheelset on meshes of the production builder with every size scaled by
h / ``mesh.size_m`` (h = bulk size, m; built in the output's folder and removed),
with P1, P2 and P3 elements (P3 only down to ``p3_h_min``). For each order the
three finest meshes give the observed order and the Richardson value
(pipeline.modal.richardson); the reference f∞ is the extrapolation of P2 (it
has the finest meshes; the P3 extrapolation is reported beside it as a
cross-check). ``P2_h_0.1pct_m``: the largest h at which every mode of the P2
model is within 0.1 % of f∞, the criterion that chose the production
``mesh.size_m``; ``P2_all_from_above``: convergence from above (a conforming
displacement model is too stiff).

Output (``--out``): results/modal/convergence_axisym.json with the table per
order and size, the reference and the summary; its figure is the action
``fig-conv-axisym``.
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Sequence
from pathlib import Path

from geometry.wheel import load_wheel
from pipeline.core import materials
from pipeline.core.io import provenance, write_json
from pipeline.modal.axisym_model import build_model
from pipeline.modal.axisym_study import axial_n0, mesh_section
from pipeline.modal.richardson import richardson

CONV_MODES = ((0, 0), (2, 0), (3, 0), (4, 0))


def _refine(params, tmp: Path, h_list, orders, p3_h_min: float, wheelset: bool) -> dict:
    """Solve every (order, size) of the study; return {order: {h: row}}."""
    steel = materials.solid("wheel_steel")
    ms = [m for m, _ in CONV_MODES]
    table: dict[str, dict] = {}
    for h in h_list:
        sec = mesh_section(params, tmp, h, wheelset)
        for p in orders:
            if p == 3 and h < p3_h_min:
                continue
            t0 = time.perf_counter()
            model = build_model(sec, steel.E, steel.nu, steel.rho, p)
            fr = axial_n0(model, ms)
            table.setdefault(str(p), {})[f"{h:.4f}"] = {
                "h_m": h, "ndof": model.ndof, "wall_s": time.perf_counter() - t0,
                **{f"f_hz_{m}_{n}": fr.get((m, n), float("nan")) for m, n in CONV_MODES}}
            txt = ", ".join(f"({m},{n}) {fr.get((m, n), float('nan')):.2f}"
                            for m, n in CONV_MODES)
            print(f"[convergence] P{p} h = {h:.4f} m: {model.ndof} DOF, {txt}", flush=True)
    tmp.unlink(missing_ok=True)
    return table


def _analyse(table: dict, ref_order: int, tol: float) -> tuple[dict, dict]:
    """Observed orders, Richardson values and errors; returns (reference, summary).

    Adds ``rel_err`` and ``max_rel_err`` to every row of ``table``.
    """
    ref_p = str(ref_order) if str(ref_order) in table else str(max(int(p) for p in table))
    summary = {}
    for p, rows in table.items():
        hs = [rows[k]["h_m"] for k in rows]
        for m, n in CONV_MODES:
            key = f"f_hz_{m}_{n}"
            fs = [rows[k][key] for k in rows]
            order, finf = richardson(fs, hs)
            summary[f"P{p}_{key}_observed_order"] = order
            summary[f"P{p}_{key}_richardson"] = finf
    f_ref = {f"f_hz_{m}_{n}": summary[f"P{ref_p}_f_hz_{m}_{n}_richardson"] for m, n in CONV_MODES}
    for rows in table.values():
        for row in rows.values():
            row["rel_err"] = {key: (row[key] - f_ref[key]) / f_ref[key] for key in f_ref}
            row["max_rel_err"] = max(abs(v) for v in row["rel_err"].values())
    ok = [rows["h_m"] for rows in table.get("2", {}).values() if rows["max_rel_err"] < tol]
    summary["P2_h_0.1pct_m"] = max(ok) if ok else float("nan")
    summary["P2_all_from_above"] = all(v >= -1e-6 for row in table.get("2", {}).values()
                                       for v in row["rel_err"].values())
    return {"order": int(ref_p), **f_ref}, summary


def convergence(geometry: str | Path, out_json: str | Path,
                h_list: Sequence[float] = (0.036, 0.024, 0.018, 0.012, 0.009),
                orders: Sequence[int] = (1, 2, 3), p3_h_min: float = 0.012,
                wheelset: bool = True, tol: float = 1e-3, ref_order: int = 2) -> dict:
    """Run the study (module card) and write ``out_json``; return its content."""
    params = load_wheel(geometry)
    tmp = Path(out_json).parent / ".conv_mesh.msh"
    table = _refine(params, tmp, h_list, orders, p3_h_min, wheelset)
    out: dict = {"h_list_m": list(h_list), "orders": list(orders), "table": table}
    out["reference"], out["summary"] = _analyse(table, ref_order, tol)
    write_json(out_json, out, provenance([geometry], {"h_list_m": list(h_list),
                                                     "orders": list(orders), "tol": tol}))
    return out


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``modal convergence``."""
    parser.add_argument("--geometry", default="geometry/wheel.toml", help="wheel parameter file")
    parser.add_argument("--out", default="results/modal/convergence_axisym.json",
                        help="output JSON file")
    parser.add_argument("--h", type=float, nargs="+", default=None,
                        help="bulk sizes h (m), coarse to fine (default 36 to 9 mm)")


def main(args: argparse.Namespace) -> None:
    """Run ``modal convergence``."""
    kw = {} if args.h is None else {"h_list": tuple(args.h)}
    convergence(args.geometry, args.out, **kw)
