"""Parameter studies on a Dask cluster: squeal occurrence maps and shunt detuning.

Physics card
------------
Each point of a study is the linear stability analysis of pipeline.squeal.linear
(``stability``): the wheel (eq 2-3) + track (eq 4-5) + contact (eq 6-10) system
linearised about the steady curving state, whose complex eigenvalues λ give the
growth rate σ = Re λ (1/s) and frequency Im λ/2π (Hz) of each mode. A point
*squeals* when an oscillatory eigenvalue of the coupled system has σ > 0 (the
transient's early exponential growth; pipeline.squeal.analysis checks the two
agree). The points of one curving scenario share the system and differ only in the
contact's lateral row of the Jacobian, so their roots are those of a rank-one update
of one diagonalised matrix (pipeline.squeal.rank_one, as the regime map finds
them), each root labelled from its eigenvector of that update, the fastest root's
vector from inverse iteration; LAPACK solves a point where that iteration declines,
and every detuning point (each has its own wheel).

Studies
-------
``curving``  creepage γ2 × train speed V (the two curving inputs of Table 1 and
             §3 that set the friction law's operating point, eq 7-9), per
             scenario with the paper's method (bare modes + added damping from
             the resolved scenario). Metrics: ``sigma_max_per_s`` (largest
             growth rate), ``f_squeal_hz`` (its frequency), ``n_unstable``,
             ``squeal`` (1/0), ``sigma_per_s_<m>_<n>`` (largest σ of the
             eigenvalues dominated by axial mode (m, n), for (0,0), (2,0), (3,0)).
``detuning`` each shunted scenario's inductances × (1 + δ), δ ∈ [−5 %, +5 %]:
             the fully coupled wheel + circuits (pipeline.scenarios.coupled).
             Metrics per (2,0), (3,0): ``zeta_least_<m>_<n>``, the least
             eigenvalue damping of the free wheel + circuits near the mode (the
             squeal-relevant one; maximal where the two RL eigenvalues
             coalesce, slightly below Hagood's L), ``zeta_eq_<m>_<n>`` =
             1/(2 max|H/H_static|) of the modal receptance (the quantity
             Hagood & von Flotow's tuning maximises); and ``sigma_max_per_s``
             of the squeal system with that wheel. The paper's method cannot see detuning
             (its added damping is fixed), so this is where it is blind.

Execution: the client reads the inputs once into a plain dict of arrays (the
*context*), scatters it to the workers, and maps :func:`evaluate` over the
points; so a remote cluster needs no access to the files. ``--scheduler
tcp://host:port`` uses an existing cluster, the default a ``LocalCluster``,
``--serial`` no Dask at all. Results are sorted by point index, so the table is
the same whichever way it was computed. A detuning point's wheel + circuits and its
wheel-only metrics do not depend on the operating case, so a process that runs the
study for both cases (``--then``) builds and measures each of them once. Outputs: a
tidy CSV (one row per point and metric, pipeline.squeal.sweep_table), a JSON beside it
(provenance and the CSV's SHA-256). Figs 22 and 23 are separate actions that read the CSV
(pipeline.squeal.fig22_creepage_speed, pipeline.squeal.fig23_detuning).
"""

from __future__ import annotations

import argparse
import hashlib
import itertools
import math
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from pipeline.core.errors import ParameterError, ResultError
from pipeline.core.io import provenance, read_json, read_npz
from pipeline.core.parallel import openblas_threads
from pipeline.core.progress import Progress
from pipeline.scenarios import coupled as cs
from pipeline.scenarios.resolve import zeta_added_from
from pipeline.squeal import operating_point as opmod
from pipeline.squeal import regimes
from pipeline.squeal.inputs import (
    as_printed_contact,
    contact_from_params,
    load_params,
    load_track,
    load_wheel,
    operating_point,
    with_contact_point,
)
from pipeline.squeal.linear import stability, wheel_energy
from pipeline.squeal.model import Model, RealSystem, Track, contact_jacobian, real_system
from pipeline.squeal.rank_one import RankOne
from pipeline.squeal.sweep_table import write_outputs

MODE_KEYS = ("f_hz", "zeta", "m_nd", "n_nc", "family", "phi_contact")


