"""Action ``report compare``: the scenario comparison's numbers, ``<root>/scenarios/summary.json``.

Per operating case (its results root): for the baseline and every shunt
scenario, with the paper's added damping and with the circuits as states, the
RMS wheel velocities over the analysis window and the SPL reductions at 1 m in
the bands of (2,0) and (3,0) (pipeline.report.scenario_data); the damping of the
coupled models (``coupled/<s>/summary.json``); the largest reductions of the
Fig 20 maps. The figures of the comparison (Figs 16-19, 21) are their own actions.

Inputs: the per-scenario results under ``--results`` (and ``--coupled-results``),
``--modal-summary`` (f of (2,0), (3,0)), ``--fig20`` (optional). Output: ``--out``
(JSON, flat).
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

import numpy as np

from pipeline.core.errors import ResultError
from pipeline.core.io import provenance, read_npz, write_json
from pipeline.report.scenario_data import (
    WINDOW_S,
    collect,
    mode_frequencies,
    reductions,
    rms,
    window,
)


def _velocities(data: dict, length_s: float) -> dict[str, float]:
    """RMS lateral and vertical wheel velocities per scenario (added damping, coupled)."""
    summ: dict[str, float] = {}
    for tag, store in (("", data["responses"]), ("_coupled", data["coupled"])):
        for s, r in store.items():
            m = window(r["t_s"], length_s=length_s)
            summ[f"v_lat_rms_m_per_s_{s}{tag}"] = rms(r["v_wheel"][m, 0])
            summ[f"v_vert_rms_m_per_s_{s}{tag}"] = rms(r["v_wheel"][m, 1])
    b = summ.get("v_vert_rms_m_per_s_baseline", 0.0)
    if b > 0:
        summ["v_lat_over_v_vert_wheel_baseline"] = summ["v_lat_rms_m_per_s_baseline"] / b
    return summ


def summary(data: dict, f_modes: dict[str, float], length_s: float) -> dict[str, Any]:
    """Return the comparison's numbers from the collected inputs."""
    summ: dict[str, Any] = {"analysis_window_s": length_s}
    summ.update(_velocities(data, length_s))
    bands = data["bands"]
    summ.update(reductions(bands, f_modes))
    if "baseline" in bands:
        red_c = reductions({"baseline": bands["baseline"], **data["bands_c"]}, f_modes)
        summ.update({k + "_coupled": v for k, v in red_c.items()})
    for s, e in data["eig"].items():
        summ.update({f"{k}_{s}": v for k, v in e.items() if not k.startswith("_")})
    return summ


def compare(results: str | Path, scenarios: list[str], out_summary: str | Path,
            length_s: float = WINDOW_S, fig20_npz: str | Path | None = None,
            modal_summary: str | Path | None = None,
            coupled_results: str | Path | None = None) -> dict[str, Any]:
    """Write ``<root>/scenarios/summary.json`` from the per-scenario results; return it.

    ``results``: the root of one operating case's results (``results`` for the
    as-printed case, ``results/paper_case``); ``modal_summary`` defaults to
    ``results/modal/summary.json``; ``coupled_results`` is where
    ``coupled/<s>/summary.json`` lie (default ``results``).
    """
    root = Path(results)
    data, inputs = collect(root, scenarios, coupled_results)
    if "baseline" not in data["responses"]:
        raise ResultError(f"{root}/squeal/baseline/contact.npz: missing; the comparison needs it")
    mp = Path(modal_summary) if modal_summary is not None else root / "modal" / "summary.json"
    summ = summary(data, mode_frequencies(mp), length_s)
    if fig20_npz is not None and Path(fig20_npz).exists():
        arr, _ = read_npz(fig20_npz)
        inputs.append(Path(fig20_npz))
        summ["spl_reduction_near_max_db"] = float(np.max(arr["reduction_db"][0]))
        summ["spl_reduction_far_max_db"] = float(np.max(arr["reduction_db"][1]))
    op = data["responses"]["baseline"].get("_operating_point")
    write_json(out_summary, summ, provenance(inputs, {"window_s": length_s,
                                                      "operating_point": op}))
    return summ


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Options of ``python -m pipeline report compare``."""
    p.add_argument("--results", default="results", help="results root of the operating case")
    p.add_argument("--scenarios", nargs="+", required=True, help="baseline and the shunt cases")
    p.add_argument("--window-s", type=float, default=WINDOW_S,
                   help="analysis window at the end of each record (s)")
    p.add_argument("--fig20", default=None,
                   help="the acoustic stage's reduction maps (compare_*.npz), optional")
    p.add_argument("--modal-summary", default=None,
                   help="results/modal/summary.json (default: under --results)")
    p.add_argument("--coupled-results", default=None,
                   help="root of coupled/<s>/summary.json (default: --results)")
    p.add_argument("--out", required=True, help="the JSON to write (<root>/scenarios/summary.json)")


def main(args: argparse.Namespace) -> None:
    """Write the scenario comparison's summary."""
    compare(args.results, args.scenarios, args.out, args.window_s, args.fig20,
            args.modal_summary, args.coupled_results)
