r"""Squeal regimes: where the friction instability is absent, wheel-led or rail-led.

Physics card
------------
The squeal system of pipeline.squeal.model (wheel eq 2-3, track eq 4-5, contact eq
6-10) linearised about the steady curving state, x' = (A + B J C) x with the
contact Jacobian

    J = [[c, μ2(γ2) k_h], [0, k_h]],     c = N (dμ2/dγ)(γ2) / V   (N s/m),

acting on (Δv2, Δy3). Its eigenvalues λ = σ + iω decide the linear outcome:
σ > 0 grows (squeal), and the eigenvector of the fastest root says who moves.

The map sweeps the friction slope dμ2/dγ at γ2 (pipeline.squeal.operating_point: each
slope is reached within eq 7-9 by the creep reduction factor that gives it,
so K, Γ2 and μ2(γ2) are those of one consistent law) across the range from
eq 7-9's saturated value to beyond Table 1's printed (positive) slope, for each lateral
rail model (head_roll, bending_only, rigid) and each shunt state (none; every
scenario by the paper's method, i.e. added modal damping; every scenario with
its circuits as states, pipeline.scenarios.coupled). Per point, of the oscillatory
root with the largest σ:

* ``sigma_max_per_s``, ``f_fastest_hz``;
* ``vr_over_vw`` = |v2 rail| / |v2 wheel| at the contact in its eigenvector;
* ``label_fastest``: ``rail`` when the rail moves more than the wheel
  (vr_over_vw > 1), otherwise the wheel mode (m_n[_family]) with the largest
  share of the eigenvector's wheel modal energy ω²|q|² + |q̇|²;
* ``regime``: ``stable`` (σ ≤ 0), ``wheel`` (wheel-led) or ``rail`` (rail-led);
* ``rail_margin`` = max(0, −c) · max_ω Re Y_rail(ω): the rail alone, the wheel
  held still, is unstable under the friction damper where |c| Re Y_rail > 1
  (Nyquist criterion for 1 + c Y_rail = 0, pipeline.squeal.linear.rail_friction_eigenvalues);
  Y_rail is the lateral point mobility of the rail model's state space, on
  a log grid 20 Hz-12 kHz.

The fastest root's eigenvector comes from two steps of inverse iteration on
its eigenvalue (the eigenvalues alone are three times cheaper than the full
eigendecomposition; tests compare with numpy's eigenvectors). Along a variant's
slopes only the contact's lateral row of J changes, a rank-one update of one fixed
matrix: the eigenvalues at each slope follow from those at the previous one by the
secular equation (pipeline.squeal.rank_one, several times cheaper than LAPACK's QR;
LAPACK solves the slopes where that iteration is not trusted).

States the contact force cannot reach keep their eigenvalues at every slope:
with an orthonormal basis [Z1, Z2] in which Z2 spans the left eigenvectors w of
A with |wᴴB| < 1e-10 |w||B| (e.g. the modes antisymmetric about the contact
plane, and the circuit combinations that drive only them), A + BJC is block
triangular, [[Z1ᵀ(A + BJC)Z1, ·], [0, Z2ᵀAZ2]] (B has no Z2 part, and Z2ᵀAZ1 = 0).
Each slope then solves only the reached block, and the fixed eigenvalues of
Z2ᵀAZ2 (computed once per variant) join the search for the fastest root
(:func:`reachable_part`, on the balanced matrix; where the dropped coupling or
the invariance defect exceeds 1e-10, the full matrix is solved). The eigenvector
is still that of the full matrix (tests compare both routes).

The same linear analysis runs inside every transient (``linear.json``); the map
is the check that the operating cases sit where the map says
(``summary.json``: ``consistent_*``).

Parts: the map splits by shunt group, ``none`` (no shunt) and one group per
scenario (its added-damping and coupled states). Each group is computed on its
own (:func:`compute_part`, action ``squeal regimes-part``, pipeline.squeal.
regimes_part) into ``results/regimes/parts/<group>.json``, so editing one
scenario recomputes only its group; :func:`assemble` puts the groups back in
the order of the whole map (rail model, then group), so the assembled map is
the one :func:`run_map` computes in one process.

Outputs: ``results/regimes/map.json`` (``rows``: one dict per point),
``results/regimes/summary.json`` (per rail model and shunt state the slope
windows of wheel-led and rail-led squeal and the stability boundary, and the
points of the two operating cases), the figure (pipeline.squeal.fig24_regimes).
"""

