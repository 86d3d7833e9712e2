r"""Inputs of the squeal model: the parameter file, the modal file, the track file, a scenario.

Card
----
Reads and validates ``params/curving.toml`` (the schema below; an operating
case file such as ``params/paper_case.toml`` overlays its ``[operating_point]``
keys, pipeline.squeal.operating_point), the modes (contracts.py ``modes.npz``:
the retained wheel modes of eq 2, with added damping of a shunt scenario or a
coupled wheel + circuits state space), the track state spaces (eq 4-5) and
assembles the :class:`pipeline.squeal.model.Model`.

The contact's rolling radius has one home, the wheel geometry: the modal stage
writes the contact point it used (``contact_ry``, r_c = r0 − conicity·x_c), and
the Hertz contact takes its rolling-plane radius from there.

**Reading Table 1.** Eq 7-9 with Table 1's μ_stat give at Table 1's state a
contact just below saturation with a falling slope dμ2/dγ < 0. Table 1's printed
slope dμ2/dλ2 is positive and matches no reading of eq 7-9; it is reported
beside ours (``friction_slope_table1``) and not used (an operating case may
prescribe a slope instead, pipeline.squeal.operating_point). The sign of γ2 is
taken as printed, in the frame of contracts.py. Eq 8's μ_stat formula is
superseded by Table 1's μ_stat.
"""

from __future__ import annotations

import argparse
import re
from pathlib import Path

import numpy as np

from pipeline.core import materials, paths
from pipeline.core.contracts import check_modes
from pipeline.core.errors import ParameterError, ResultError
from pipeline.core.io import read_json, read_npz
from pipeline.core.params import Spec, flatten, load, read_toml
from pipeline.squeal import contact as ct
from pipeline.squeal import operating_point as opmod
from pipeline.squeal.model import Model, Track, Wheel, mode_label

PARAMS = paths.PARAMS / "curving.toml"


SCHEMA = {
    "curving.normal_force_N": Spec("N", 1.0, 1e6, "static normal force N, Table 1"),
    "curving.lateral_creepage": Spec(
        "-", ct.GAMMA_RANGE[0], ct.GAMMA_RANGE[1], "steady lateral creepage gamma_2, Table 1"
    ),
    "curving.mu_stat": Spec("-", 0.01, 2.0, "static friction coefficient, Table 1"),
    "curving.friction_slope_table1": Spec("-", None, None, "Table 1 slope, reported only"),
    "curving.speed_m_s": Spec("m/s", 0.1, 150.0, "train speed V, paper section 3"),
    "curving.curve_radius_m": Spec("m", 10.0, 1e5, "curve radius, paper section 3"),
    "contact.wheel_transverse_curvature_per_m": Spec(
        "1/m", -3.0, 100.0, "transverse curvature of the tread"
    ),
    "contact.rail_crown_radius_m": Spec("m", 0.005, 10.0, "rail head crown radius"),
    "contact.rail_longitudinal_curvature_per_m": Spec(
        "1/m", 0.0, 1.0, "rail curvature in the rolling plane"
    ),
    "contact.friction_c1_m_s": Spec("m/s", 1e-4, 100.0, "eq 8 constant"),
    "contact.friction_c2_m_s": Spec("m/s", 1e-4, 1000.0, "eq 8 constant"),
    "contact.vertical_law": Spec("-", doc="linear | hertz", kind=str),
    "simulation.t_end_s": Spec("s", 1e-4, 10.0, "end of the transient"),
    "simulation.f_max_hz": Spec("Hz", 10.0, 50e3, "highest retained wheel mode"),
    "simulation.f_min_hz": Spec(
        "Hz", 0.0, 5e3, "lowest retained wheel mode (sensitivity)", required=False, default=0.0
    ),
    "simulation.points_per_period": Spec("-", 10.0, 1000.0, "steps per period of f_max"),
    "simulation.store_rate_hz": Spec("Hz", 1e3, 1e6, "stored sample rate"),
    "simulation.impulse_lat_Ns": Spec("N s", 1e-15, 1.0, "initial lateral impulse on the wheel"),
    **opmod.SCHEMA,
}


def load_params(path: str | Path = PARAMS, case: str | Path | None = None) -> dict:
    """Read and validate ``params/curving.toml`` (one-line ``ParameterError`` on bad input).

    ``case``: an operating case file whose ``[operating_point]`` keys replace the
    curving file's (pipeline.squeal.operating_point.overlay), e.g. params/paper_case.toml.
    """
    p = load(path, SCHEMA)
    if case is not None:
        p = opmod.overlay(p, case)
    if p["contact.vertical_law"] not in ("linear", "hertz"):
        raise ParameterError(
            f"{path}: contact.vertical_law = {p['contact.vertical_law']!r} "
            "must be 'linear' or 'hertz'"
        )
    opmod.from_params(p, str(path))  # the choices; a prescribed slope is checked
    return p  # against the law when the contact is built (with_contact_point), before any write


