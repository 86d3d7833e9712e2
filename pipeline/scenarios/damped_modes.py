"""Action ``python -m pipeline scenarios damp``: the paper's-method modal file of a scenario.

Card
----
Reads a resolved scenario (``results/scenarios/<name>.json``) and the modes
(``results/modal/modes.npz``); writes a modes.npz with the same modes, order and
shapes (so the squeal and acoustic stages take it unchanged) in which only
``zeta`` differs: ζ + the scenario's added ζ per mode
(``pipeline.scenarios.resolve.added_zeta_vector``); ``zeta_bare`` and
``zeta_added`` are kept beside it. Its provenance names both inputs.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from pipeline.core.io import provenance, read_json, read_npz, write_npz
from pipeline.scenarios.resolve import Resolved, added_zeta_vector, zeta_added_from
from pipeline.scenarios.schema import N_CIRCUITS, Scenario


def damped_modes(resolved_json: str | Path, modes_npz: str | Path, output: str | Path) -> Path:
    """Write the paper's-method modal file: modes.npz with ζ + added ζ per mode."""
    res_d = read_json(resolved_json)
    arrays, _ = read_npz(modes_npz)
    zeta = zeta_added_from(res_d)
    dummy = Scenario(res_d["scenario"], "", int(res_d["paper_case"]), bool(res_d["patches"]),
                     len(res_d["R_ohm"]) or N_CIRCUITS, 0.0)
    res = Resolved(dummy, np.zeros(0), np.zeros(0), zeta)
    added = added_zeta_vector(res, arrays["m_nd"], arrays["n_nc"], arrays["family"])
    arrays = dict(arrays)
    arrays["zeta_bare"] = arrays["zeta"]
    arrays["zeta_added"] = added
    arrays["zeta"] = arrays["zeta"] + added
    return write_npz(output, arrays, provenance([resolved_json, modes_npz],
                                                {"scenario": res_d["scenario"],
                                                 "method": "paper: added modal damping"}))


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Options of ``python -m pipeline scenarios damp``."""
    p.add_argument("--resolved", required=True, help="results/scenarios/<name>.json")
    p.add_argument("--modes", required=True, help="results/modal/modes.npz")
    p.add_argument("--out", required=True, help="the damped modal file to write (NPZ file)")


def main(args: argparse.Namespace) -> None:
    """Write the damped modal file."""
    damped_modes(args.resolved, args.modes, args.out)