from __future__ import annotations

import argparse
import os
import time
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
from scipy.linalg import eig, lu_factor, lu_solve, matrix_balance

from pipeline.core.errors import ParameterError, ResultError
from pipeline.core.io import provenance, read_json, read_npz, write_json
from pipeline.core.parallel import fork_map, openblas_threads
from pipeline.core.progress import Progress
from pipeline.squeal import operating_point as opmod
from pipeline.squeal.inputs import (
    as_printed_contact,
    contact_from_params,
    load_params,
    load_track,
    load_wheel,
    operating_point,
    parse_added_damping,
    with_contact_point,
)
from pipeline.squeal.linear import rail_mobility, wheel_energy
from pipeline.squeal.model import Model, RealSystem, Track, contact_jacobian, real_system
from pipeline.squeal.rank_one import RankOne

#: the map's slope grid: fine where the regimes change, coarse on the rising branch
SLOPE_GRID = np.concatenate([np.arange(-9.4, 2.0, 0.2), np.arange(2.0, 12.01, 1.0)])
#: range of the reduction factor on Kalker's coefficient in Polach's creep-force method
#: (O. Polach, Wear 258 (2005) 992-1000: about 0.3 wet to 1.0 dry)
POLACH_RANGE = (0.3, 1.0)
#: frequency grid of the rail margin (Hz)
RAIL_MARGIN_F_HZ = np.geomspace(20.0, 12e3, 1500)


@dataclass
class Variant:
    """One (rail model, shunt state) of the map: the slope-independent parts."""

    rail_model: str
    shunt: str
    model: Model
    rs: RealSystem
    max_re_y_rail: float


def _rail_max_re_y(track: Track) -> float:
    if track.A_lat.shape[0] == 0:
        return 0.0
    return float(np.max(rail_mobility(track, RAIL_MARGIN_F_HZ).real))


def rail_margins(track_arrays, rail_models=opmod.RAIL_MODELS) -> dict[str, float]:
    """Return max_ω Re Y_rail(ω) of each lateral rail model (the wheel and shunts play no part)."""
    return {rail: _rail_max_re_y(load_track(track_arrays, rail)) for rail in rail_models}


def variants(modes, track_arrays, p, scenarios: dict, rail_models=opmod.RAIL_MODELS,
             none: bool = True, margins: dict[str, float] | None = None):
    """Every (rail model, shunt state) as a :class:`Variant`.

    ``scenarios``: {name: {"added": resolved scenario dict or None,
    "wheel_ss": coupled state space dict or None}}; ``none``: include the
    unshunted wheel; ``margins``: :func:`rail_margins`, if already computed.
    """
    margins = rail_margins(track_arrays, rail_models) if margins is None else margins
    op = operating_point(p)
    base = as_printed_contact(p)
    f_max, f_min = p["simulation.f_max_hz"], p["simulation.f_min_hz"]
    wheels = {}
    if none:
        wheels["none"] = load_wheel(modes, f_max, None, None, f_min, op.eq1_factor)
    for name, sc in scenarios.items():
        if sc.get("added") is not None:
            wheels[f"{name}:added"] = load_wheel(
                modes, f_max, sc["added"], None, f_min, op.eq1_factor
            )
        if sc.get("wheel_ss") is not None and op.eq1_factor == 1.0:
            # (a coupled state space carries eq 1's damping as zeta: pipeline.scenarios.coupled)
            ss = sc["wheel_ss"]
            wheels[f"{name}:coupled"] = load_wheel(modes, f_max, None, ss, f_min, op.eq1_factor)
    out = []
    for rail in rail_models:
        track = load_track(track_arrays, rail)
        margin = margins[rail]
        for shunt, wheel in wheels.items():
            model = Model(wheel, track, base, p["contact.vertical_law"])
            out.append(Variant(rail, shunt, model, real_system(model), margin))
    return out


#: relative size below which the contact's coupling to a state is taken as none (module card)
UNREACHED_TOL = 1e-10


