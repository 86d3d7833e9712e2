"""Action ``bench``: the production integrator against scipy's solve_ivp over one window.

Card
----
Runs the baseline transient once in full (its simulated seconds per wall
second), then, from the state at half the record (in the limit cycle), the same
window twice: with the production integrator (pipeline.squeal.integrator) and
with a straightforward reference, ``scipy.integrate.solve_ivp`` (DOP853,
rtol 1e-9) of x' = A x + B g(C x) in the paper's real basis. Writes the speed-up
and the relative L2 difference of the wheel's lateral velocity (``--out``, a
JSON file).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp

from pipeline.core.io import provenance, write_json
from pipeline.squeal.inputs import add_model_arguments, build
from pipeline.squeal.integrator import (
    DivergenceError,
    choose_step,
    diagonalise,
    simulate,
    top_frequency,
    z_to_x,
)
from pipeline.squeal.model import Model, contact_forces, real_system


def simulate_reference(
    model: Model,
    x0: np.ndarray,
    t0: float,
    t_end: float,
    t_eval: np.ndarray,
    rtol: float = 1e-9,
    method: str = "DOP853",
):
    """``scipy.integrate.solve_ivp`` of x' = A x + B g(C x) in the paper's real basis."""
    rs = real_system(model)
    A, B, C2 = rs.A, rs.B, rs.C[:2]

    def rhs(_t, x):
        y = C2 @ x
        return A @ x + B @ np.array(contact_forces(model, y[0], y[1]))

    scale = np.maximum(np.abs(x0), 1e-30)
    atol = rtol * np.maximum(scale, np.max(scale) * 1e-6)
    sol = solve_ivp(rhs, (t0, t_end), x0, method=method, t_eval=t_eval, rtol=rtol, atol=atol)
    if not sol.success:
        raise DivergenceError(f"solve_ivp failed: {sol.message}")
    return sol.y.T @ rs.C.T, sol


def bench(modes, track, params, output, window_s: float = 0.01) -> Path:
    """Production vs solve_ivp over the same window (in the limit cycle); write bench JSON."""
    model, p, inputs = build(modes, track, params)
    fs = p["simulation.store_rate_hz"]
    dt, every = choose_step(top_frequency(model), fs, p["simulation.points_per_period"])
    dg = diagonalise(model)
    simulate(model, 2 * dt * every, dt, every, impulse=1e-9, dg=dg)  # compile / warm up
    t_end = p["simulation.t_end_s"]
    full = simulate(model, t_end, dt, every, impulse=p["simulation.impulse_lat_Ns"], dg=dg)
    t0 = t_end / 2
    pre = simulate(model, t0, dt, every, impulse=p["simulation.impulse_lat_Ns"], dg=dg)
    z0 = pre.z_end.copy()
    nx = real_system(model).A.shape[0]
    x0 = z_to_x(dg, z0, nx)
    w = time.perf_counter()
    prod = simulate(model, t0 + window_s, dt, every, z0=z0.copy(), dg=dg, t0=t0)
    wall_prod = time.perf_counter() - w
    t_eval = prod.t
    w = time.perf_counter()
    Yref, sol = simulate_reference(model, x0, t0, t0 + window_s, t_eval)
    wall_ref = time.perf_counter() - w
    a, b = prod.Y[:, 2], Yref[:, 2]
    rel_l2 = float(np.linalg.norm(a - b) / np.linalg.norm(b))
    rms_rel = float(abs(np.std(a) - np.std(b)) / np.std(b))
    res = {
        "sim_s_per_wall_s": (t_end) / full.wall_s,
        "production_wall_s_full_run": full.wall_s,
        "t_end_s": t_end,
        "speedup_vs_solve_ivp": wall_ref / wall_prod,
        "window_s": window_s,
        "window_from_s": t0,
        "production_wall_s_window": wall_prod,
        "solve_ivp_wall_s_window": wall_ref,
        "solve_ivp_method": "DOP853",
        "solve_ivp_rtol": 1e-9,
        "solve_ivp_nfev": int(sol.nfev),
        "dt_s": dt,
        "n_states": int(nx),
        "n_modes": model.wheel.n,
        "v_lat_wheel_rel_l2_difference": rel_l2,
        "v_lat_wheel_rms_rel_difference": rms_rel,
        "agree_within_1_percent": bool(rel_l2 < 0.01),
    }
    return write_json(output, res, provenance(inputs, {"window_s": window_s}))


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Options of ``python -m pipeline squeal bench``."""
    add_model_arguments(p)
    p.add_argument("--window-s", type=float, default=0.01, help="compared window (s)")
    p.add_argument("--out", required=True, help="the bench JSON file to write")


def main(a: argparse.Namespace) -> None:
    """Time the integrators and write the comparison."""
    bench(a.modes, a.track, a.params, a.out, a.window_s)
