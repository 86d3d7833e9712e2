r"""Action ``sensitivity``: why the baseline squeals where it does, variant by variant.

Card
----
The friction law at Table 1's state is a negative damper c = N μ2'(γ2)/V acting
on the *relative* lateral velocity, so the rail under a wheel held still obeys
1 + c Y_rail(ω) = 0 and is unstable where |c| Re Y_rail > 1
(pipeline.squeal.linear). Whether the limit cycle is then wheel-led or rail-led
depends on model choices the paper leaves open; each variant below changes one
of them and runs a short transient and the linear roots:

* the lowest wheel modes in or out (f_min = 0, 150, 240 Hz): below 150 Hz the
  free wheelset's (1,0) and axle-bending modes are not those of a wheelset in
  a bogie, so the production f_min rests on the validity of the free-free
  modal model (params/curving.toml), not on these outcomes;
* the rail's loss factor (track state spaces computed with rail.loss_factor =
  0.01, 0.02 by the track stage; with a lossy rail the 40-pole vertical fit is
  not passive, so those use 36 vertical poles, mk/squeal.mk);
* the sign of γ2 (applied exactly as reversing φ3 of every wheel mode:
  mirroring direction 2 flips φ2, F2 and the rail's lateral B, C together, only
  the sign of φ2 φ3 relative to μ2(γ2) is left);
* the nonlinear Hertz law instead of eq 10's linear spring; φ3 = 0 (no
  vertical-lateral coupling); a rigid rail;
* the opt-in creep relaxation of the lateral force (pipeline.squeal.model),
  L = 0.25a-4a, with 5 times longer transients (the relaxed roots grow slower).

Also written: the unstable roots with a relaxed force for L = 0-4a (track and
rigid rail), the rail's lateral point mobility on a log grid and the bands
where |c| Re Y_rail > 1. Output: one JSON file (``--out``); Fig 14c draws it
(pipeline.squeal.fig14c_sensitivity).
"""

from __future__ import annotations

import argparse
from dataclasses import replace
from pathlib import Path

import numpy as np

from pipeline.core.errors import ParameterError, ResultError
from pipeline.core.io import provenance, read_npz, write_json
from pipeline.squeal.analysis import analyse, modal_participation
from pipeline.squeal.inputs import add_model_arguments, build, load_track, load_wheel
from pipeline.squeal.integrator import modal_histories, run_transient
from pipeline.squeal.linear import (
    rail_friction_eigenvalues,
    rail_mobility,
    relaxed_stability,
    stability,
)
from pipeline.squeal.model import Model, Track, relaxation_time
from pipeline.squeal.windows import limit_cycle_mask

#: sensitivity variants: label -> settings (f_min_hz, rail loss-factor track key,
#: flip = sign of γ2 reversed, law = vertical contact law, rigid rail, no_vert = φ3 = 0,
#: relax_L_a = creep relaxation length in units of the Hertz semi-axis a)
SENSITIVITY_VARIANTS = {
    "all_modes": {},
    "fmin150": {"f_min_hz": 150.0},
    "fmin240": {"f_min_hz": 240.0},
    "all_modes_eta0.01": {"eta": "0.01"},
    "all_modes_eta0.02": {"eta": "0.02"},
    "fmin150_eta0.01": {"f_min_hz": 150.0, "eta": "0.01"},
    "fmin150_eta0.02": {"f_min_hz": 150.0, "eta": "0.02"},
    "all_modes_gamma2_flipped": {"flip": True},
    "fmin150_gamma2_flipped": {"f_min_hz": 150.0, "flip": True},
    "all_modes_hertz": {"law": "hertz"},
    "fmin150_hertz": {"f_min_hz": 150.0, "law": "hertz"},
    "all_modes_phi3_zero": {"no_vert": True},
    "fmin150_phi3_zero": {"f_min_hz": 150.0, "no_vert": True},
    "all_modes_rigid_rail": {"rigid": True},
    "fmin150_rigid_rail": {"f_min_hz": 150.0, "rigid": True},
    # creep relaxation of the lateral force, L = relax_L_a · a (module card)
    # (run 5 x longer: the relaxed roots grow 5-100 x slower)
    "fmin150_relax_L0.25a": {"f_min_hz": 150.0, "relax_L_a": 0.25, "t_end_factor": 5},
    "fmin150_relax_L1a": {"f_min_hz": 150.0, "relax_L_a": 1.0, "t_end_factor": 5},
    "fmin150_relax_L2a": {"f_min_hz": 150.0, "relax_L_a": 2.0, "t_end_factor": 5},
    "fmin150_relax_L4a": {"f_min_hz": 150.0, "relax_L_a": 4.0, "t_end_factor": 5},
    "fmin150_rigid_rail_relax_L2a": {
        "f_min_hz": 150.0,
        "rigid": True,
        "relax_L_a": 2.0,
        "t_end_factor": 5,
    },
}


