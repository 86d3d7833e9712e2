"""Action ``squeal regimes-part``: one shunt group of the regime map (pipeline.squeal.regimes).

The group is ``none`` (no shunt; no ``--scenario``) or one scenario (its
added-damping and coupled states, from ``results/scenarios/<s>.json`` and
``results/coupled/<s>/wheel_ss.npz``). Writes ``--out``
(``results/regimes/parts/<group>.json``): the group's rows of the map, its
slope grid, the effect of eq 1's reading on its fastest roots, and its wall
time. ``squeal regimes --parts`` assembles the groups into the map.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from pipeline.core.io import read_npz, write_json
from pipeline.core.progress import Progress
from pipeline.squeal.regimes import (
    add_map_inputs,
    compute_part,
    load_cases,
    load_scenarios,
    prov_of,
    scenario_files,
)


def add_arguments(ap: argparse.ArgumentParser) -> None:
    """Options of ``python -m pipeline squeal regimes-part``."""
    add_map_inputs(ap)
    ap.add_argument("--scenario", default=None,
                    help="the scenario of this group (omit: the unshunted group)")
    ap.add_argument("--results", default="results", help="results folder of the scenario")
    ap.add_argument("--out", required=True, help="results/regimes/parts/<group>.json")


def main(a: argparse.Namespace) -> None:
    """Compute one group of the map and write it."""
    modes_arr, p, p_case = load_cases(a.modes, a.params, a.operating_point)
    track_arr, _ = read_npz(a.track)
    names = [] if a.scenario is None else [a.scenario]
    scs = load_scenarios(names, Path(a.results))
    group = a.scenario or "none"
    with Progress(f"regime map, group {group}"):
        part = compute_part(modes_arr, track_arr, p, p_case, scs, not names, None, a.workers)
    inputs = [a.modes, a.track, *scenario_files(a.results, scs)]
    write_json(a.out, part, prov_of(a.params, a.operating_point, p, p_case, inputs, names))