def context(modes_path, track_path, curving_path, scenario_jsons, coupling_path=None,
            free_wheel_path=None, case_path=None) -> dict:
    """Read every input once into plain arrays and dicts (picklable, file-free).

    ``case_path``: an operating case file (pipeline.squeal.operating_point). Its creep
    reduction factor, found at Table 1's state, is held fixed over the sweep (a
    property of the surfaces), so the slope varies with γ2 and V as eq 7-9 say.
    """
    modes, _ = read_npz(modes_path)
    p = with_contact_point(load_params(curving_path, case_path), modes,
                                  str(modes_path))
    creep = opmod.creep_factor(as_printed_contact(p), contact_from_params(p))
    ctx: dict[str, Any] = {
        "modes": {k: np.asarray(modes[k]) for k in MODE_KEYS},
        "params": p,
        "creep_factor": creep,
        # the contact at the params' own creepage and speed: the curving study's reference
        "nominal_contact": opmod.with_creep_factor(as_printed_contact(p), creep),
        "track": None, "coupling": None, "free_wheel": None, "scenarios": {},
        "inputs": [str(modes_path), str(curving_path)]
        + ([str(case_path)] if case_path is not None else []),
        # what the wheel + circuits of a detuning point depend on (not the operating case)
        "wheel_key": (str(modes_path), str(coupling_path), str(free_wheel_path),
                      tuple(str(x) for x in scenario_jsons), float(p["simulation.f_max_hz"])),
    }
    if track_path is not None:
        arr, _ = read_npz(track_path)
        ctx["track"] = {k: np.asarray(arr[k]) for k in arr}
        ctx["inputs"].append(str(track_path))
    if coupling_path is not None:
        arr, _ = read_npz(coupling_path)
        keys = ("f_short_hz", "m_nd", "n_nc", "family", "phi_contact", "Theta", "CS_F",
                "CS_matrix_F")
        ctx["coupling"] = {k: np.asarray(arr[k]) for k in keys if k in arr}
        ctx["inputs"].append(str(coupling_path))
    if free_wheel_path is not None:
        arr, _ = read_npz(free_wheel_path)
        ctx["free_wheel"] = {k: np.asarray(arr[k]) for k in ("f_hz", "m_nd", "n_nc", "family")}
        ctx["inputs"].append(str(free_wheel_path))
    for p in scenario_jsons:
        d = read_json(p)
        ctx["scenarios"][d["scenario"]] = {k: v for k, v in d.items() if not k.startswith("_")}
        ctx["inputs"].append(str(p))
    if not ctx["scenarios"]:
        raise ParameterError("sweep: no scenario given (results/scenarios/<name>.json)")
    return ctx


def _added(sc: dict) -> dict[str, float]:
    return {f"{m}_{n}": z for (m, n), z in zeta_added_from(sc).items()}


def _model(ctx: dict, scenario: str, gamma2: float, speed: float, wheel_ss: dict | None = None):
    p = dict(ctx["params"])
    p["curving.lateral_creepage"] = float(gamma2)
    p["curving.speed_m_s"] = float(speed)
    op = operating_point(p)
    contact = opmod.with_creep_factor(as_printed_contact(p), ctx["creep_factor"])
    f_max, f_min = p["simulation.f_max_hz"], p["simulation.f_min_hz"]
    added = None if wheel_ss is not None else _added(ctx["scenarios"][scenario])
    wheel = load_wheel(ctx["modes"], f_max, added, wheel_ss, f_min, op.eq1_factor)
    track = (Track.rigid() if ctx["track"] is None
             else load_track(ctx["track"], op.rail_model))
    return Model(wheel, track, contact, p["contact.vertical_law"])


#: ``regime_code`` of a sweep point (pipeline.squeal.regimes.regime)
REGIME_CODE = {"stable": 0.0, "wheel": 1.0, "rail": 2.0}


#: the curving study's rank-one eigenvalue solvers (pipeline.squeal.rank_one) with the roots
#: they start from, by the content of the system (A, B, C) and of the reference Jacobian
#: (the contact's at the params' own creepage and speed): every point of a system starts
#: from those same roots, so its numbers do not depend on which points this process
#: evaluated before (serial and Dask tables agree bit for bit)
_RANK_ONE: dict[bytes, tuple[RankOne, np.ndarray]] = {}


