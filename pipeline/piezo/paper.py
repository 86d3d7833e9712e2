"""The paper's Table 7 and Table 8 values, read from params/paper_values.toml (their one home).

Used only for the side-by-side tables of ``results/piezo/tables.json`` and for
the capacitance that the paper's printed inductances imply; never an output
value of the model. An entry is found by the result key it is compared with
(its ``ours`` field, e.g. ``piezo/summary.json:R_opt_RL_2_0_ohm``).
"""

from __future__ import annotations

import tomllib
from pathlib import Path

from pipeline.core.errors import ParameterError
from pipeline.core.paths import PARAMS
from pipeline.piezo.design import TARGETS

PAPER_VALUES = PARAMS / "paper_values.toml"


def _by_result_key(path: str | Path) -> dict[str, float]:
    with open(path, "rb") as fh:
        entries = tomllib.load(fh).get("value", [])
    return {e["ours"]: float(e["paper"]) for e in entries if "ours" in e and "paper" in e}


def _get(values: dict[str, float], key: str) -> float:
    if key not in values:
        raise ParameterError(f"params/paper_values.toml has no entry compared with {key}")
    return values[key]


def paper_tables(path: str | Path = PAPER_VALUES) -> dict:
    """Return {"table7": ..., "table8": ..., "f_hz": ...}: the paper's shunts, damping, frequencies.

    table7: ``R_2_0`` (Ω) and ``RL_m_n`` (R Ω, L H); table8: case -> (added ζ at
    (2,0), at (3,0)); f_hz: ``m_n`` -> the paper's frequency of the mode (Hz).
    """
    v = _by_result_key(path)

    def piezo(key):
        return _get(v, f"piezo/summary.json:{key}")

    table7 = {"R_2_0": piezo("R_opt_R_2_0_ohm")}
    for m, n in TARGETS:
        table7[f"RL_{m}_{n}"] = (piezo(f"R_opt_RL_{m}_{n}_ohm"), piezo(f"L_opt_RL_{m}_{n}_H"))
    table8 = {c: tuple(piezo(f"zeta_added_case{c}_{m}_{n}") for m, n in TARGETS)
              for c in (1, 2, 3, 4)}
    f_hz = {f"{m}_{n}": _get(v, f"modal/summary.json:f_hz_{m}_{n}") for m, n in TARGETS}
    return {"table7": table7, "table8": table8, "f_hz": f_hz}