def variant_model(base: Model, modes: dict, f_max_hz: float, tracks: dict, v: dict) -> Model:
    """Return the baseline model with one sensitivity variant applied (see SENSITIVITY_VARIANTS).

    Reversing γ2 is applied exactly as reversing φ3 of every wheel mode (mirroring
    direction 2 flips φ2, F2 and the rail's lateral B, C together; only the sign of
    φ2 φ3 relative to μ2(γ2) is left, module card).
    """
    w = load_wheel(modes, f_max_hz, f_min_hz=v.get("f_min_hz", 0.0))
    if v.get("flip") or v.get("no_vert"):
        w.phi = w.phi.copy()
        w.phi[:, 1] = 0.0 if v.get("no_vert") else -w.phi[:, 1]
    if v.get("rigid"):
        track = Track.rigid()
    else:
        key = v.get("eta", "0")
        if key not in tracks:
            raise ResultError(f"sensitivity: no track state space for rail loss factor {key}")
        track = tracks[key]
    return replace(base, wheel=w, track=track, vertical_law=v.get("law", base.vertical_law))


def sensitivity(
    modes,
    track,
    params,
    output,
    t_end_s: float = 0.5,
    track_variants: dict[str, str] | None = None,
) -> Path:
    """Short transients + linear stability per variant; write JSON.

    ``track_variants`` maps a rail loss factor label (e.g. "0.01") to a track
    state space computed with that ``rail.loss_factor`` (the track stage); variants
    needing a missing one are skipped and listed under ``skipped``.
    """
    base, p, inputs = build(modes, track, params)
    modes_arr, _ = read_npz(modes)
    tracks = {"0": base.track}
    for key, path in (track_variants or {}).items():
        tracks[key] = load_track(read_npz(path)[0])
        inputs.append(path)
    f_max = p["simulation.f_max_hz"]
    c = base.contact.slope_0 * base.N / base.contact.law.V
    rows, skipped = [], []
    for name, v in SENSITIVITY_VARIANTS.items():
        if not v.get("rigid") and v.get("eta", "0") not in tracks:
            skipped.append(name)
            continue
        m = variant_model(base, modes_arr, f_max, tracks, v)
        rows.append(_variant_row(name, v, m, p, t_end_s))
    prod = variant_model(base, modes_arr, f_max, tracks, {"f_min_hz": p["simulation.f_min_hz"]})
    res = {
        "t_end_s": t_end_s,
        "negative_damping_N_s_per_m": c,
        "rail_impedance_threshold_m_per_N_s": 1.0 / abs(c),
        "variants": rows,
        "skipped": skipped,
        "creep_relaxation_f_min_hz": p["simulation.f_min_hz"],
        "creep_relaxation_unstable": _relaxed_roots(base, prod),
        **_mobility(tracks, c),
    }
    return write_json(output, res, provenance(inputs, {"t_end_s": t_end_s}))


