"""The calibration knobs of geometry/wheel.toml and the paper's targets they are tuned to.

Card
----
The paper does not give the wheel's drawing; the section is a parametric UIC
920 mm freight wheel (geometry/wheel.toml) whose two least certain dimensions
are tuned so that the free wheelset's (2,0) and (3,0) axial modes fall on the
paper's values (§4.2, Table 7; read from params/paper_values.toml, the entries
shown beside ``modal/summary.json:f_hz_2_0`` and ``f_hz_3_0``). The web
thickness at the hub and the rim depth were chosen from the sensitivities of
the free wheelset's (2,0) and (3,0) to the web thickness at the hub and at the
rim, the rim depth and the web offset: that pair reaches both targets with the
smallest relative change; the web thickness at the rim is reported beside them
but kept.
"""

from __future__ import annotations

import tomllib
from pathlib import Path

from pipeline.core.errors import ParameterError
from pipeline.core.paths import PARAMS

PAPER_VALUES = PARAMS / "paper_values.toml"
TARGET_MODES = ((2, 0), (3, 0))  # the free wheelset's axial modes the calibration tunes
CALIB_KNOBS = ("web.thickness_hub_m", "rim.depth_m")  # tuned by pipeline.modal.calibrate
REPORTED_KNOBS = ("web.thickness_rim_m", "web.thickness_hub_m", "rim.depth_m")  # in summary.json


def calibration_targets(path: str | Path = PAPER_VALUES) -> tuple[tuple[int, int, float], ...]:
    """Return ((m, n, f_hz), ...): the paper's frequencies of :data:`TARGET_MODES`."""
    with open(path, "rb") as fh:
        entries = tomllib.load(fh).get("value", [])
    paper = {e.get("ours"): float(e["paper"]) for e in entries if "paper" in e}
    out = []
    for m, n in TARGET_MODES:
        key = f"modal/summary.json:f_hz_{m}_{n}"
        if key not in paper:
            raise ParameterError(f"{path}: no paper value for {key}")
        out.append((m, n, paper[key]))
    return tuple(out)
