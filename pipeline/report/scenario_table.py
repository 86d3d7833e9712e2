"""Report section: per shunt scenario, the paper's added damping against the coupled circuits.

Reads ``<paper case>/scenarios/summary.json`` (``report compare``): the SPL
reductions ΔL at 1 m in the bands of (2,0) and (3,0), the RMS wheel lateral
velocity and the damping of (2,0) and (3,0), each by the paper's method (added
damping) and by the wheel + circuits as one linear model; the paper's
reductions (§4.2) beside them, from params/paper_values.toml. Lists where the
two models differ by more than ``DL_DIFF_DB`` in a band or ``ZETA_DIFF_REL`` in
damping. Output: Markdown lines.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from pipeline.core.io import read_json
from pipeline.report.scenario_data import LABELS

DL_DIFF_DB = 3.0  # "the two models differ" in a mode's band (dB)
ZETA_DIFF_REL = 0.2  # "the two models differ" in a mode's least damping (relative)
MODES = ("2_0", "3_0")

HEAD = ["## Scenarios (paper case): the paper's added damping against fully coupled circuits",
        "",
        "ΔL = SPL at 1 m without shunts minus with, in the third-octave band of the mode; "
        "ζ: damping of the mode, the paper's method (eq 1 + Table 8 analogue) against the "
        "least damped eigenvalue of the wheel + circuits (pipeline.scenarios.coupled).", "",
        "| scenario | ΔL (2,0) added / coupled / paper (dB) | ΔL (3,0) added / coupled / paper "
        "(dB) | v_lat RMS added / coupled (m/s) | ζ (2,0) added / coupled | ζ (3,0) added / "
        "coupled |", "|---|---|---|---|---|---|"]


def _g(d: dict, key: str) -> str:
    v = d.get(key)
    return f"{v:.3g}" if isinstance(v, (int, float)) else "—"


def _row(d: dict, s_: str, ref_of: dict) -> str:
    cells = [LABELS[s_]]
    for lab in MODES:
        ref = ref_of.get(f"spl_reduction_db_{s_}_{lab}")
        cells.append(f"{_g(d, f'spl_reduction_db_{s_}_{lab}')} / "
                     f"{_g(d, f'spl_reduction_db_{s_}_{lab}_coupled')} / "
                     f"{'—' if ref is None else f'{ref:g}'}")
    cells.append(f"{_g(d, f'v_lat_rms_m_per_s_{s_}')} / "
                 f"{_g(d, f'v_lat_rms_m_per_s_{s_}_coupled')}")
    for lab in MODES:
        cells.append(f"{_g(d, f'zeta_paper_method_{lab}_{s_}')} / "
                     f"{_g(d, f'zeta_least_coupled_{lab}_{s_}')}")
    return "| " + " | ".join(cells) + " |"


def _notes(d: dict) -> list[str]:
    """Where the added-damping shortcut and the coupled circuits differ."""
    notes = []
    for s_ in LABELS:
        for lab in MODES:
            a = d.get(f"spl_reduction_db_{s_}_{lab}")
            c = d.get(f"spl_reduction_db_{s_}_{lab}_coupled")
            if isinstance(a, float) and isinstance(c, float) and abs(a - c) > DL_DIFF_DB:
                notes.append(f"- {LABELS[s_]}, ({lab.replace('_', ',')}): ΔL {a:.1f} dB with added "
                             f"damping, {c:.1f} dB with the circuits.")
            za = d.get(f"zeta_paper_method_{lab}_{s_}")
            zc = d.get(f"zeta_least_coupled_{lab}_{s_}")
            if (isinstance(za, float) and isinstance(zc, float) and zc > 0
                    and abs(za / zc - 1) > ZETA_DIFF_REL):
                notes.append(f"- {LABELS[s_]}, ({lab.replace('_', ',')}): ζ {za:.3g} (added) "
                             f"against {zc:.3g}, the least damped eigenvalue of the wheel + "
                             "circuits (a tuned RL splits the mode in two: the shortcut's single "
                             "ζ describes neither).")
    return notes


def scenario_section(results: Path, rows: list[dict[str, Any]] = ()) -> list[str]:
    """Per scenario: SPL reductions and wheel velocity, paper's method vs coupled circuits."""
    ref_of = {r["ours"].split(":", 1)[1]: r["paper"] for r in rows
              if r["ours"].startswith("scenarios/summary.json:")}
    p = results / "scenarios" / "summary.json"
    if not p.exists():
        return ["## Scenarios", "", "`results/scenarios/summary.json` not computed yet.", ""]
    d = read_json(p)
    out = list(HEAD)
    out += [_row(d, s_, ref_of) for s_ in LABELS if s_ != "baseline"]
    out += ["", f"Baseline wheel lateral velocity RMS: {_g(d, 'v_lat_rms_m_per_s_baseline')} m/s "
            f"over the last {_g(d, 'analysis_window_s')} s.", ""]
    out += ["Where the added-damping shortcut and the coupled circuits differ "
            f"(> {DL_DIFF_DB:g} dB in a mode's band, or > {100 * ZETA_DIFF_REL:g} % in its "
            "least damping):", ""]
    out += (_notes(d) or ["- nowhere in this run."]) + [""]
    return out