@dataclass
class Reached:
    """The block of x' = (A + B J C) x that the contact force reaches, and the rest's roots."""

    A: np.ndarray  # (r, r) Z1ᵀ A Z1 (balanced coordinates)
    B: np.ndarray  # (r, 2) Z1ᵀ B
    C: np.ndarray  # (2, r) C[:2] Z1
    fixed: np.ndarray  # eigenvalues of Z2ᵀ A Z2, the same at every J
    to_full: np.ndarray  # (n, r) D Z1: a root of the block has eigenvector D Z1 y (y its own)


def reachable_part(rs: RealSystem, tol: float = UNREACHED_TOL) -> Reached | None:
    """Split off the states the contact force cannot reach (module card); None: none found.

    Also None where the split is not clean to ``tol`` (the dropped coupling
    |Z2ᵀB|/|B| or the invariance defect |Z2ᵀAZ1|/|A|): the caller solves the full matrix.
    """
    A, (s, _) = matrix_balance(rs.A, permute=False, separate=True)  # D⁻¹ A D, D = diag(s)
    B, C = rs.B / s[:, None], rs.C[:2] * s
    _, W = eig(A, left=True, right=False)
    W = W / np.linalg.norm(W, axis=0)
    drop = np.linalg.norm(W.conj().T @ B, axis=1) < tol * np.linalg.norm(B)
    d = int(np.count_nonzero(drop))
    if d == 0:
        return None
    # a real orthonormal basis of the dropped left eigenvectors (Re, Im of each pair)
    U, sv, _ = np.linalg.svd(np.hstack([W[:, drop].real, W[:, drop].imag]), full_matrices=False)
    if np.count_nonzero(sv > 1e-8 * sv[0]) != d:
        return None
    Q = np.linalg.qr(U[:, :d], mode="complete")[0]
    Z1, Z2 = Q[:, d:], Q[:, :d]
    defect = max(np.linalg.norm(Z2.T @ B) / np.linalg.norm(B),
                 np.linalg.norm(Z2.T @ A @ Z1) / np.linalg.norm(A))
    if defect > tol:
        return None
    return Reached(Z1.T @ A @ Z1, Z1.T @ B, C @ Z1, np.linalg.eigvals(Z2.T @ A @ Z2),
                   s[:, None] * Z1)


def fastest_root(model: Model, rs: RealSystem, J: np.ndarray, reached: Reached | None = None,
                 track: RankOne | None = None) -> dict:
    """Return the oscillatory root of x' = (A + B J C) x with the largest growth rate.

    ``reached``: :func:`reachable_part` of ``rs``, if any (the eigenvalues then come
    from its block and its fixed roots; a root of the block has the eigenvector of
    the block, mapped back, and a fixed root that of the full matrix). ``track``: the
    :class:`pipeline.squeal.rank_one.RankOne` of the matrix solved (the block, or the
    full one), which gives its eigenvalues from the previous slope's (LAPACK where it
    declines).
    """
    Acl = rs.A + rs.B @ J @ rs.C[:2]
    if reached is None:
        lam = _eigenvalues(Acl, J, track)
        n_block = lam.size
    else:
        Ar = reached.A + reached.B @ J @ reached.C
        lam = np.concatenate([_eigenvalues(Ar, J, track), reached.fixed])
        n_block = Ar.shape[0]
    osc = np.flatnonzero(lam.imag > 2 * np.pi * 1.0)
    i = osc[np.argmax(lam[osc].real)]
    L = lam[i]
    if reached is not None and i < n_block:
        v = reached.to_full @ inverse_iteration(Ar, L)
        v /= np.linalg.norm(v)
    else:
        v = inverse_iteration(Acl, L)
    osc = lam[osc]
    e = wheel_energy(model, v[:, None])[:, 0]
    return {
        "sigma_max_per_s": float(L.real),
        "f_fastest_hz": float(L.imag / (2 * np.pi)),
        "vr_over_vw": rail_over_wheel(rs, v),
        "wheel_mode_fastest": model.wheel.labels[int(np.argmax(e))],
        "n_unstable": int(np.count_nonzero(osc.real > 0)),
    }


def _eigenvalues(M: np.ndarray, J: np.ndarray, track: RankOne | None) -> np.ndarray:
    """Eigenvalues of M = A + B J C: ``track``'s where it gives them, else LAPACK's.

    ``track`` then restarts from LAPACK's.
    """
    lam = track.roots(J) if track is not None else None
    if lam is None:
        lam = np.linalg.eigvals(M)
        if track is not None:
            track.restart(lam)
    return lam


