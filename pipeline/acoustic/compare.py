"""Action ``acoustic compare``: SPL reduction maps of two responses (paper Fig 20, §4.2).

The level at each point of the near and far planes (params/acoustic.toml
[maps] distances, [compare] grid) is the RMS pressure over the [compare] window
(the limit cycle), eq 12, for the response without shunts and the one with
shunts, both from the same FIR kernels (pipeline.acoustic.field.rms_map); the
reduction is the first minus the second (dB; < 0 where the shunted wheel is
louder). The field is even in X1: on a symmetric grid only X1 ≥ 0 is computed.

Inputs: results/modal/modes.npz, two results/squeal/<s>/response.npz,
params/acoustic.toml. Output: ``--out`` .npz with x1_m, x3_m, distance_m,
L_base_db (2, n, n), reduction_db (2, n, n) and the window t_window_s; the figure
is the action ``fig20``.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from pipeline.acoustic.field import map_axes, mirror_half, rms_map, wheel_setup
from pipeline.acoustic.settings import (
    PARAMS,
    WINDOWS,
    check_windows,
    load_params,
    modes_and_signals,
)
from pipeline.core.errors import ResultError
from pipeline.core.io import provenance, write_npz
from pipeline.core.materials import MATERIALS, air


def reduction_maps(rad, air_, s_base, s_other, p: dict, U: int) -> tuple:
    """Levels of the base response and the reductions (dB), each (2, n, n): near, far plane."""
    n = p["compare.n_grid"]
    x1, x3 = map_axes(p, n)
    half = mirror_half(x1)
    cols = half if half is not None else np.arange(n)
    dists = (p["maps.near_distance_m"], p["maps.far_distance_m"])
    dL = np.zeros((2, n, n))
    Lb = np.zeros((2, n, n))
    for ip, d in enumerate(dists):
        X1, X3 = np.meshgrid(x1[cols], x3, indexing="ij")
        pts = np.stack([X1.ravel(), np.full(X1.size, rad.y_front + d), X3.ravel()], axis=1)
        ms = rms_map(rad, air_.rho, air_.c, [s_base, s_other], pts,
                     p["compare.t_start_s"], p["compare.t_end_s"], U)
        Lk = 10 * np.log10(np.maximum(ms, 1e-30) / air_.p_ref**2).reshape(2, cols.size, n)
        for arr, val in ((Lb[ip], Lk[0]), (dL[ip], Lk[0] - Lk[1])):
            arr[cols] = val
            if half is not None:
                arr[n - 1 - cols] = val
    return x1, x3, np.array(dists), Lb, dL


def compare(
    modes_path,
    base_path,
    other_path,
    output: str | Path,
    params_path: str | Path = PARAMS,
    materials: str | Path | None = None,
) -> dict:
    """Write the reduction maps (without shunts minus with) to ``output``; return the extremes."""
    p = load_params(params_path)
    air_ = air(materials or MATERIALS)
    modes, s_base, _ = modes_and_signals(modes_path, base_path)
    _, s_other, upstream = modes_and_signals(modes_path, other_path)
    for sig in (s_base, s_other):
        check_windows(p, sig, str(params_path), WINDOWS[3:])
    if abs(s_base.fs - s_other.fs) > 1e-6 * s_base.fs:
        raise ResultError(f"{base_path} and {other_path} have different sampling rates")
    U, rad = wheel_setup(p, modes, s_base.fs, air_.c)
    x1, x3, dists, Lb, dL = reduction_maps(rad, air_, s_base, s_other, p, U)
    prov = provenance([modes_path, base_path, other_path, params_path], {**p, **upstream})
    write_npz(
        output,
        {
            "x1_m": x1,
            "x3_m": x3,
            "distance_m": dists,
            "L_base_db": Lb,
            "reduction_db": dL,
            "t_window_s": np.array([p["compare.t_start_s"], p["compare.t_end_s"]]),
        },
        prov,
    )
    return {
        "reduction_max_db_near": float(dL[0].max()),
        "reduction_max_db_far": float(dL[1].max()),
        "reduction_min_db_near": float(dL[0].min()),
        "reduction_min_db_far": float(dL[1].min()),
    }


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Options of ``python -m pipeline acoustic compare``."""
    p.add_argument("--modes", required=True, help="results/modal/modes.npz")
    p.add_argument("--base", required=True, help="response.npz without shunts")
    p.add_argument("--other", required=True, help="response.npz with shunts")
    p.add_argument("--out", required=True, help="the .npz file of the reduction maps to write")
    p.add_argument("--params", default=str(PARAMS), help="params/acoustic.toml")


def main(args: argparse.Namespace) -> None:
    """Compute and write the reduction maps."""
    print(compare(args.modes, args.base, args.other, args.out, args.params))
