"""Shunt scenario files: their schema, validation and the scenario they describe.

Card
----
The wheel carries 15 patch pairs (paper §3, Table 6); the front and the back patch
at one angular position are wired as one circuit, with the polarity that adds the
charges of the axial (bending) modes, so a scenario is a map circuit
j = 0..14 → shunt. Circuit j sits at the angle (pipeline/core/contracts.py: θ from
the contact point toward direction +1)

    θ_j = θ_0 + 2π j / 15                                              (1)

A scenario file (``params/scenarios/<name>.toml``) holds::

    description = "..."
    paper_case  = 0..4        # the paper's case (Table 8); 0 = no shunts
    patches     = true|false  # the wheel carries the patches (false: bare wheel)
    n_circuits  = 15
    [[group]]                 # one table per group of identical circuits
    shunt       = "R" | "RL" | "open" | "short"
    target_mode = [m, n]      # axial mode the group is tuned to (R, RL)
    circuits    = [j, ...]    # which circuits (0-based)
    detune_R = 1.0            # optional factors on the designed R and L
    detune_L = 1.0
    R_ohm, L_H                # optional explicit values (override the design)

Every circuit must be in exactly one group when ``patches = true``; circuits that
are not shunted are listed in a group with ``shunt = "open"``. Case 4 (8 circuits
tuned to (2,0), 7 to (3,0)) uses the split of ``pipeline.piezo.design.suggest_split``
(the one maximising the coupling both modes keep, mirror symmetric about the
contact point); the tests check the file against it.

Input: a TOML file. Output: a :class:`Scenario` (one-line ``ParameterError``
naming the file, the group and the key on bad input).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from pipeline.core.errors import ParameterError
from pipeline.core.params import Spec, read_toml, validate

SHUNTS = ("R", "RL", "open", "short")
N_CIRCUITS = 15

SCENARIO_SCHEMA = {
    "description": Spec("-", doc="one line saying what the scenario is", kind=str),
    "paper_case": Spec("-", 0, 4, "the paper's case number (Table 8); 0 = bare wheel", kind=int),
    "patches": Spec("-", doc="the wheel carries the patches", kind=bool),
    "n_circuits": Spec("-", 1, 99, "number of circuits (patch pairs), paper §3: 15", kind=int,
                       required=False, default=N_CIRCUITS),
    "theta0_rad": Spec("rad", -math.pi, math.pi,
                       "angle of circuit 0 from the contact point, eq (1)",
                       required=False, default=0.0),
}

GROUP_SCHEMA = {
    "name": Spec("-", doc="label of the group", kind=str, required=False, default=""),
    "shunt": Spec("-", doc="R | RL | open | short", kind=str),
    "target_mode": Spec("-", doc="[m, n] of the axial mode the group is tuned to", kind=list,
                        required=False, default=None),
    "circuits": Spec("-", doc="0-based circuit indices", kind=list),
    "detune_R": Spec("-", 0.0, 100.0, "factor on the designed resistance", required=False,
                     default=1.0),
    "detune_L": Spec("-", 0.0, 100.0, "factor on the designed inductance", required=False,
                     default=1.0),
    "R_ohm": Spec("ohm", None, None, "explicit resistance (overrides the design)", required=False),
    "L_H": Spec("H", None, None, "explicit inductance (overrides the design)", required=False),
}

#: modes a scenario may target: axial (m, n) with these ranges (paper §3: m ≤ 6, n ≤ 1 matter)
MAX_M, MAX_N = 10, 3


@dataclass(frozen=True)
class Group:
    """One group of identical circuits."""

    name: str
    shunt: str
    mode: tuple[int, int] | None
    circuits: tuple[int, ...]
    detune_R: float = 1.0
    detune_L: float = 1.0
    R_ohm: float | None = None
    L_H: float | None = None


@dataclass(frozen=True)
class Scenario:
    """A validated scenario file."""

    name: str
    description: str
    paper_case: int
    patches: bool
    n_circuits: int
    theta0_rad: float
    groups: tuple[Group, ...] = ()
    source: str = ""

    def circuit_angles_rad(self) -> np.ndarray:
        """Angle θ_j of each circuit from the contact point, eq (1)."""
        return self.theta0_rad + 2 * np.pi * np.arange(self.n_circuits) / self.n_circuits

    def target_modes(self) -> list[tuple[int, int]]:
        """Distinct target modes, in group order."""
        out: list[tuple[int, int]] = []
        for g in self.groups:
            if g.mode is not None and g.mode not in out:
                out.append(g.mode)
        return out


def _mode(value: Any, source: str) -> tuple[int, int]:
    ok = (isinstance(value, list) and len(value) == 2
          and all(isinstance(v, int) and not isinstance(v, bool) for v in value))
    if not ok:
        raise ParameterError(f"{source}: target_mode = {value!r} must be [m, n] (two integers)")
    m, n = value
    if not (0 <= m <= MAX_M and 0 <= n <= MAX_N):
        raise ParameterError(f"{source}: target_mode = {value!r} is an unknown mode "
                             f"(axial modes (m, n) with 0 ≤ m ≤ {MAX_M}, 0 ≤ n ≤ {MAX_N})")
    return (m, n)


def parse(tree: dict[str, Any], name: str, source: str = "scenario") -> Scenario:
    """Validate a scenario given as a parsed TOML tree; one-line ``ParameterError``."""
    tree = dict(tree)
    raw_groups = tree.pop("group", [])
    if not isinstance(raw_groups, list):
        raise ParameterError(f"{source}: 'group' must be an array of tables ([[group]])")
    top = validate(tree, SCENARIO_SCHEMA, source=source)
    nc = top["n_circuits"]
    groups: list[Group] = []
    owner: dict[int, int] = {}
    for i, raw in enumerate(raw_groups):
        src = f"{source}: group {i + 1}"
        g = validate(raw, GROUP_SCHEMA, source=src)
        if g["shunt"] not in SHUNTS:
            raise ParameterError(f"{src}: shunt = {g['shunt']!r} is not one of {', '.join(SHUNTS)}")
        mode = None
        if g["shunt"] in ("R", "RL"):
            if g["target_mode"] is None:
                raise ParameterError(f"{src}: shunt {g['shunt']} needs target_mode = [m, n]")
            mode = _mode(g["target_mode"], src)
        elif g["target_mode"] is not None:
            raise ParameterError(f"{src}: shunt {g['shunt']!r} is not tuned; remove target_mode")
        for key in ("R_ohm", "L_H"):
            v = g[key]
            if v is not None and not v > 0:
                raise ParameterError(f"{src}: {key} = {v} must be positive")
        for key in ("detune_R", "detune_L"):
            if not g[key] > 0:
                raise ParameterError(f"{src}: {key} = {g[key]} must be positive")
        if g["shunt"] == "R" and g["L_H"] is not None:
            raise ParameterError(f"{src}: an R shunt has no inductance; remove L_H")
        circuits = g["circuits"]
        for j in circuits:
            if not isinstance(j, int) or isinstance(j, bool) or not 0 <= j < nc:
                raise ParameterError(f"{src}: circuit {j!r} does not exist "
                                     f"(circuits are 0..{nc - 1})")
            if j in owner:
                raise ParameterError(f"{src}: circuit {j} is tuned twice "
                                     f"(also in group {owner[j] + 1})")
            owner[j] = i
        groups.append(Group(g["name"] or f"group{i + 1}", g["shunt"], mode, tuple(circuits),
                            g["detune_R"], g["detune_L"], g["R_ohm"], g["L_H"]))
    if top["patches"]:
        missing = sorted(set(range(nc)) - set(owner))
        if missing:
            raise ParameterError(f"{source}: missing circuit {missing[0]} (every circuit "
                                 f"0..{nc - 1} must be in one group; use shunt = \"open\" "
                                 "for unconnected ones)")
    elif groups:
        raise ParameterError(f"{source}: patches = false but circuits are given")
    if top["paper_case"] == 0 and any(g.shunt in ("R", "RL") for g in groups):
        raise ParameterError(f"{source}: paper_case = 0 (no shunts) but a group is shunted")
    return Scenario(name, top["description"], top["paper_case"], top["patches"], nc,
                    top["theta0_rad"], tuple(groups), source)


def load(path: str | Path) -> Scenario:
    """Read and validate ``params/scenarios/<name>.toml``."""
    path = Path(path)
    return parse(read_toml(path), path.stem, source=str(path))