def inverse_iteration(M: np.ndarray, L: complex) -> np.ndarray:
    """Return the unit eigenvector of M at its eigenvalue L (two shifted steps, one LU)."""
    lu = lu_factor(M - (L + 1e-9 * abs(L)) * np.eye(M.shape[0]), check_finite=False)
    v = lu_solve(lu, np.ones(M.shape[0], complex), check_finite=False)
    v = lu_solve(lu, v / np.linalg.norm(v), check_finite=False)
    return v / np.linalg.norm(v)


def rail_over_wheel(rs: RealSystem, v: np.ndarray) -> float:
    """|v_rail,2| / |v_wheel,2| of the root with eigenvector ``v``: who leads it (> 1: the rail)."""
    y = rs.C @ v
    vw, vr = abs(y[2]), abs(y[4])
    return float(vr / vw) if vw > 0 else float("inf")


def regime(row: dict) -> str:
    """``stable``, ``wheel`` (wheel-led) or ``rail`` (rail-led), module card."""
    if row["sigma_max_per_s"] <= 0:
        return "stable"
    return "rail" if row["vr_over_vw"] > 1.0 else "wheel"


def _at_slope(v: Variant, slope: float, base) -> tuple[float, Model, np.ndarray]:
    """Return (creep reduction factor, model, contact Jacobian) of the variant at ``slope``."""
    k = opmod.creep_factor_for_slope(base, slope)
    model = replace(v.model, contact=opmod.with_creep_factor(base, k))
    return k, model, contact_jacobian(model)  # [[c, μ2 k_h], [0, k_h]]


def evaluate(v: Variant, slope: float, base, reached: Reached | None = None,
             track: RankOne | None = None) -> dict:
    """One map point: the variant at friction slope ``slope`` (row of ``map.json``).

    ``reached``: :func:`reachable_part` of the variant's system, if any; ``track``: its
    :class:`pipeline.squeal.rank_one.RankOne`, if any.
    """
    k, model, J = _at_slope(v, slope, base)
    c = float(J[0, 0])
    r = fastest_root(model, v.rs, J, reached, track)
    row = {
        "slope": float(slope),  # reached within eq 7-9 to brentq's 1e-13 (tests)
        "creep_reduction_factor": float(k),
        "c_N_s_per_m": float(c),
        "rail_model": v.rail_model,
        "shunt": v.shunt,
        **r,
        "rail_margin": float(max(0.0, -c) * v.max_re_y_rail),
    }
    row["label_fastest"] = "rail" if row["vr_over_vw"] > 1.0 else row["wheel_mode_fastest"]
    row["regime"] = regime(row)
    return row


def slopes_with(marks: dict[str, float], grid=SLOPE_GRID) -> np.ndarray:
    """Return the grid with the marked slopes (operating cases, Table 1) added, sorted, unique."""
    # (+ 0.0 turns the −0.0 that rounding leaves of the grid's ~1e-15 into 0.0)
    return np.unique(np.round(np.concatenate([grid, list(marks.values())]), 12)) + 0.0


def _single_blas_thread():
    openblas_threads(1).__enter__()  # for the life of the worker (pipeline.core.parallel)


def compute(vs: list[Variant], slopes, base, progress=None, workers: int = 2) -> list[dict]:
    """Every variant at every slope, ``workers`` variants at a time (forked processes).

    The eigenvalue problems have 200-400 states: each worker runs OpenBLAS on one
    thread (pipeline.core.parallel); the rows are those of the serial loop, in its order.
    """
    def one(i):
        reached, rs = reachable_part(vs[i].rs), vs[i].rs
        # the roots of the matrix solved (the reached block, or the full one) followed from
        # slope to slope
        solved = ((reached.A, reached.B, reached.C) if reached is not None
                  else (rs.A, rs.B, rs.C[:2]))
        track = RankOne.of(*solved, _at_slope(vs[i], float(slopes[0]), base)[2])
        return [evaluate(vs[i], float(s), base, reached, track) for s in slopes]

    with openblas_threads(1):  # in this process too, so the rows do not depend on ``workers``
        done = fork_map(one, list(range(len(vs))), workers,
                        progress=(lambda _i: progress()) if progress is not None else None,
                        init=_single_blas_thread)
    return [r for part in done for r in part]