def _rank_one(ctx: dict, model: Model, rs: RealSystem) -> tuple[RankOne, np.ndarray]:
    """Return the rank-one solver of the system ``rs`` of ``model`` and its start (made once)."""
    J0 = contact_jacobian(replace(model, contact=ctx["nominal_contact"]))
    key = hashlib.blake2b(b"".join(np.ascontiguousarray(x).tobytes()
                                   for x in (rs.A, rs.B, rs.C, J0)), digest_size=20).digest()
    if key not in _RANK_ONE:
        solver = RankOne.of(rs.A, rs.B, rs.C[:2], J0)
        _RANK_ONE[key] = (solver, solver.last.copy())
    return _RANK_ONE[key]


def _roots(model: Model, rs: RealSystem, rank_one: tuple[RankOne, np.ndarray] | None = None
           ) -> tuple:
    """Return [(σ (1/s), f (Hz), label)] of the roots above 1 Hz by falling σ, the first's vector.

    The oscillatory roots above 1 Hz, as pipeline.squeal.regimes.fastest_root takes them,
    each labelled by the wheel mode of the largest energy share in its eigenvector
    (pipeline.squeal.linear.wheel_energy). With ``rank_one`` (:func:`_rank_one`) the roots
    and the eigenvectors come from the secular equation (pipeline.squeal.rank_one) and the
    fastest root's vector from inverse iteration, as the regime map takes it; where that
    solver declines, and without it, from LAPACK (pipeline.squeal.linear.stability).
    """
    if rank_one is not None:
        solver, start = rank_one
        J = contact_jacobian(model)
        solver.restart(start)
        z = solver.roots(J)
        if z is not None:
            z = z[z.imag > 2 * np.pi * 1.0]
            if z.size == 0:
                return [], None
            z = z[np.argsort(-z.real, kind="stable")]
            vectors = solver.vectors(z, J, slice(0, 2 * model.wheel.n))
            lab = np.argmax(wheel_energy(model, vectors), axis=0)
            v = regimes.inverse_iteration(rs.A + rs.B @ J @ rs.C[:2], z[0])
            return [(float(x.real), float(x.imag / (2 * np.pi)), model.wheel.labels[r])
                    for x, r in zip(z, lab, strict=True)], v
    eig = [e for e in stability(model, left=False) if e["f_hz"] > 1.0]  # by decreasing σ
    return ([(e["sigma_per_s"], e["f_hz"], e["mode"]) for e in eig],
            eig[0]["_right"] if eig else None)


def _stability_metrics(model: Model, rank_one: tuple[RankOne, np.ndarray] | None = None,
                       rs: RealSystem | None = None) -> dict[str, float]:
    """Metrics of the linearised squeal system of ``model`` (module card; :func:`_roots`).

    ``rs``: ``model``'s real_system, if already assembled.
    """
    rs = real_system(model) if rs is None else rs
    roots, v = _roots(model, rs, rank_one)
    top = roots[0] if roots else None   # the roots come by decreasing growth rate
    unstable = [r for r in roots if r[0] > 0]
    out = {"sigma_max_per_s": top[0] if top else float("nan"),
           "f_squeal_hz": top[1] if top else float("nan"),
           "n_unstable": float(len(unstable)), "squeal": float(bool(unstable))}
    # who leads the fastest root: its eigenvector's rail/wheel lateral velocity ratio
    out["vr_over_vw"] = (regimes.rail_over_wheel(rs, v) if top
                         else float("nan"))
    out["regime_code"] = (REGIME_CODE[regimes.regime(out)] if top else float("nan"))
    for lab in ("0_0", "2_0", "3_0"):   # the paper's squealing modes (§4.1)
        own = [r[0] for r in roots if r[2] == lab]
        if own:
            out[f"sigma_per_s_{lab}"] = max(own)
    return out


def _coupled(ctx: dict, scenario: str, detune_L: float):
    sc = ctx["scenarios"][scenario]
    if ctx["coupling"] is None:
        raise ResultError("sweep detuning: needs results/piezo/coupling.npz (--coupling)")
    R = np.array([np.inf if v == "inf" else float(v) for v in sc["R_ohm"]])
    L = np.asarray(sc["L_H"], float) * detune_L
    keep = cs.retained(ctx["modes"], ctx["params"]["simulation.f_max_hz"])
    return cs.wheel_model(ctx["modes"], ctx["coupling"], R, L, keep,
                          free_wheel=ctx.get("free_wheel"))