#: the wheel's radius at the contact point, from the modal file (never a parameter here)
RADIUS_KEY = "contact.rolling_radius_m"


def with_contact_point(p: dict, modes: dict, source: str = "the modal file") -> dict:
    """Parameters ``p`` with the contact point's rolling radius of the modal file.

    The wheel geometry (geometry/wheel.toml: rolling radius r0, conicity, contact
    position x_c of Table 1) has one home; the modal stage writes the contact
    point it used, ``contact_ry`` = (r_c, y_c) with r_c = r0 − conicity·x_c
    (contracts.py), and the Hertz contact takes its rolling-plane radius from
    there, so a wheel edit reaches the contact with the mode shapes at x_c.
    Checks that a prescribed slope is reachable by eq 7-9 at this state.
    """
    try:
        r_c = float(np.asarray(modes["contact_ry"], float)[0])
    except (KeyError, IndexError, TypeError, ValueError) as exc:
        raise ResultError(f"{source}: no contact point (contact_ry, contracts.py)") from exc
    out = {**p, RADIUS_KEY: r_c}
    op = opmod.from_params(out)
    if op.friction_slope == "prescribed":  # reachable by the law at this state?
        opmod.apply(as_printed_contact(out), op)
    return out


def operating_point(p: dict) -> opmod.OperatingPoint:
    """Return the operating point of loaded parameters (pipeline.squeal.operating_point)."""
    return opmod.from_params(p)


def contact_from_params(p: dict, wheel=None, rail=None) -> ct.ContactState:
    """Return the contact state at the operating point (Table 1, eq 6-9, ``[operating_point]``)."""
    return opmod.apply(as_printed_contact(p, wheel, rail), operating_point(p))


def as_printed_contact(p: dict, wheel=None, rail=None) -> ct.ContactState:
    """Return the contact state of Table 1 with the steels of Tables 2, 3 (materials.toml).

    Eq 7-9 as printed: Kalker's creep coefficient without reduction.
    """
    if RADIUS_KEY not in p:
        raise ParameterError(
            "the contact's rolling radius comes from the modal file's contact point: "
            "pass the parameters through squeal.with_contact_point"
        )
    wheel = wheel or materials.solid("wheel_steel")
    rail = rail or materials.solid("rail_steel")
    return ct.contact_state(
        N=p["curving.normal_force_N"],
        V=p["curving.speed_m_s"],
        gamma0=p["curving.lateral_creepage"],
        mu_stat=p["curving.mu_stat"],
        rolling_radius=p[RADIUS_KEY],
        wheel_transverse_curvature=p["contact.wheel_transverse_curvature_per_m"],
        rail_crown_radius=p["contact.rail_crown_radius_m"],
        rail_longitudinal_curvature=p["contact.rail_longitudinal_curvature_per_m"],
        wheel=wheel,
        rail=rail,
        c1=p["contact.friction_c1_m_s"],
        c2=p["contact.friction_c2_m_s"],
    )


def parse_added_damping(tree: dict, case: int | None = None) -> dict[str, float]:
    """Return the added modal damping per mode label of a scenario file (JSON/TOML tree).

    Accepted keys: ``zeta_added_<m>_<n>`` (pipeline.scenarios.resolve resolved files),
    ``zeta_added_case<k>_<m>_<n>`` (the piezo stage's summary, with ``case = k``), or
    plain ``<m>_<n>`` / ``<m>_<n>_<family>``. Other keys are ignored only when
    they do not look like damping keys.
    """
    flat = flatten(tree)
    out: dict[str, float] = {}
    pat_case = re.compile(r"^zeta_added_case(\d+)_(\d+)_(\d+)$")
    pat = re.compile(r"^(?:zeta_added_)?(\d+)_(\d+)(?:_([a-z]+))?$")
    for key, v in flat.items():
        mc = pat_case.match(key)
        if mc:
            if case is not None and int(mc.group(1)) == case:
                label = f"{mc.group(2)}_{mc.group(3)}"
            else:
                continue
        else:
            mp = pat.match(key)
            if not mp or mc:
                continue
            label = f"{mp.group(1)}_{mp.group(2)}" + (f"_{mp.group(3)}" if mp.group(3) else "")
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not 0 <= v < 1:
            raise ParameterError(f"added damping {key} = {v!r} must be a number in [0, 1)")
        out[label] = out.get(label, 0.0) + float(v)
    if case is not None and not out:
        raise ParameterError(f"added damping: no key zeta_added_case{case}_<m>_<n> found")
    return out


