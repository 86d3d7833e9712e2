"""Report sections on the operating cases: the paper | the paper case | eq 7-9 as printed.

Reads only generated summaries (``results/regimes/summary.json``, each case's
``squeal/``, ``acoustic/`` and ``scenarios/summary.json``) and the paper's values
(handed over by the report, pipeline.report.values); writes Markdown lines. The
"why" cells are built from the same numbers: which root grows fastest and who
leads it (the regime map), whether the limit cycle is that root, whether a
shunted mode is made stable.
"""

from __future__ import annotations

import tomllib
from pathlib import Path
from typing import Any

from pipeline.core.io import read_json
from pipeline.core.paths import PARAMS
from pipeline.report.values import lookup, paper_row

CASES = (("paper_case", "paper case"), ("as_printed", "as printed"))
#: a transient's spectral peak "is" the map's fastest root within this relative frequency
AGREE_REL = 0.03
PAPER_CASE_FILE = PARAMS / "paper_case.toml"
#: our key of Table 1's friction slope (its paper value is in params/paper_values.toml)
TABLE1_SLOPE = "params/curving.toml:curving.friction_slope_table1"


def case_root(results: Path, case: str) -> Path:
    """Results root of an operating case (the as-printed case is ``results`` itself)."""
    return results / "paper_case" if case == "paper_case" else results


def _read(path: Path) -> dict:
    return read_json(path) if path.exists() else {}