#: the detuning points' wheel + circuits and their wheel-only metrics, by
#: (``ctx["wheel_key"]``, scenario, L factor): a process that runs the detuning study for
#: both operating cases (``--then``) builds and measures each wheel once
_WHEELS: dict[tuple, tuple] = {}


def _detuned_wheel(ctx: dict, scenario: str, detune_L: float) -> tuple:
    """Return (wheel + circuits, short-circuit frequencies, wheel-only metrics) of a point."""
    key = (ctx["wheel_key"], scenario, float(detune_L))
    if key not in _WHEELS:
        b, f = _coupled(ctx, scenario, detune_L)
        m, metrics = ctx["modes"], {}
        for lab in ("2_0", "3_0"):
            mm, nn = (int(x) for x in lab.split("_"))
            hit = np.flatnonzero((m["m_nd"] == mm) & (m["n_nc"] == nn)
                                 & (np.asarray(m["family"]).astype(str) == "axial"))
            if hit.size:
                i = int(hit[0])
                metrics[f"zeta_least_{lab}"] = cs.least_damping(b, f, i)
                zeta = np.asarray(m["zeta"], float)
                metrics[f"zeta_eq_{lab}"] = cs.zeta_eq_frf(f, zeta, b.Theta, b.CS_F, b.R_ohm,
                                                           b.L_H, i)
        _WHEELS[key] = (b, f, metrics)
    return _WHEELS[key]


def evaluate(ctx: dict, task: dict) -> dict:
    """Metrics of one sweep point (pure: the same task gives the same numbers)."""
    study, s = task["study"], task["scenario"]
    p = ctx["params"]
    if study == "curving":
        model = _model(ctx, s, task["gamma2"], task["speed_m_s"])
        rs = real_system(model)
        out = _stability_metrics(model, _rank_one(ctx, model, rs), rs)
    elif study == "detuning":
        b, f, wheel_metrics = _detuned_wheel(ctx, s, task["detune_L"])
        ss = {"A": b.A, "B": b.B, "C_disp": b.C_disp, "C_vel": b.C_vel, "A_qdd": b.A_qdd,
              "B_qdd": b.B_qdd, "f_hz": f}
        out = _stability_metrics(_model(ctx, s, p["curving.lateral_creepage"],
                                        p["curving.speed_m_s"], ss))
        out.update(wheel_metrics)
    else:
        raise ParameterError(f"sweep: unknown study {study!r} (curving | detuning)")
    return {"index": task["index"], **{k: v for k, v in task.items() if k != "index"}, **out}


def grid(study: str, scenarios: list[str], **axes) -> list[dict]:
    """Points of a study: the Cartesian product of its axes, numbered."""
    if study == "curving":
        pts = itertools.product(scenarios, axes["gamma2"], axes["speed_m_s"])
        keys = ("scenario", "gamma2", "speed_m_s")
    elif study == "detuning":
        pts = itertools.product(scenarios, axes["detune_L"])
        keys = ("scenario", "detune_L")
    else:
        raise ParameterError(f"sweep: unknown study {study!r} (curving | detuning)")
    return [{"index": i, "study": study, **dict(zip(keys, (v if isinstance(v, str) else float(v)
                                                        for v in pt), strict=True))}
            for i, pt in enumerate(pts)]


def run_serial(ctx: dict, tasks: list[dict], label: str = "sweep") -> list[dict]:
    """Evaluate every point in this process, OpenBLAS on one thread.

    The points are 200-400-state eigenproblems, which gain nothing from BLAS
    threads; make runs the per-scenario parts side by side, one per core
    (pipeline.core.parallel.openblas_threads).
    """
    out = []
    with Progress(label, len(tasks)) as prog, openblas_threads(1):
        for t in tasks:
            out.append(evaluate(ctx, t))
            prog.update(1)
    return sorted(out, key=lambda r: r["index"])


def run_dask(ctx: dict, tasks: list[dict], scheduler: str | None = None, n_workers: int = 2,
             processes: bool = True, label: str = "sweep") -> list[dict]:
    """Evaluate the points on a Dask cluster (``scheduler`` address, or a new LocalCluster)."""
    from distributed import Client, LocalCluster, as_completed  # lazy: only a Dask run needs it
    cluster = None
    if scheduler is None:
        cluster = LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=processes,
                               dashboard_address=":0", silence_logs=40)
        client = Client(cluster)
    else:
        client = Client(scheduler, timeout=30)
    try:
        ctx_f = client.scatter(ctx, broadcast=True)
        futs = [client.submit(evaluate, ctx_f, t, pure=False) for t in tasks]
        out = []
        with Progress(f"{label} on {client.scheduler.address}", len(futs)) as prog:
            for fut in as_completed(futs):
                out.append(fut.result())
                prog.update(1)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    return sorted(out, key=lambda r: r["index"])


