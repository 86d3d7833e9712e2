"""Shunt scenarios: schema, validation and resolution into circuits and modal damping.

Physics card
------------
The wheel carries 15 patch pairs (paper §3, Table 6); the front and back patch at
one angular position form one circuit (DESIGN.md §4), so a scenario is a map
circuit j = 0..14 → shunt. Circuit j sits at the angle (contracts.py: θ from the
contact point toward direction +1)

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
are not shunted are listed in a group with ``shunt = "open"``.

Resolution
----------
* Per circuit (R_j, L_j) from [B]'s shunt design in ``results/piezo/summary.json``:
  ``R_opt_R_<m>_<n>_ohm`` for an R shunt (paper eq 13), ``R_opt_RL_<m>_<n>_ohm`` and
  ``L_opt_RL_<m>_<n>_H`` for an RL shunt (paper eq 14-15 with the corrections of
  DESIGN.md §4), times the detuning factors. ``open`` is R = ∞, L = 0; ``short``
  is R = 0, L = 0. These feed the fully coupled model (pipeline.scenarios.coupled).
* "The paper's method" (§4.2): the shunts are replaced by an added modal damping
  ratio per mode, added to eq 1's ζ of the matching axial mode (m, n) of the bare
  wheel. It is computed here for *this* scenario's circuits, for (2,0), (3,0) and
  every group's target, exactly as [B] computes Table 8 (pipeline.piezo.stage): the
  lateral receptance H(ω) at the contact of [B]'s reduced piezo-wheel model
  (pipeline.piezo.fe.reduced_receptance: short-circuit modes, Θ, the capacitance
  matrix, eq 1 damping, the circuit admittances Y = 1/(R + jωL)) over ±15 % of
  the mode, and ζ_added = 1/(2 max|H/H_static|) − ζ_eq1 with H_static = φ_c²/Ω²
  of the mode's twin seen at the contact (DESIGN.md §4). So any scenario file
  (and a detuned one) gets its own added damping, and a scenario's chain does not
  wait for the other scenarios. Without ``coupling.npz`` the damping falls back to
  [B]'s ``zeta_added_case<k>_<m>_<n>`` (paper Table 8 analogue).

Case-4 split (paper §3, Fig 12). For a mode with m nodal diameters the squeal
partner has u_y ∝ cos mθ (contracts.py), so the charge it puts on circuit j is
Θ_j ∝ cos mθ_j and the share of the mode's coupling a circuit carries is
cos² mθ_j (Σ_j cos² mθ_j = 15/2 for 2m not a multiple of 15). Giving 8 circuits
to (2,0) and 7 to (3,0), the split maximising Σ_{G2} cos² 2θ_j + Σ_{G3} cos² 3θ_j
puts in G2 the 8 circuits with the largest cos² 2θ_j − cos² 3θ_j (exchange
argument). :func:`suggest_split` computes it; ties (circuits with equal shares
for both modes) are broken by keeping the split mirror-symmetric about the
contact point (so the network couples no cos partner to a sin partner) and by
maximising the smaller of the two groups' coupling shares.
"""

from __future__ import annotations

import argparse
import itertools
import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from pipeline.core.cli import run
from pipeline.core.errors import ParameterError, ResultError
from pipeline.core.io import provenance, read_json, read_npz, write_json, write_npz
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


@dataclass
class Resolved:
    """A scenario resolved against [B]'s shunt design.

    ``R_ohm[j]``, ``L_H[j]``: circuit j's series resistance and inductance
    (R = inf: open; R = 0 and L = 0: short). ``zeta_added``: the paper's method,
    added modal damping ratio per axial mode (m, n).
    """

    scenario: Scenario
    R_ohm: np.ndarray
    L_H: np.ndarray
    zeta_added: dict[tuple[int, int], float] = field(default_factory=dict)
    zeta_added_raw: dict[tuple[int, int], float] = field(default_factory=dict)

    def to_json(self) -> dict[str, Any]:
        """Flat JSON form (inf written as the string "inf")."""
        return {
            "scenario": self.scenario.name,
            "paper_case": self.scenario.paper_case,
            "patches": self.scenario.patches,
            "R_ohm": [("inf" if math.isinf(r) else float(r)) for r in self.R_ohm],
            "L_H": [float(v) for v in self.L_H],
            "circuit_theta_rad": self.scenario.circuit_angles_rad().tolist(),
            **{f"zeta_added_{m}_{n}": z for (m, n), z in sorted(self.zeta_added.items())},
            **{f"zeta_added_raw_{m}_{n}": z for (m, n), z in sorted(self.zeta_added_raw.items())},
        }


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


