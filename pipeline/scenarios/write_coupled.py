"""Action ``python -m pipeline scenarios coupled``: the wheel + circuits state space of a scenario.

Card
----
Reads the modes (``results/modal/modes.npz``), the piezo coupling
(``results/piezo/coupling.npz``), a resolved scenario
(``results/scenarios/<name>.json``), optionally the free bare wheel's modes (the
patches' frequency shift) and ``params/curving.toml`` (``simulation.f_max_hz``:
the squeal stage's mode cut-off); writes ``--out``
(``results/coupled/<name>/wheel_ss.npz``: A, B, C_disp, C_vel, A_qdd, B_qdd,
f_hz, n_modes, retained, R_ohm, L_H, coupling_index; the keys the squeal stage's
``--wheel-ss`` reads) and ``summary.json`` beside it: per mode the paper's method
damps, the least damping of its coupled eigenvalues against the paper's added
damping (``pipeline.scenarios.coupled``).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from pipeline.core.io import provenance, read_json, read_npz, write_json, write_npz
from pipeline.core.params import flatten, read_toml
from pipeline.scenarios.coupled import (
    align_twins,
    least_damping,
    match_modes,
    retained,
    wheel_model,
)
from pipeline.scenarios.resolve import zeta_added_from

#: mode cut-off (Hz) when no curving parameters are given
F_MAX_HZ = 1e4


def _circuits_from_json(res: dict) -> tuple[np.ndarray, np.ndarray]:
    R = np.array([np.inf if v == "inf" else float(v) for v in res["R_ohm"]])
    return R, np.asarray(res["L_H"], float)


def write(modes_npz, coupling_npz, resolved_json, output, f_max_hz: float = F_MAX_HZ,
          extra_inputs=(), freq: str = "piezo", free_wheel_npz=None) -> Path:
    """Write the coupled wheel state space for one resolved scenario.

    ``output`` (``results/coupled/<s>/wheel_ss.npz``) holds the keys the squeal
    stage's ``--wheel-ss`` reads (A, B, C_disp, C_vel, A_qdd, B_qdd, f_hz,
    n_modes); ``summary.json`` beside it the eigenvalue damping of each mode
    the paper's method damps, coupled vs added.
    """
    modes, _ = read_npz(modes_npz)
    res = read_json(resolved_json)
    inputs = [modes_npz, resolved_json, *extra_inputs]
    coupling = None
    if res.get("patches"):
        coupling, _ = read_npz(coupling_npz)
        inputs.append(coupling_npz)
    R, L = _circuits_from_json(res)
    keep = retained(modes, f_max_hz)
    free = None
    if free_wheel_npz is not None and coupling is not None:
        free, _ = read_npz(free_wheel_npz)
        inputs.append(free_wheel_npz)
    b, f = wheel_model(modes, coupling, R, L, keep, freq, free)
    arrays = {"A": b.A, "B": b.B, "C_disp": b.C_disp, "C_vel": b.C_vel, "A_qdd": b.A_qdd,
              "B_qdd": b.B_qdd, "f_hz": f, "n_modes": np.array(b.n_modes), "retained": keep,
              "R_ohm": R, "L_H": L}
    if coupling is not None:
        arrays["coupling_index"] = match_modes(align_twins(coupling), modes)
    prov = provenance(inputs, {"scenario": res["scenario"], "f_max_hz": f_max_hz, "freq": freq})
    # eigenvalue damping of the axial modes that the paper's method damps
    summ: dict[str, float] = {}
    for (m, n), z_add in zeta_added_from(res).items():
        hit = np.flatnonzero((modes["m_nd"] == m) & (modes["n_nc"] == n)
                             & (modes["family"].astype(str) == "axial") & keep)
        if hit.size:
            i = int(hit[0])
            summ[f"zeta_least_coupled_{m}_{n}"] = least_damping(b, f, i)
            summ[f"zeta_paper_method_{m}_{n}"] = float(modes["zeta"][i]) + z_add
            summ[f"f_coupled_model_hz_{m}_{n}"] = float(f[i])
            summ[f"f_bare_hz_{m}_{n}"] = float(modes["f_hz"][i])
    out = write_npz(output, arrays, prov)
    write_json(Path(output).with_name("summary.json"), summ, prov)
    return out


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Options of ``python -m pipeline scenarios coupled``."""
    p.add_argument("--modes", required=True, help="results/modal/modes.npz")
    p.add_argument("--coupling", required=True, help="results/piezo/coupling.npz")
    p.add_argument("--resolved", required=True,
                   help="results/scenarios/<name>.json (python -m pipeline scenarios resolve)")
    p.add_argument("--params", default=None,
                   help="params/curving.toml: simulation.f_max_hz (squeal mode cut-off)")
    p.add_argument("--freq", choices=("piezo", "bare"), default="piezo",
                   help="wheel frequencies: piezo short circuit (default) or modes.npz")
    p.add_argument("--free-wheel", default=None,
                   help="results/modal/modes_free_wheel.npz: the patches' frequency shift")
    p.add_argument("--out", required=True,
                   help="the state space to write (NPZ file; summary.json goes beside it)")


def main(args: argparse.Namespace) -> None:
    """Write the coupled state space of one resolved scenario."""
    f_max, extra = F_MAX_HZ, []
    if args.params is not None:
        f_max = float(flatten(read_toml(args.params))["simulation.f_max_hz"])
        extra = [args.params]
    write(args.modes, args.coupling, args.resolved, args.out, f_max, extra, args.freq,
          args.free_wheel)