def _axis(text: str) -> np.ndarray:
    """``lo:hi:n`` (inclusive, n points) or a comma list."""
    try:
        if ":" in text:
            lo, hi, n = text.split(":")
            return np.linspace(float(lo), float(hi), int(n))
        return np.array([float(x) for x in text.split(",")])
    except ValueError as exc:
        raise ParameterError(f"sweep axis {text!r}: expected lo:hi:n or a,b,c") from exc


def run_study(study, modes, track, params, scenario_jsons, output, coupling=None,
              scheduler=None, serial=False, n_workers=2, free_wheel=None, case=None,
              **axes) -> Path:
    """Run one study and write its CSV and JSON (``case``: operating case file)."""
    ctx = context(modes, track, params, scenario_jsons, coupling, free_wheel, case)
    names = list(ctx["scenarios"])
    if study == "detuning":
        names = [s for s in names if any(v != "inf" for v in ctx["scenarios"][s]["R_ohm"])]
        if not names:
            raise ParameterError("sweep detuning: no shunted scenario given")
    tasks = grid(study, names, **axes)
    for a, vals in axes.items():
        if any(not math.isfinite(x) for x in vals):
            raise ParameterError(f"sweep: axis {a} has non-finite values")
    results = run_serial(ctx, tasks) if serial else run_dask(ctx, tasks, scheduler, n_workers)
    executor = "serial" if serial else (scheduler or "LocalCluster")

    prov = provenance(ctx["inputs"], {"study": study, "executor": executor,
                                      "operating_point":
                                          operating_point(ctx["params"]).as_dict(),
                                      "creep_reduction_factor": ctx["creep_factor"],
                                      **{k: list(v) for k, v in axes.items()}})
    return write_outputs(results, output, prov)


def add_arguments(ap: argparse.ArgumentParser) -> None:
    """Options of ``python -m pipeline squeal sweep``."""
    ap.add_argument("--study", required=True, choices=("curving", "detuning"),
                    help="curving: creepage x speed; detuning: inductances x (1 + delta)")
    ap.add_argument("--modes", required=True, help="results/modal/modes.npz")
    ap.add_argument("--track", default=None, help="results/track/statespace.npz (omit: rigid rail)")
    ap.add_argument("--params", required=True, help="params/curving.toml")
    ap.add_argument("--operating-point", default=None,
                    help="operating case file (params/paper_case.toml)")
    ap.add_argument("--scenarios", nargs="+", required=True, help="results/scenarios/<name>.json")
    ap.add_argument("--coupling", default=None, help="results/piezo/coupling.npz (detuning)")
    ap.add_argument("--free-wheel", default=None,
                    help="results/modal/modes_free_wheel.npz (the patches' frequency shift)")
    ap.add_argument("--gamma", default="2e-3:10e-3:9", help="creepage axis lo:hi:n (curving)")
    ap.add_argument("--speed", default="5:20:7", help="speed axis m/s lo:hi:n (curving)")
    ap.add_argument("--detune", default="0.95:1.05:11", help="L factor axis lo:hi:n (detuning)")
    ap.add_argument("--scheduler", default=None, help="tcp://host:port of an existing cluster")
    ap.add_argument("--serial", action="store_true", help="no Dask: evaluate in this process")
    ap.add_argument("--workers", type=int, default=2, help="LocalCluster workers")
    ap.add_argument("--out", required=True,
                    help="the tidy CSV to write (its JSON record is written beside it)")


def main(a: argparse.Namespace) -> None:
    """Run one study and write its table."""
    axes = ({"gamma2": _axis(a.gamma), "speed_m_s": _axis(a.speed)} if a.study == "curving"
            else {"detune_L": _axis(a.detune)})
    run_study(a.study, a.modes, a.track, a.params, a.scenarios, a.out, a.coupling,
              a.scheduler, a.serial, a.workers, a.free_wheel, a.operating_point, **axes)