def _design(piezo: dict[str, Any], key: str, source: str, mode: tuple[int, int]) -> float:
    if key not in piezo:
        raise ParameterError(f"{source}: no shunt design for mode {mode} ({key!r} missing from "
                             "results/piezo/summary.json): unknown mode")
    v = float(piezo[key])
    if not (math.isfinite(v) and v > 0):
        raise ResultError(f"results/piezo/summary.json: {key} = {v} must be positive")
    return v


def eq1_zeta(n_nc: np.ndarray, family: np.ndarray) -> np.ndarray:
    """Modal damping of eq 1 (η read as ζ, DESIGN.md §4), as [B] applies it to its modes."""
    z = np.where(np.asarray(n_nc) == 0, 1e-3, np.where(np.asarray(n_nc) == 1, 1e-2, 1e-4))
    return np.where(np.asarray(family).astype(str) == "rigid", 0.0, z)


def paper_method_damping(coupling: dict[str, np.ndarray], R_ohm: np.ndarray, L_H: np.ndarray,
                         mode: tuple[int, int], n_freq: int = 3001, band: float = 0.15) -> float:
    """Return the added damping ratio of axial mode ``mode`` by these circuits (module card)."""
    from pipeline.piezo.fe import reduced_receptance

    f = np.asarray(coupling["f_short_hz"], float)
    fam = np.asarray(coupling["family"]).astype(str)
    phi = np.asarray(coupling["phi_contact"], float)[:, 0]
    m, n = mode
    cand = np.flatnonzero((np.asarray(coupling["m_nd"]) == m) & (np.asarray(coupling["n_nc"]) == n)
                          & (fam == "axial"))
    if not cand.size:
        raise ResultError(f"results/piezo/coupling.npz: no axial mode ({m},{n})")
    j = int(cand[np.argmax(np.abs(phi[cand]))])          # the twin seen at the contact
    lam = (2 * np.pi * f) ** 2
    zeta = eq1_zeta(coupling["n_nc"], fam)
    om = np.sqrt(lam)
    C = np.asarray(coupling["CS_matrix_F"] if "CS_matrix_F" in coupling
                   else np.diag(coupling["CS_F"]), float)
    R = np.asarray(R_ohm, float)
    L = np.asarray(L_H, float)

    def Y(w):
        with np.errstate(divide="ignore"):
            return np.where(np.isinf(R), 0.0, 1.0 / (R + 1j * w * L))

    # band centred on the pair's mean frequency, as [B] does for Table 8
    twins = cand[np.abs(f[cand] - f[j]) <= 0.02 * f[j]]
    fc = float(np.mean(f[twins]))
    w = 2 * np.pi * np.linspace((1 - band) * fc, (1 + band) * fc, n_freq)
    H = reduced_receptance(w, lam, np.asarray(coupling["Theta"], float), C, Y, phi, phi,
                           lambda wk: np.diag(2j * zeta * om * wk))
    H_static = phi[j] ** 2 / lam[j]
    return float(1.0 / (2.0 * np.max(np.abs(H / H_static))) - zeta[j])