def windows(rows: list[dict]) -> dict:
    """Per (rail, shunt): slope ranges of each regime and the stability boundary."""
    out = {}
    keys = sorted({(r["rail_model"], r["shunt"]) for r in rows})
    for rail, shunt in keys:
        sel = sorted((r for r in rows if r["rail_model"] == rail and r["shunt"] == shunt),
                     key=lambda r: r["slope"])
        tag = f"{rail}__{shunt}"
        for reg in ("wheel", "rail"):
            s = [r["slope"] for r in sel if r["regime"] == reg]
            out[f"{tag}__{reg}_led_slope_min"] = min(s) if s else None
            out[f"{tag}__{reg}_led_slope_max"] = max(s) if s else None
        unstable = [r["slope"] for r in sel if r["regime"] != "stable"]
        # squeal stops above this slope (the largest unstable slope of the grid)
        out[f"{tag}__squeal_slope_max"] = max(unstable) if unstable else None
    return out


def damping_reading_effect(modes, track_arrays, scs, base, cases: dict,
                           none: bool = True, margins: dict[str, float] | None = None) -> dict:
    """Return the fastest root of each case under both readings of eq 1 (η as ζ, η as loss factor).

    Keys ``<case>__<shunt>__<reading>__sigma_max_per_s`` (and ``__label_fastest``,
    ``__regime``) at the case's own slope and rail model, for no shunt and each
    scenario by added damping (a coupled state space has eq 1 built in as ζ).
    """
    out = {}
    for tag, p in cases.items():
        slope = contact_from_params(p).slope_0
        rail = operating_point(p).rail_model
        for reading in opmod.WHEEL_DAMPING:
            q = dict(p)
            q["operating_point.wheel_damping"] = reading
            for v in variants(modes, track_arrays, q, scs, rail_models=(rail,), none=none,
                              margins=margins):
                if v.shunt.endswith(":coupled"):  # built with eq 1 as zeta: like with like
                    continue
                r = evaluate(v, slope, base)
                key = f"{tag}__{v.shunt}__{reading}"
                out[f"{key}__sigma_max_per_s"] = r["sigma_max_per_s"]
                out[f"{key}__f_fastest_hz"] = r["f_fastest_hz"]
                out[f"{key}__label_fastest"] = r["label_fastest"]
                out[f"{key}__regime"] = r["regime"]
    return out


def load_scenarios(names, results: Path) -> dict:
    """Return the resolved scenario files and coupled state spaces of ``results`` for ``names``.

    Both are required for every named scenario (a missing one is a one-line error,
    not a silently shorter map).
    """
    out = {}
    for name in names:
        tree = read_json(results / "scenarios" / f"{name}.json")
        tree = {k: v for k, v in tree.items() if not str(k).startswith("_")}
        added = parse_added_damping(tree)
        ss_path = results / "coupled" / name / "wheel_ss.npz"  # required: a one-line error
        arr, _ = read_npz(ss_path)  # names the missing file and its make target
        ss = {k: arr[k] for k in ("A", "B", "C_disp", "C_vel", "A_qdd", "B_qdd", "f_hz")}
        out[name] = {"added": added, "wheel_ss": ss, "files": [ss_path]}
    return out


def load_cases(modes, params, case) -> tuple[dict, dict, dict]:
    """Return (modes arrays, as-printed parameters, paper-case parameters)."""
    modes_arr, _ = read_npz(modes)
    p = with_contact_point(load_params(params), modes_arr, str(modes))
    p_case = with_contact_point(load_params(params, case), modes_arr, str(modes))
    return modes_arr, p, p_case


def marks_of(p: dict, p_case: dict) -> dict[str, float]:
    """Return the marked slopes: the two operating cases and Table 1's printed slope."""
    return {"as_printed": contact_from_params(p).slope_0,
            "paper_case": contact_from_params(p_case).slope_0,
            "table1": p["curving.friction_slope_table1"]}