def _variant_row(name: str, v: dict, m: Model, p: dict, t_end_s: float) -> dict:
    """One variant: its short transient's limit cycle and its linear roots."""
    fs = p["simulation.store_rate_hz"]
    tau = relaxation_time(m, v.get("relax_L_a", 0.0))
    stab = stability(m, tau)
    t_run = t_end_s * v.get("t_end_factor", 1)
    resp, dg, dt, _, _ = run_transient(m, p, t_end=t_run, tau_s=tau)
    q, qd, _ = modal_histories(m, dg, resp)
    a = analyse(m, resp, q, stab, fs, dg)
    lc = limit_cycle_mask(resp.t)
    part = modal_participation(m, q, qd, lc)
    unst = [e for e in stab if e["sigma_per_s"] > 0]
    return {
        "variant": name,
        **{k: v[k] for k in v},
        "n_modes": m.wheel.n,
        "creep_relaxation_time_s": tau,
        "t_end_s": t_run,
        "squeal_freq_hz": a["squeal_freq_hz"],
        "dominant_mode_energy": part[0][0],
        "dominant_mode_energy_share": part[0][2],
        "second_mode_energy": part[1][0] if len(part) > 1 else "",
        "nearest_mode_to_peak": a["peaks"][0][2] if a["peaks"] else "",
        "v_lat_wheel_rms_m_per_s": a["v_lat_wheel_rms_m_per_s"],
        "v_lat_rail_rms_m_per_s": a["v_lat_rail_rms_m_per_s"],
        "v_vert_wheel_rms_m_per_s": a["v_vert_wheel_rms_m_per_s"],
        "wheel_to_rail_lateral_rms": (
            a["v_lat_wheel_rms_m_per_s"] / a["v_lat_rail_rms_m_per_s"]
            if a["v_lat_rail_rms_m_per_s"] > 0
            else None
        ),
        "limit_cycle_rms_drift": a["lc_rms_drift"],
        "unstable": [[e["mode"], e["f_hz"], e["sigma_per_s"], e["share"]] for e in unst[:12]],
        "unstable_axial_n0_modes": sorted(
            {e["mode"] for e in unst if e["mode"].endswith("_0") and e["share"] > 0.8}
        ),
        "rail_alone_unstable": (
            rail_friction_eigenvalues(m, tau_s=tau) if not v.get("rigid") else []
        ),
        "growth_rates_linear_vs_transient": [
            [e["mode"], e["f_hz"], e["sigma_per_s"], e["sigma_transient_per_s"]]
            for e in a["unstable"][:6]
        ],
    }


def _relaxed_roots(base: Model, prod: Model) -> dict:
    """Unstable roots with the lateral force relaxed, L = 0-4a, on the track and a rigid rail."""
    relax = {}
    a_m = base.contact.hertz.a
    for name, m in (("track", prod), ("rigid_rail", replace(prod, track=Track.rigid()))):
        for L in (0.0, 0.5, 1.0, 2.0, 4.0):
            roots = relaxed_stability(m, L * a_m / base.contact.law.V)
            relax[f"{name}_L{L:g}a"] = [list(r) for r in roots[:8]]
    return relax


def _mobility(tracks: dict, c: float) -> dict:
    """Return the rail's lateral point mobility per loss factor, bands where |c| Re Y > 1."""
    f = np.geomspace(50.0, 6000.0, 400)
    mob = {k: rail_mobility(t, f) for k, t in tracks.items()}
    res = {
        "mobility_f_hz": f.tolist(),
        **{f"rail_re_mobility_eta{k}_m_per_N_s": Y.real.tolist() for k, Y in mob.items()},
        "rail_im_mobility_eta0_m_per_N_s": mob["0"].imag.tolist(),
    }
    for k, Y in mob.items():  # frequency bands (on this grid) where |c| Re Y_rail > 1
        over = np.concatenate([[False], np.abs(c) * Y.real > 1, [False]]).astype(int)
        i0, i1 = np.flatnonzero(np.diff(over) == 1), np.flatnonzero(np.diff(over) == -1) - 1
        res[f"rail_negative_resistance_bands_eta{k}_hz"] = [
            [float(f[a]), float(f[b])] for a, b in zip(i0, i1, strict=True)
        ]
    return res


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Options of ``python -m pipeline squeal sensitivity``."""
    add_model_arguments(p)
    p.add_argument("--t-end-s", type=float, default=0.5,
                   help="length of the short transients (s); relaxed variants run 5 x longer")
    p.add_argument("--track-variant", action="append", default=[], metavar="ETA=PATH",
                   help="track state space computed with rail.loss_factor = ETA (repeatable)")
    p.add_argument("--out", required=True, help="the sensitivity JSON file to write")


def main(a: argparse.Namespace) -> None:
    """Run every variant and write the table."""
    tv = {}
    for item in a.track_variant:
        key, sep, path = item.partition("=")
        if not sep:
            raise ParameterError(f"--track-variant {item!r} must be ETA=PATH")
        tv[key] = path
    sensitivity(a.modes, a.track, a.params, a.out, a.t_end_s, tv)