def load_wheel(
    modes: dict,
    f_max_hz: float,
    added: dict[str, float] | None = None,
    ss: dict | None = None,
    f_min_hz: float = 0.0,
    eq1_factor: float = 1.0,
) -> Wheel:
    """Retained modes of a modes.npz dict (contracts.py), with optional added damping.

    ``eq1_factor`` multiplies the file's eq 1 damping (1: η read as ζ; 0.5: η a loss
    factor, pipeline.squeal.operating_point); a coupled state space ``ss`` carries its own.
    An ``ss`` with ``f_hz`` (the shunted wheel's frequencies) gives the retained modes
    those frequencies, for their labels and the analysis' bandwidths.
    """
    f = np.asarray(modes["f_hz"], float)
    fam = np.asarray(modes["family"]).astype(str)
    m_nd, n_nc = np.asarray(modes["m_nd"]), np.asarray(modes["n_nc"])
    phi_all = np.asarray(modes["phi_contact"], float)
    # modes the contact cannot excite (zero amplitude at the contact: the sin twins of
    # contracts.py) stay exactly at rest; dropping them is exact and saves time
    if ss is not None and eq1_factor != 1.0:
        raise ParameterError(
            "operating_point.wheel_damping = 'loss_factor' cannot be applied to a coupled "
            "wheel state space (pipeline.scenarios.coupled builds eq 1's damping into it as zeta)"
        )
    coupled = np.abs(phi_all).max(axis=1) > 1e-9 * np.abs(phi_all).max()
    keep = (f <= f_max_hz) & (f >= f_min_hz) & (fam != "rigid") & (f > 1.0) & coupled
    f_ss = None if ss is None or "f_hz" not in ss else np.asarray(ss["f_hz"], float)
    if ss is not None:
        keep = np.ones(len(f), bool) if ss.get("index") is None else np.zeros(len(f), bool)
        if ss.get("index") is not None:
            keep[np.asarray(ss["index"])] = True
        if f_min_hz > 0 and ss.get("index") is None:
            # the same modal truncation as the bare wheel's: the states [q̇_r, q_r] of the
            # modes below f_min leave the coupled state space with their coupling rows
            keep &= f >= f_min_hz
            ss = truncate_ss(ss, keep)
    idx = np.flatnonzero(keep)
    if idx.size == 0:
        raise ResultError(f"no wheel mode below f_max = {f_max_hz} Hz")
    zeta = eq1_factor * np.asarray(modes["zeta"], float)[idx]
    labels = [mode_label(int(m_nd[i]), int(n_nc[i]), fam[i]) for i in idx]
    for lab, z in (added or {}).items():
        hit = [j for j, L in enumerate(labels) if L == lab]
        if not hit:
            raise ParameterError(
                f"added damping names mode {lab}, which is not among the "
                f"retained modes (f <= {f_max_hz} Hz)"
            )
        zeta[hit] += z
    if np.any(zeta >= 1) or np.any(zeta < 0):
        raise ParameterError("modal damping ratio outside [0, 1)")
    phi = np.asarray(modes["phi_contact"], float)[idx]
    f_ret = f[idx] if f_ss is None else f_ss[idx]
    return Wheel(f_hz=f_ret, zeta=zeta, phi=phi, labels=labels, index=idx, n_file=len(f), ss=ss)


def truncate_ss(ss: dict, keep: np.ndarray) -> dict:
    """Drop the modes ``~keep`` from a coupled wheel state space (first 2n states [q̇, q]).

    Removes the states q̇_r, q_r of each dropped mode r (rows and columns of A, rows
    of B, columns of C_disp, C_vel, A_qdd, rows of A_qdd, B_qdd): exactly what
    dropping the mode from the bare wheel does, including its piezo coupling terms.
    Returns a new dict with ``index`` = the kept modes.
    """
    keep = np.asarray(keep, bool)
    n, N = len(keep), ss["A"].shape[0]
    k = np.flatnonzero(keep)
    st = np.concatenate([k, n + k, np.arange(2 * n, N)])
    out = {
        "A": ss["A"][np.ix_(st, st)],
        "B": ss["B"][st],
        "C_disp": ss["C_disp"][:, st],
        "C_vel": ss["C_vel"][:, st],
        "A_qdd": ss["A_qdd"][np.ix_(k, st)],
        "B_qdd": ss["B_qdd"][k],
        "index": k,
    }
    return out


