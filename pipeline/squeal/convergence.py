"""Action ``convergence``: time-step halving and the number of retained wheel modes.

Card
----
The baseline transient at the production step h, h/2 and h/4: relative change
of the limit-cycle r.m.s. and squeal frequency, and the observed order of the
r.m.s. (Richardson; NaN at round-off level). Then the same transient with the
wheel modes retained up to ``f_low_hz`` only against the full modal file (the
10 kHz file gives the "high" model, its modes below 6 kHz the "low" one).
Writes one JSON file (``--out``).
"""

from __future__ import annotations

import argparse
import math
from dataclasses import replace
from pathlib import Path

from pipeline.core.io import provenance, read_npz, write_json
from pipeline.squeal.analysis import analyse
from pipeline.squeal.inputs import add_model_arguments, build, load_wheel
from pipeline.squeal.integrator import choose_step, modal_histories, run_transient, top_frequency
from pipeline.squeal.linear import stability


def convergence(modes, track, params, output, f_low_hz: float = 6000.0) -> Path:
    """Time-step halving and mode-count study; write JSON."""
    model, p, inputs = build(modes, track, params)
    fs = p["simulation.store_rate_hz"]
    res: dict = {}
    runs = {}
    dt, _ = choose_step(top_frequency(model), fs, p["simulation.points_per_period"])
    for name, h in (("dt", dt), ("dt_half", dt / 2), ("dt_quarter", dt / 4)):
        resp, dg, _, _, _ = run_transient(model, p, dt=h)
        q = modal_histories(model, dg, resp)[0]
        runs[name] = analyse(model, resp, q, stability(model), fs, dg)
        res[f"{name}_s"] = h
        res[f"lc_rms_{name}_m_per_s"] = runs[name]["v_lat_wheel_rms_m_per_s"]
        res[f"squeal_freq_{name}_hz"] = runs[name]["squeal_freq_hz"]
        res[f"wall_s_{name}"] = resp.wall_s
    a, b, c4 = runs["dt"], runs["dt_half"], runs["dt_quarter"]
    key = "v_lat_wheel_rms_m_per_s"
    res["lc_rms_rel_change"] = abs(a[key] - b[key]) / b[key]
    res["squeal_freq_rel_change"] = (
        abs(a["squeal_freq_hz"] - b["squeal_freq_hz"]) / b["squeal_freq_hz"]
    )
    d1, d2 = abs(a[key] - b[key]), abs(b[key] - c4[key])
    # observed order of the limit-cycle amplitude (Richardson); NaN at round-off level
    res["lc_rms_observed_order"] = (
        math.log2(d1 / d2) if d2 > 0 and d1 > 1e-9 * b[key] else float("nan")
    )
    res["dt_converged"] = bool(
        res["lc_rms_rel_change"] < 0.01 and res["squeal_freq_rel_change"] < 1e-3
    )
    modes_arr, _ = read_npz(modes)
    low = replace(model, wheel=load_wheel(modes_arr, f_low_hz, f_min_hz=p["simulation.f_min_hz"]))
    resp, dg, h, _, _ = run_transient(low, p)
    c = analyse(low, resp, modal_histories(low, dg, resp)[0], stability(low), fs, dg)
    st_lo, st_hi = stability(low), stability(model)
    res.update(
        {
            "f_max_low_hz": f_low_hz,
            "f_max_high_hz": float(model.wheel.f_hz.max()),
            "n_modes_low": low.wheel.n,
            "n_modes_high": model.wheel.n,
            "lc_rms_low_m_per_s": c["v_lat_wheel_rms_m_per_s"],
            "squeal_freq_low_hz": c["squeal_freq_hz"],
            "unstable_low": ",".join(sorted({e["mode"] for e in st_lo if e["sigma_per_s"] > 0})),
            "unstable_high": ",".join(sorted({e["mode"] for e in st_hi if e["sigma_per_s"] > 0})),
            "max_growth_low_per_s": max([e["sigma_per_s"] for e in st_lo] + [0.0]),
            "max_growth_high_per_s": max([e["sigma_per_s"] for e in st_hi] + [0.0]),
            "lc_rms_rel_difference_low_vs_high": abs(c[key] - a[key]) / a[key],
            "squeal_freq_rel_difference_low_vs_high": abs(
                c["squeal_freq_hz"] / a["squeal_freq_hz"] - 1
            ),
        }
    )
    return write_json(output, res, provenance(inputs))


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Options of ``python -m pipeline squeal convergence``."""
    add_model_arguments(p)
    p.add_argument("--f-low-hz", type=float, default=6000.0,
                   help="highest wheel mode of the reduced model (Hz)")
    p.add_argument("--out", required=True, help="the convergence JSON file to write")


def main(a: argparse.Namespace) -> None:
    """Run the study and write it."""
    convergence(a.modes, a.track, a.params, a.out, a.f_low_hz)