def compute_part(modes_arr, track_arr, p, p_case, scs: dict, none: bool, progress=None,
                 workers: int = 2) -> dict:
    """Return one shunt group of the map (module card): its rows and eq 1's reading effect.

    ``none``: the unshunted group (``scs`` empty); else the group of the one
    scenario in ``scs``.
    """
    if none == bool(scs) or len(scs) > 1:
        raise ValueError("a regime part is the unshunted group or exactly one scenario")
    base = as_printed_contact(p)
    slopes = slopes_with(marks_of(p, p_case))
    margins = rail_margins(track_arr)
    vs = variants(modes_arr, track_arr, p, scs, none=none, margins=margins)
    t0 = time.perf_counter()
    rows = compute(vs, slopes, base, progress, workers)
    wall = time.perf_counter() - t0
    damping = damping_reading_effect(modes_arr, track_arr, scs, base,
                                     {"as_printed": p, "paper_case": p_case}, none=none,
                                     margins=margins)
    return {"group": "none" if none else next(iter(scs)), "rows": rows,
            "slopes": [float(x) for x in slopes], "damping_reading": damping, "wall_s": wall,
            "n_variants": len(vs)}


def assemble(parts: list[dict], p: dict, p_case: dict) -> tuple[dict, dict]:
    """Return (map, summary) of the whole map from its groups (``parts``: none first)."""
    if not parts or parts[0]["group"] != "none":
        raise ResultError("regimes: the unshunted part must come first")
    for q in parts[1:]:
        if q["slopes"] != parts[0]["slopes"]:
            raise ResultError(f"regimes: part {q['group']!r} was computed on another slope grid "
                              "than part 'none' (stale part: rebuild it)")
    rows = [r for rail in opmod.RAIL_MODELS for q in parts for r in q["rows"]
            if r["rail_model"] == rail]
    marks = marks_of(p, p_case)
    base = as_printed_contact(p)
    as_printed, paper = contact_from_params(p), contact_from_params(p_case)
    op_p, op_c = operating_point(p), operating_point(p_case)
    summ = {
        "as_printed_slope": as_printed.slope_0,
        "as_printed_creep_reduction_factor": opmod.creep_factor(base, as_printed),
        "as_printed_rail_model": op_p.rail_model,
        "paper_case_name": p_case["case.name"],
        "paper_case_slope": paper.slope_0,
        "paper_case_creep_reduction_factor": opmod.creep_factor(base, paper),
        "paper_case_rail_model": op_c.rail_model,
        "paper_case_creep_factor_in_polach_range": bool(
            POLACH_RANGE[0] <= opmod.creep_factor(base, paper) <= POLACH_RANGE[1]),
        "paper_case_wheel_damping": op_c.wheel_damping,
        "table1_slope": marks["table1"],
        "table1_creep_reduction_factor": opmod.creep_factor_for_slope(base, marks["table1"]),
        "n_points": len(rows),
        "n_slopes": len(parts[0]["slopes"]),
        "slope_min": min(parts[0]["slopes"]),
        "slope_max": max(parts[0]["slopes"]),
        "map_wall_s": sum(q["wall_s"] for q in parts),
    }
    for tag, rail in (("as_printed", op_p.rail_model), ("paper_case", op_c.rail_model)):
        s0 = marks[tag]
        for r in rows:
            if r["rail_model"] == rail and abs(r["slope"] - s0) < 1e-9:
                key = f"{tag}__{r['shunt']}"
                summ[f"{key}__sigma_max_per_s"] = r["sigma_max_per_s"]
                summ[f"{key}__f_fastest_hz"] = r["f_fastest_hz"]
                summ[f"{key}__label_fastest"] = r["label_fastest"]
                summ[f"{key}__regime"] = r["regime"]
                summ[f"{key}__vr_over_vw"] = r["vr_over_vw"]
    summ.update(windows(rows))
    for q in parts:
        summ.update(q["damping_reading"])
    return {"rows": rows, "marks": marks}, summ


def scenario_files(results, scs: dict) -> list[Path]:
    """Return the input files of the loaded scenarios ``scs`` (:func:`load_scenarios`)."""
    return [Path(results) / "scenarios" / f"{n}.json" for n in scs] + [
        f for sc in scs.values() for f in sc["files"]]


def prov_of(params, case, p, p_case, inputs, scenarios) -> dict:
    """Return the provenance of a map or part file: its inputs and both operating points."""
    return provenance([params, case, *inputs], {"as_printed": operating_point(p).as_dict(),
                                                "paper_case": operating_point(p_case).as_dict(),
                                                "scenarios": list(scenarios)})