def resolve(sc: Scenario, piezo: dict[str, Any] | None,
            coupling: dict[str, np.ndarray] | None = None) -> Resolved:
    """Per-circuit (R, L) and the paper's added damping per mode.

    ``piezo``: the contents of ``results/piezo/summary.json`` (may be ``None``
    only for a scenario without shunts); ``coupling``: the arrays of
    ``results/piezo/coupling.npz``, for this scenario's own added damping.
    """
    R = np.full(sc.n_circuits, np.inf)
    L = np.zeros(sc.n_circuits)
    zeta: dict[tuple[int, int], float] = {}
    raw: dict[tuple[int, int], float] = {}
    shunted = any(g.shunt in ("R", "RL") for g in sc.groups)
    if shunted and piezo is None:
        raise ResultError(f"{sc.source}: needs results/piezo/summary.json (build it with "
                          "`make results/piezo/summary.json`)")
    for g in sc.groups:
        idx = list(g.circuits)
        if g.shunt == "open":
            continue
        if g.shunt == "short":
            R[idx], L[idx] = 0.0, 0.0
            continue
        m, n = g.mode
        if g.shunt == "R":
            r = g.R_ohm if g.R_ohm is not None else _design(piezo, f"R_opt_R_{m}_{n}_ohm",
                                                            sc.source, g.mode)
            R[idx], L[idx] = r * g.detune_R, 0.0
        else:
            r = g.R_ohm if g.R_ohm is not None else _design(piezo, f"R_opt_RL_{m}_{n}_ohm",
                                                            sc.source, g.mode)
            ind = g.L_H if g.L_H is not None else _design(piezo, f"L_opt_RL_{m}_{n}_H",
                                                          sc.source, g.mode)
            R[idx], L[idx] = r * g.detune_R, ind * g.detune_L
    if coupling is not None and "circuit_theta_rad" in coupling and sc.patches:
        # the scenario's circuit angles (eq 1) must be the piezo model's
        th_p = np.asarray(coupling["circuit_theta_rad"], float)
        th_s = sc.circuit_angles_rad()
        if th_p.shape != th_s.shape or np.max(np.abs(np.angle(np.exp(1j * (th_p - th_s))))) > 1e-6:
            raise ParameterError(f"{sc.source}: circuit angles (theta0_rad = {sc.theta0_rad}, "
                                 f"{sc.n_circuits} circuits) differ from the piezo model's "
                                 "(results/piezo/coupling.npz circuit_theta_rad)")
    if shunted and coupling is not None:
        targets = [g.mode for g in sc.groups if g.mode is not None]
        have = set(zip(np.asarray(coupling["m_nd"]).tolist(), np.asarray(coupling["n_nc"]).tolist(),
                       strict=True))
        # the paper's two squealing modes where the piezo model has them, and every target
        modes = [md for md in ((2, 0), (3, 0)) if md in have]
        for mode in dict.fromkeys(modes + targets):
            zeta[mode] = paper_method_damping(coupling, R, L, mode)
        # a passive shunt cannot remove damping: a negative value is the artefact of the
        # static normalisation (the shunt also shifts the frequency); kept as *_raw
        raw.update(zeta)
        zeta = {k: max(v, 0.0) for k, v in zeta.items()}
    elif shunted and sc.paper_case > 0:
        prefix = f"zeta_added_case{sc.paper_case}_"
        for key, v in piezo.items():
            if key.startswith(prefix):
                m, n = (int(s) for s in key[len(prefix):].split("_"))
                zeta[(m, n)] = float(v)
        if not zeta:
            raise ResultError(f"results/piezo/summary.json: no {prefix}<m>_<n> keys for {sc.name}")
    return Resolved(sc, R, L, zeta, raw)


def added_zeta_vector(res: Resolved, m_nd: np.ndarray, n_nc: np.ndarray,
                      family: np.ndarray) -> np.ndarray:
    """Return the added damping ratio per mode of a modes.npz model (the paper's method).

    Each (m, n) in ``res.zeta_added`` is added to every axial mode with that label
    (the stored cos partner; contracts.py). A label absent from the modal model is
    an error: the damping would silently go nowhere.
    """
    out = np.zeros(len(m_nd))
    axial = np.asarray(family).astype(str) == "axial"
    for (m, n), z in res.zeta_added.items():
        hit = axial & (np.asarray(m_nd) == m) & (np.asarray(n_nc) == n)
        if not hit.any():
            raise ResultError(f"{res.scenario.name}: mode ({m},{n}) has added damping but is not "
                              "in the modal model")
        out[hit] += z
    return out


ZETA_KEY = re.compile(r"^zeta_added_(\d+)_(\d+)$")


def zeta_added_from(resolved: dict[str, Any]) -> dict[tuple[int, int], float]:
    """Return the ``zeta_added_<m>_<n>`` entries of a resolved scenario as {(m, n): ζ}."""
    out = {}
    for key, v in resolved.items():
        mt = ZETA_KEY.match(str(key))
        if mt:
            out[(int(mt.group(1)), int(mt.group(2)))] = float(v)
    return out


def coupling_shares(theta_rad: np.ndarray, m: int) -> np.ndarray:
    """Share cos² mθ_j of mode m's coupling carried by each circuit (module card)."""
    return np.cos(m * np.asarray(theta_rad)) ** 2