#: lateral arrays of ``statespace.npz`` per rail model (pipeline.squeal.operating_point)
RAIL_ARRAYS = {"head_roll": "lat", "bending_only": "lat_bending"}


def load_track(arrays: dict, rail_model: str = "head_roll") -> Track:
    """Track from ``results/track/statespace.npz`` arrays (contracts.py).

    ``rail_model`` picks the lateral rail (pipeline.squeal.operating_point): ``head_roll``
    (``A_lat``...), ``bending_only`` (``A_lat_bending``...) or ``rigid`` (no lateral
    rail states); the vertical rail is the same in all three.
    """
    if rail_model not in opmod.RAIL_MODELS:
        raise ParameterError(f"rail model {rail_model!r} must be one of {opmod.RAIL_MODELS}")
    try:
        vert = [np.atleast_2d(np.asarray(arrays[k], float)) for k in ("A_vert", "B_vert", "C_vert")]
        if rail_model == "rigid":
            lat = [np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((2, 0))]
        else:
            d = RAIL_ARRAYS[rail_model]
            lat = [np.atleast_2d(np.asarray(arrays[f"{k}_{d}"], float)) for k in "ABC"]
        t = Track(*lat, *vert)
    except KeyError as exc:
        raise ResultError(f"track state space ({rail_model} rail): missing array {exc}") from exc
    for d in ("lat", "vert"):
        A, B, C = getattr(t, f"A_{d}"), getattr(t, f"B_{d}"), getattr(t, f"C_{d}")
        k = A.shape[0]
        if A.shape != (k, k) or B.shape != (k, 1) or C.shape != (2, k):
            raise ResultError(
                f"track state space {d}: shapes A {A.shape}, B {B.shape}, C {C.shape}"
            )
        if k and np.max(np.linalg.eigvals(A).real) >= 0:
            raise ResultError(f"track state space {d} is not asymptotically stable")
    return t


def build(
    modes_path,
    track_path,
    params_path,
    added=None,
    f_max_hz=None,
    wheel_ss_path=None,
    f_min_hz=None,
    case_path=None,
) -> tuple[Model, dict, list]:
    """Load inputs and assemble the model. Returns (model, params, input files).

    ``case_path``: optional operating case file (see :func:`load_params`).
    """
    p = load_params(params_path, case_path)
    op = operating_point(p)
    modes, _ = read_npz(modes_path)
    check_modes(modes, str(modes_path))
    p = with_contact_point(p, modes, str(modes_path))
    contact = contact_from_params(p)
    inputs = [params_path, modes_path] + ([case_path] if case_path is not None else [])
    ss = None
    if wheel_ss_path is not None:
        arr, _ = read_npz(wheel_ss_path)
        n = int(arr["n_modes"])
        if n != len(modes["f_hz"]):
            raise ResultError(
                f"{wheel_ss_path}: {n} modes, but {modes_path} has {len(modes['f_hz'])}"
            )
        ss = {k: arr[k] for k in ("A", "B", "C_disp", "C_vel", "A_qdd", "B_qdd", "f_hz")}
        inputs.append(wheel_ss_path)
    f_min = p["simulation.f_min_hz"] if f_min_hz is None else f_min_hz
    wheel = load_wheel(modes, f_max_hz or p["simulation.f_max_hz"], added, ss, f_min,
                       eq1_factor=op.eq1_factor)
    if track_path is None:
        track = Track.rigid()
    else:
        arr, _ = read_npz(track_path)
        track = load_track(arr, op.rail_model)
        inputs.append(track_path)
    return Model(wheel, track, contact, p["contact.vertical_law"]), p, inputs


def read_added_damping(path: str | Path, case: int | None = None) -> dict[str, float]:
    """Return the added modal damping per mode label of a scenario file (JSON or TOML)."""
    path = Path(path)
    tree = read_toml(path) if path.suffix == ".toml" else read_json(path)
    tree = {k: v for k, v in tree.items() if not str(k).startswith("_")}
    return parse_added_damping(tree, case)


def add_model_arguments(p: argparse.ArgumentParser) -> None:
    """Add the input options every transient action shares: --modes, --track, --params."""
    p.add_argument("--modes", required=True, help="results/modal/modes.npz")
    p.add_argument("--track", default=None, help="results/track/statespace.npz (omit: rigid rail)")
    p.add_argument("--params", default=str(PARAMS), help="params/curving.toml")
