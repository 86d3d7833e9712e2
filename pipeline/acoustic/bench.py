"""Action ``acoustic bench``: wall times of the maps and of the 1 m spectrum.

Times the Fig 15 maps (both planes, both times, the [maps] grid) and the
spectrum at the 1 m point for one response, after a warm-up that compiles the
numba kernels (cached on disk; compilation is not part of the measurement).
Inputs: results/modal/modes.npz, a response.npz, params/acoustic.toml.
Output: ``--out`` JSON with the wall times, the problem size, the load and memory.
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

import numba
import psutil

from pipeline.acoustic.field import level_maps, map_axes, point_1m, spectrum_at, wheel_setup
from pipeline.acoustic.settings import PARAMS, load_params, modes_and_signals
from pipeline.core.io import provenance, write_json
from pipeline.core.materials import air


def bench(modes_path, response_path, output, params_path: str | Path = PARAMS) -> dict:
    """Time the maps (both planes, both times) and the 1 m spectrum; write ``output``."""
    p = load_params(params_path)
    air_ = air()
    modes, sig, _ = modes_and_signals(modes_path, response_path)
    U, rad = wheel_setup(p, modes, sig.fs, air_.c)
    n = p["maps.n_grid"]
    x1, x3 = map_axes(p, n)
    level_maps(rad, air_, sig, x1[:3], x3[:2], p, U)  # warm-up: numba compilation
    spectrum_at(rad, air_.rho, air_.c, air_.p_ref, sig, point_1m(rad, p), p, U)
    t0 = time.perf_counter()
    level_maps(rad, air_, sig, x1, x3, p, U)
    wall_map = time.perf_counter() - t0
    t0 = time.perf_counter()
    spectrum_at(rad, air_.rho, air_.c, air_.p_ref, sig, point_1m(rad, p), p, U)
    wall_spec = time.perf_counter() - t0
    res = {
        "load_avg_1min_at_end": os.getloadavg()[0],
        "map_wall_s": wall_map,
        "spectrum_wall_s": wall_spec,
        "map_points": 4 * n * n,
        "n_panels": rad.n_panels,
        "n_modes": rad.n_modes,
        "fs_hz": sig.fs,
        "upsample": U,
        "peak_rss_gb": psutil.Process().memory_info().rss / 1e9,
        "threads": int(numba.get_num_threads()),
    }
    write_json(output, res, provenance([modes_path, response_path, params_path], p))
    return res


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Options of ``python -m pipeline acoustic bench``."""
    p.add_argument("--modes", required=True, help="results/modal/modes.npz")
    p.add_argument("--response", required=True, help="results/squeal/<s>/response.npz")
    p.add_argument("--out", required=True, help="the JSON file of timings to write")
    p.add_argument("--params", default=str(PARAMS), help="params/acoustic.toml")


def main(args: argparse.Namespace) -> None:
    """Run the benchmark."""
    print(bench(args.modes, args.response, args.out, args.params))