def run_map(modes, track, params, case, output, scenarios=(), results=Path("results"),
            bench=None, workers: int = 2) -> Path:
    """Compute every group in this process; write ``map.json`` and ``summary.json`` to ``output``.

    The Makefile computes the groups one per job instead (:func:`compute_part`,
    :func:`write_assembled`); ``make bench`` times this whole map.
    """
    t0 = time.perf_counter()
    modes_arr, p, p_case = load_cases(modes, params, case)
    track_arr, _ = read_npz(track)
    scs = load_scenarios(scenarios, Path(results))
    parts = []
    with Progress("regime map (shunt groups)", 1 + len(scs)) as prog:
        for g in [{}] + [{n: sc} for n, sc in scs.items()]:
            parts.append(compute_part(modes_arr, track_arr, p, p_case, g, not g, None, workers))
            prog.update(1)
    mp, summ = assemble(parts, p, p_case)
    prov = prov_of(params, case, p, p_case, [modes, track, *scenario_files(results, scs)],
                   scenarios)
    out = Path(output)
    write_json(out / "map.json", mp, prov)
    if bench is not None:
        wall = summ["map_wall_s"]
        write_json(Path(bench), {"regimes_wall_s": time.perf_counter() - t0,
                                 "map_wall_s": wall, "n_points": len(mp["rows"]),
                                 "points_per_s": len(mp["rows"]) / wall, "workers": workers,
                                 "load_average_1_5_15": list(os.getloadavg())}, prov)
    return write_json(out / "summary.json", summ, prov)


def write_assembled(part_paths, modes, params, case, output) -> Path:
    """Assemble the part files (none first) into ``map.json`` and ``summary.json`` in ``output``."""
    _, p, p_case = load_cases(modes, params, case)
    parts = [read_json(f) for f in part_paths]
    mp, summ = assemble(parts, p, p_case)
    prov = prov_of(params, case, p, p_case, [modes, *part_paths],
                 [q["group"] for q in parts[1:]])
    out = Path(output)
    write_json(out / "map.json", mp, prov)
    return write_json(out / "summary.json", summ, prov)


def add_map_inputs(ap: argparse.ArgumentParser, track_required: bool = True) -> None:
    """Add the inputs shared by ``squeal regimes`` and ``squeal regimes-part``."""
    ap.add_argument("--modes", required=True, help="results/modal/modes.npz")
    ap.add_argument("--track", required=track_required, default=None,
                    help="results/track/statespace.npz"
                    + ("" if track_required else " (needed unless --parts is given)"))
    ap.add_argument("--params", required=True, help="params/curving.toml (the as-printed case)")
    ap.add_argument("--operating-point", required=True,
                    help="the paper case's operating case file (params/paper_case.toml)")
    ap.add_argument("--workers", type=int, default=2,
                    help="variants solved at a time in forked processes (1: serial)")


def add_arguments(ap: argparse.ArgumentParser) -> None:
    """Options of ``python -m pipeline squeal regimes``."""
    add_map_inputs(ap, track_required=False)
    ap.add_argument("--parts", nargs="*", default=None,
                    help="assemble these part files (results/regimes/parts/<group>.json, "
                    "none.json first, from `squeal regimes-part`) instead of computing")
    ap.add_argument("--scenarios", nargs="*", default=[],
                    help="shunted scenario names (results/scenarios/<name>.json, "
                    "results/coupled/<name>/wheel_ss.npz)")
    ap.add_argument("--results", default="results", help="results folder of the scenarios")
    ap.add_argument("--out", required=True,
                    help="the folder to write map.json and summary.json into (results/regimes)")
    ap.add_argument("--bench", default=None,
                    help="also write timings here (results/bench/regimes.json)")


def main(a: argparse.Namespace) -> None:
    """Compute the regime map (or assemble it from its parts) and write it."""
    if a.parts:
        write_assembled(a.parts, a.modes, a.params, a.operating_point, a.out)
        return
    if a.track is None:
        raise ParameterError("squeal regimes: --track is needed to compute the map")
    run_map(a.modes, a.track, a.params, a.operating_point, a.out, a.scenarios,
            Path(a.results), a.bench, a.workers)