def _num(v, fmt="{:.3g}") -> str:
    return fmt.format(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else "—"


def _mode(label) -> str:
    if not isinstance(label, str):
        return "—"
    if label == "rail":
        return "rail"
    parts = label.split("_")
    fam = f" {parts[2]}" if len(parts) > 2 else ""
    return f"({parts[0]},{parts[1]}){fam}" if len(parts) >= 2 else label


def _case_data(results: Path, case: str) -> dict[str, dict]:
    root = case_root(results, case)
    return {"squeal": _read(root / "squeal" / "baseline" / "summary.json"),
            "acoustic": _read(root / "acoustic" / "summary.json"),
            "scenarios": _read(root / "scenarios" / "summary.json")}


def _dominant(sq: dict) -> str:
    labs = [sq.get(f"spectral_peak_{k}_nearest_mode") for k in (1, 2, 3)]
    fs = [sq.get(f"spectral_peak_{k}_hz") for k in (1, 2, 3)]
    cells = [f"{_mode(lab)} {_num(f, '{:.0f}')} Hz" for lab, f in zip(labs, fs, strict=True)
             if isinstance(lab, str)]
    return ", ".join(cells) or "—"


def lead_sentence(sq: dict, reg: dict, case: str) -> str:
    """Why a case squeals the way it does: its fastest linear root, its limit cycle."""
    if not sq:
        return "not computed yet"
    lab = reg.get(f"{case}__none__label_fastest")
    f_lin = reg.get(f"{case}__none__f_fastest_hz")
    ratio = sq.get("v_lat_rail_over_wheel_rms")
    peak = sq.get("spectral_peak_1_hz")
    out = (f"fastest linear root {_mode(lab)} at {_num(f_lin, '{:.0f}')} Hz "
           f"({reg.get(f'{case}__none__regime', '—')}-led); ")
    same = (isinstance(peak, float) and isinstance(f_lin, float)
            and abs(peak / f_lin - 1) < AGREE_REL)
    if same:
        out += "the limit cycle is that root"
    else:
        out += (f"the limit cycle settles at {_num(peak, '{:.0f}')} Hz "
                f"(nearest mode {_mode(sq.get('spectral_peak_1_nearest_mode'))}), "
                "a nonlinear selection: once the creepage oscillation saturates the friction, "
                "the root that grew fastest need not be the one that survives")
    return out + f"; rail/wheel lateral velocity RMS {_num(ratio, '{:.2f}')}"


def _table1_value(paper_rows: list[dict[str, Any]]) -> str:
    """Table 1's friction slope, signed ("+11.7"), from the paper's values ("—" if absent)."""
    row = paper_row(paper_rows, TABLE1_SLOPE)
    return "—" if row is None else format(row["paper"], "+g")


def _table1_slope(paper_rows: list[dict[str, Any]], reg: dict) -> str:
    """Return the paper's cell of the slope row: Table 1's value, eq 7-9 as printed."""
    printed = reg.get("as_printed_slope")
    eq = (f"; eq 7-9 give {printed:.1f}".replace(" -", " −")  # the typographic minus
          if isinstance(printed, (int, float)) else "")
    return f"{_table1_value(paper_rows)} (Table 1{eq})"


def case_rows(results: Path, paper_rows: list[dict[str, Any]]) -> list[str]:
    """Return the table paper | paper case | as printed, with the reason where they differ."""
    reg = _read(results / "regimes" / "summary.json")
    data = {c: _case_data(results, c) for c, _ in CASES}
    lines = ["| quantity | paper | paper case | as printed | why they differ |",
             "|---|---|---|---|---|"]
    lines.append(
        f"| friction slope dμ2/dγ at γ2 | {_table1_slope(paper_rows, reg)} | "
        f"{_num(reg.get('paper_case_slope'), '{:.2f}')} | "
        f"{_num(reg.get('as_printed_slope'), '{:.2f}')} | the paper case's slope is a declared "
        f"calibration (above); Table 1's {_table1_value(paper_rows)} is what eq 7-9 give with "
        f"Kalker's coefficient "
        f"× {_num(reg.get('table1_creep_reduction_factor'), '{:.2f}')}, and a rising slope "
        "does not squeal |")
    lines.append(
        f"| creep reduction factor on Kalker's C22 | — | "
        f"{_num(reg.get('paper_case_creep_reduction_factor'), '{:.3f}')} | "
        f"{_num(reg.get('as_printed_creep_reduction_factor'), '{:.3f}')} | |")
    lines.append(f"| lateral rail model | multiple beams (Fig 1) | "
                 f"{reg.get('paper_case_rail_model', '—')} | "
                 f"{reg.get('as_printed_rail_model', '—')} | |")
    sq = {c: data[c]["squeal"] for c, _ in CASES}
    lines.append(f"| dominant modes of the wheel's lateral velocity | (2,0), (3,0), (0,0) "
                 f"(Fig 14a) | {_dominant(sq['paper_case'])} | {_dominant(sq['as_printed'])} | "
                 f"paper case: {lead_sentence(sq['paper_case'], reg, 'paper_case')}. As "
                 f"printed: {lead_sentence(sq['as_printed'], reg, 'as_printed')} |")
    lines.append(f"| squeal frequency (peak of the wheel's lateral velocity) | near (3,0) "
                 f"and (2,0) (Fig 14) | {_num(sq['paper_case'].get('squeal_freq_hz'), '{:.1f}')}"
                 f" Hz | {_num(sq['as_printed'].get('squeal_freq_hz'), '{:.1f}')} Hz | |")
    lines.append(
        f"| rail / wheel lateral velocity RMS | ≪ 1 (\"the wheel lateral velocity is much "
        f"higher than the rail\", Fig 13) | "
        f"{_num(sq['paper_case'].get('v_lat_rail_over_wheel_rms'), '{:.2f}')} | "
        f"{_num(sq['as_printed'].get('v_lat_rail_over_wheel_rms'), '{:.2f}')} | |")
    refs = ["acoustic/summary.json:spl_db_1m_band_{band:3_0}",
            "acoustic/summary.json:spl_db_1m_band_{band:2_0}",
            "scenarios/summary.json:spl_reduction_db_case3_r_2_0_3_0",
            "scenarios/summary.json:spl_reduction_db_case4_rl_multi_2_0",
            "scenarios/summary.json:spl_reduction_db_case4_rl_multi_3_0",
            "scenarios/summary.json:spl_reduction_near_max_db",
            "scenarios/summary.json:spl_reduction_far_max_db"]
    for ref in refs:
        pr = paper_row(paper_rows, ref)
        if pr is None:
            continue
        vals = {c: lookup(case_root(results, c), ref) for c, _ in CASES}
        why = []
        for c, name in CASES:
            v = vals[c]
            if v is not None and abs(v - pr["paper"]) > pr["rtol"] * abs(pr["paper"]):
                why.append(name)
        note = (f"{' and '.join(why)} beyond ±{100 * pr['rtol']:.0f} %: {pr['note']}"
                if why else "")
        lines.append(f"| {pr['name']} ({pr['unit']}) | {pr['paper']:g} | "
                     f"{_num(vals['paper_case'], '{:.1f}')} | {_num(vals['as_printed'], '{:.1f}')}"
                     f" | {note} |")
    return lines


def case_section(results: Path, paper_rows: list[dict[str, Any]]) -> list[str]:
    """Markdown: the two operating cases beside the paper, the calibration, regimes, eq 1."""
    reg = _read(results / "regimes" / "summary.json")
    out = ["## The operating cases: the paper | the paper case | eq 7-9 as printed", "",
           "Two inputs the paper leaves open decide whether this wheel and track squeal "
           "wheel-led (the paper's picture), rail-led or not at all: the friction slope at "
           "Table 1's state and the lateral rail model (pipeline/squeal/operating_point.py). "
           "`make all` builds the whole chain for both: *as printed* (eq 7-9 and Table 4 "
           "as printed, results/...) and the *paper case* (results/paper_case/...), which "
           "carries the paper's figures 13-20; the as-printed figures carry the suffix "
           "`_as_printed`.", ""]
    if PAPER_CASE_FILE.exists():
        with open(PAPER_CASE_FILE, "rb") as f:
            case = tomllib.load(f).get("case", {})
        out += ["**The paper case, and why.** " + " ".join(case.get("why", "").split()), "",
                "**Calibration.** " + " ".join(case.get("calibration", "").split()), ""]
    out += case_rows(results, paper_rows) + [""]
    out += regime_lines(reg) + consistency_lines(results, reg) + damping_lines(reg)
    return out


def consistency_lines(results: Path, reg: dict) -> list[str]:
    """Return the map's fastest root against each transient of both cases (same inputs)."""
    if not reg:
        return []
    out = ["### The regime map against the transients", "",
           "At each case's own slope and rail model: the map's fastest root (linear) against the "
           "transient's spectrum (the peak of the wheel's lateral velocity over the limit cycle) "
           f"and its rail/wheel velocity ratio. 'agrees' when the peak lies within "
           f"{100 * AGREE_REL:g} % of the "
           "fastest root's frequency.", "",
           "| case | shunt state | map: fastest root | transient: peak (nearest mode) | "
           "transient rail/wheel | verdict |", "|---|---|---|---|---|---|"]
    shunts = sorted({k.split("__")[1] for k in reg
                     if k.startswith("paper_case__") and k.endswith("__regime")
                     and k.count("__") == 2})
    for case, name in CASES:
        root = case_root(results, case)
        for sh in shunts:
            scen, _, kind = sh.partition(":")
            scen = "baseline" if sh == "none" else scen
            sub = "squeal_coupled" if kind == "coupled" else "squeal"
            sq = _read(root / sub / scen / "summary.json")
            f_lin = reg.get(f"{case}__{sh}__f_fastest_hz")
            lab = reg.get(f"{case}__{sh}__label_fastest")
            row = (f"| {name} | {sh} | {_mode(lab)} {_num(f_lin, '{:.0f}')} Hz, "
                   f"σ {_num(reg.get(f'{case}__{sh}__sigma_max_per_s'), '{:.3g}')} 1/s "
                   f"({reg.get(f'{case}__{sh}__regime', '—')}) | ")
            if not sq:
                out.append(row + "not computed | | |")
                continue
            peak = sq.get("spectral_peak_1_hz")
            ok = (isinstance(peak, float) and isinstance(f_lin, float)
                  and abs(peak / f_lin - 1) < AGREE_REL)
            stable = reg.get(f"{case}__{sh}__regime") == "stable"
            if stable:
                verdict = ("linearly stable: the transient decays from the initial tap (its "
                           "'peak' is the slowest decaying mode)")
            elif ok:
                verdict = "agrees"
            else:
                verdict = ("differs: a nonlinear selection; the limit cycle is not the fastest "
                           "linear root (the map is linear, the transient saturates the friction)")
            out.append(row + f"{_num(peak, '{:.0f}')} Hz "
                       f"({_mode(sq.get('spectral_peak_1_nearest_mode'))}) | "
                       f"{_num(sq.get('v_lat_rail_over_wheel_rms'), '{:.2f}')} | {verdict} |")
    return out + [""]


def regime_lines(reg: dict) -> list[str]:
    """Per rail model and shunt state: where squeal stops and where it is wheel-led."""
    if not reg:
        return ["`results/regimes/summary.json` not computed yet.", ""]
    shunts = sorted({k.split("__")[1] for k in reg if k.endswith("__squeal_slope_max")})
    rails = [r for r in ("head_roll", "bending_only", "rigid")
             if any(k.startswith(f"{r}__") for k in reg)]
    out = ["### Where squeal stops (regime map, Fig 24)", "",
           "Largest friction slope of the map at which the fastest root still grows, and the "
           "slope window in which it is wheel-led (rail/wheel velocity ratio ≤ 1 in its "
           "eigenvector); slopes are dμ2/dγ at γ2 (the paper case "
           f"{_num(reg.get('paper_case_slope'), '{:.2f}')}, as printed "
           f"{_num(reg.get('as_printed_slope'), '{:.2f}')}). Linear stability only.", "",
           "| shunt state | " + " | ".join(f"{r}: squeal up to / wheel-led in" for r in rails)
           + " |", "|---|" + "---|" * len(rails)]
    for s in ["none"] + [x for x in shunts if x != "none"]:
        cells = []
        for r in rails:
            top = reg.get(f"{r}__{s}__squeal_slope_max")
            lo, hi = reg.get(f"{r}__{s}__wheel_led_slope_min"), reg.get(
                f"{r}__{s}__wheel_led_slope_max")
            win = f"[{_num(lo, '{:.1f}')}, {_num(hi, '{:.1f}')}]" if lo is not None else "never"
            cells.append(f"{_num(top, '{:.1f}')} / {win}")
        out.append(f"| {s} | " + " | ".join(cells) + " |")
    return out + [""]


def damping_lines(reg: dict) -> list[str]:
    """Return the two readings of eq 1 side by side at each case's operating point."""
    keys = [k for k in reg if k.endswith("__zeta__sigma_max_per_s")]
    if not keys:
        return []
    out = ["### Eq 1: η read as the damping ratio ζ (default) or as a loss factor (ζ = η/2)", "",
           "Fastest root at each case's own slope and rail model. The default reads η as ζ "
           "because eq 17 and Table 8 give the shunts' added damping as damping ratios, which "
           "the paper adds to and compares with eq 1's values as one quantity.", "",
           "| case | shunt | σ, η as ζ (1/s) | σ, η as loss factor (1/s) | fastest root (ζ / loss "
           "factor) |", "|---|---|---|---|---|"]
    for k in sorted(keys):
        case, shunt = k.split("__")[:2]
        z = reg[k]
        lf = reg.get(f"{case}__{shunt}__loss_factor__sigma_max_per_s")
        lz = _mode(reg.get(f"{case}__{shunt}__zeta__label_fastest"))
        ll = _mode(reg.get(f"{case}__{shunt}__loss_factor__label_fastest"))
        out.append(f"| {case.replace('_', ' ')} | {shunt} | {_num(z)} | {_num(lf)} | "
                   f"{lz} / {ll} |")
    return out + [""]
