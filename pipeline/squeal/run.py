r"""Action ``run``: one squeal transient (a scenario or the baseline) and its results.

Card
----
Builds the model (pipeline.squeal.inputs), integrates the transient
(pipeline.squeal.integrator), analyses it (pipeline.squeal.linear,
pipeline.squeal.analysis) and writes, only once everything is computed:

* ``<out>/response.npz`` per contracts.py: ``t_s``, ``q``, ``qdot``, ``qddot``
  (k, n_file) in the modal file's order, zero columns for modes not retained,
  ``retained`` mask (what the acoustic stage radiates); stored at ``store_rate_hz``;
* ``<out>/contact.npz`` per contracts.py: ``t_s``; ``v_wheel``, ``v_rail`` [2, 3]
  (m/s); ``F`` = [F2, F3] total contact forces (N): the contact point's record,
  a file of its own so that the figures and comparisons that draw it do not read
  (and checksum) the modal histories, 40 times larger;
* ``<out>/summary.json`` (flat, SI);
* ``<out>/linear.json``: the eigenvalues, the transient's growth rates, and what
  the figures need beside the response (the retained modes' labels and
  frequencies, the store rate, the case label);
* for ``.../squeal/baseline`` also the stage summary ``.../squeal/summary.json``.

A shunt scenario is run by the paper's method (``--added-damping``: bare modes +
added modal damping) or with its circuits as states (``--wheel-ss``). Figs 13
and 14a are separate actions (``fig13``, ``fig14a``) that read these files.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from pipeline.core.io import provenance, write_json, write_npz, write_summary
from pipeline.core.progress import Progress
from pipeline.squeal.analysis import analyse, summary_values
from pipeline.squeal.inputs import add_model_arguments, build, operating_point, read_added_damping
from pipeline.squeal.integrator import Response, modal_histories, run_transient
from pipeline.squeal.linear import stability
from pipeline.squeal.model import Model, relaxation_time


def run_scenario(
    modes,
    track,
    params,
    output,
    added_damping=None,
    case=None,
    f_max_hz=None,
    dt_s=None,
    t_end_s=None,
    wheel_ss=None,
    f_min_hz=None,
    relaxation_length_a=0.0,
    case_path=None,
) -> Path:
    """Run one scenario; write response.npz, contact.npz, summary.json, linear.json.

    ``relaxation_length_a`` > 0 (opt-in) relaxes the lateral creep force with
    L = relaxation_length_a · a (pipeline.squeal.model); 0 is the paper's model.
    ``case_path``: an operating case file (pipeline.squeal.inputs.load_params).
    """
    out = Path(output)
    added = None if added_damping is None else read_added_damping(added_damping, case)
    model, p, inputs = build(modes, track, params, added, f_max_hz, wheel_ss, f_min_hz, case_path)
    if added_damping is not None:
        inputs.append(Path(added_damping))
    tau = relaxation_time(model, relaxation_length_a or 0.0)
    with Progress(f"squeal transient {out.name}, {t_end_s or p['simulation.t_end_s']:g} s"):
        resp, dg, dt, every, fs = run_transient(model, p, dt_s, t_end_s, tau_s=tau)
    stab = stability(model, tau)
    q, qd, qdd = modal_histories(model, dg, resp)
    ana = analyse(model, resp, q, stab, fs, dg)
    settings = {
        "scenario": out.name,
        "dt_s": dt,
        "store_rate_hz": fs,
        "f_max_hz": f_max_hz or p["simulation.f_max_hz"],
        "f_min_hz": p["simulation.f_min_hz"] if f_min_hz is None else f_min_hz,
        "added_damping": added or {},
        "t_end_s": float(resp.t[-1]),
        "vertical_law": model.vertical_law,
        "operating_point": operating_point(p).as_dict(),
    }
    if tau > 0:  # opt-in keys only: the paper-model outputs stay as they were
        settings["creep_relaxation_length_over_a"] = float(relaxation_length_a)
    prov = provenance(inputs, settings)
    summ = summary_values(model, p, ana, stab, resp, dt)
    if tau > 0:
        summ["creep_relaxation_length_m"] = relaxation_length_a * model.contact.hertz.a
        summ["creep_relaxation_time_s"] = tau
    # everything is computed before anything is written
    label = p["case.name"].replace("_", " ") if "case.name" in p else "inputs as printed"
    write_json(out / "linear.json", _linear_record(model, stab, ana, fs, label), prov)
    write_json(out / "summary.json", summ, prov)
    if out.parent.name == "squeal" and out.name == "baseline":
        write_summary("squeal", summ, prov, results=out.parent.parent)
    response, contact = _arrays(model, resp, q, qd, qdd)
    write_npz(out / "contact.npz", contact, prov)
    return write_npz(out / "response.npz", response, prov)


def _linear_record(model: Model, stab: list[dict], ana: dict, fs: float, label: str) -> dict:
    """``linear.json``: the eigenvalues, the transient's rates, the figures' side data."""
    eig = [{k: v for k, v in e.items() if not k.startswith("_")} for e in stab[:60]]
    return {
        "eigenvalues": eig,
        "transient": ana["unstable"],
        "store_rate_hz": fs,
        "case_label": label,
        "wheel_modes": {"labels": list(model.wheel.labels),
                        "f_hz": [float(f) for f in model.wheel.f_hz]},
    }


def _arrays(model: Model, resp: Response, q, qd, qdd) -> tuple[dict, dict]:
    """Arrays of ``response.npz`` and of ``contact.npz`` (contracts.py)."""
    retained = np.zeros(model.wheel.n_file, bool)
    retained[model.wheel.index] = True
    response = {"t_s": resp.t, "q": q, "qdot": qd, "qddot": qdd, "retained": retained}
    contact = {"t_s": resp.t, "v_wheel": resp.Y[:, 2:4], "v_rail": resp.Y[:, 4:6],
               "F": resp.F(model)}
    return response, contact


def add_arguments(s: argparse.ArgumentParser) -> None:
    """Options of ``python -m pipeline squeal run``."""
    add_model_arguments(s)
    s.add_argument("--out", required=True,
                   help="the scenario's results folder (results/squeal/<scenario>/)")
    s.add_argument("--operating-point", default=None,
                   help="operating case file whose [operating_point] keys replace the curving "
                   "file's (e.g. params/paper_case.toml)")
    s.add_argument("--added-damping", default=None,
                   help="added modal damping: a resolved scenario (results/scenarios/<name>.json), "
                   "the piezo summary with --case, or a TOML file of zeta_added_<m>_<n> or "
                   "<m>_<n> keys")
    s.add_argument("--case", type=int, default=None,
                   help="pick zeta_added_case<k>_<m>_<n> keys from --added-damping")
    s.add_argument("--wheel-ss", default=None,
                   help="coupled wheel+shunt state space (results/coupled/<s>/wheel_ss.npz)")
    s.add_argument("--f-max-hz", type=float, default=None, help="override f_max_hz")
    s.add_argument("--f-min-hz", type=float, default=None, help="drop wheel modes below (Hz)")
    s.add_argument("--dt-s", type=float, default=None, help="time step (s); default from f_max")
    s.add_argument("--t-end-s", type=float, default=None, help="end of the transient (s)")
    s.add_argument("--relaxation-length-a", type=float, default=0.0,
                   help="opt-in creep relaxation of the lateral force, L in units of the Hertz "
                   "semi-axis a (tau = L/V); default 0: the paper's instantaneous law")


def main(a: argparse.Namespace) -> None:
    """Run one transient and write its results."""
    run_scenario(a.modes, a.track, a.params, a.out, a.added_damping, a.case, a.f_max_hz,
                 a.dt_s, a.t_end_s, a.wheel_ss, a.f_min_hz, a.relaxation_length_a,
                 a.operating_point)