def suggest_split(theta_rad: np.ndarray, m_a: int = 2, m_b: int = 3,
                  n_a: int = 8) -> tuple[list[int], list[int]]:
    """Split the circuits: n_a for mode m_a, the rest for m_b (see module card).

    Maximises Σ_A cos² m_a θ + Σ_B cos² m_b θ; among optimal splits prefers mirror
    symmetric ones (θ → −θ) and then the largest min(share_A, share_B).
    """
    theta = np.asarray(theta_rad, dtype=float)
    sa, sb = coupling_shares(theta, m_a), coupling_shares(theta, m_b)
    gain = sa - sb
    order = np.argsort(-gain, kind="stable")
    cut = gain[order[n_a - 1]]
    sure = [int(j) for j in order if gain[j] > cut + 1e-9]
    tied = [int(j) for j in order if abs(gain[j] - cut) <= 1e-9]
    need = n_a - len(sure)
    mirror = np.mod(-theta, 2 * np.pi)

    def partner(j: int) -> int:
        return int(np.argmin(np.abs(np.angle(np.exp(1j * (np.mod(theta, 2 * np.pi) - mirror[j]))))))

    best, best_key = None, None
    for pick in itertools.combinations(tied, need):
        A = set(sure) | set(pick)
        sym = all(partner(j) in A for j in A)
        B = set(range(len(theta))) - A
        key = (sym, min(sa[list(A)].sum() / sa.sum(), sb[list(B)].sum() / sb.sum()))
        if best_key is None or key > best_key:
            best, best_key = A, key
    A = sorted(best)
    return A, sorted(set(range(len(theta))) - set(A))


def main(scenario: str | Path, piezo_summary: str | Path | None, output: str | Path,
         coupling_npz: str | Path | None = None) -> Path:
    """Resolve a scenario file and write ``results/scenarios/<name>.json``."""
    sc = load(scenario)
    piezo = coupling = None
    inputs = [scenario]
    if piezo_summary is not None:
        piezo = read_json(piezo_summary)
        inputs.append(piezo_summary)
    if coupling_npz is not None:
        coupling, _ = read_npz(coupling_npz)
        inputs.append(coupling_npz)
    res = resolve(sc, piezo, coupling)
    out = res.to_json()
    source = "none"
    if res.zeta_added:
        source = ("reduced piezo model with this scenario's circuits" if coupling is not None
                  else "results/piezo/summary.json case keys")
    out["added_damping_source"] = source
    return write_json(output, out, provenance(inputs, {"scenario": sc.name}))


def damped_modes(resolved_json: str | Path, modes_npz: str | Path, output: str | Path) -> Path:
    """Write the paper's-method modal file: modes.npz with ζ + added ζ per mode.

    Same modes, order and shapes as ``modes_npz`` (so the squeal and acoustic
    stages take it unchanged); only ``zeta`` differs, by
    :func:`added_zeta_vector`. Its provenance names both inputs.
    """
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


def cli(argv: list[str] | None = None) -> None:
    """Command line: ``resolve SCENARIO [--piezo S] -o OUT`` or ``damp RESOLVED MODES -o OUT``."""
    ap = argparse.ArgumentParser(prog="python -m pipeline.scenarios.resolve",
                                 description=__doc__.split("\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("resolve", help="scenario file -> per-circuit R, L and added damping (JSON)")
    r.add_argument("scenario", help="params/scenarios/<name>.toml")
    r.add_argument("--piezo", default=None, help="results/piezo/summary.json (shunt design)")
    r.add_argument("--coupling", default=None,
                   help="results/piezo/coupling.npz: compute this scenario's added damping")
    r.add_argument("-o", "--output", required=True, help="resolved scenario (JSON)")
    d = sub.add_parser("damp", help="modes.npz with the scenario's added damping (paper's method)")
    d.add_argument("resolved", help="results/scenarios/<name>.json")
    d.add_argument("modes", help="results/modal/modes.npz")
    d.add_argument("-o", "--output", required=True, help="results/scenarios/<name>/modes.npz")
    a = ap.parse_args(argv)
    if a.cmd == "resolve":
        main(a.scenario, a.piezo, a.output, a.coupling)
    else:
        damped_modes(a.resolved, a.modes, a.output)


if __name__ == "__main__":
    raise SystemExit(run(cli))
