"""Action ``python -m pipeline track bench``: wall times of the track stage, and a side-by-side.

Card
----
Runs the whole track computation (``pipeline.track.solve.compute``) and writes
its wall and CPU times (section, responses, fit), the model sizes and the peak
memory to the ``--out`` JSON file, with one side-by-side: the finite banded model
with absorbing ends (``pipeline.track.finite``) against the periodic solver, on
the lateral model, seconds per frequency and their ratio (same parameters, one
run, same machine load). Writes no track result.
"""

from __future__ import annotations

import argparse
import resource
import time
from pathlib import Path

import numpy as np

from pipeline.core import io
from pipeline.core.parallel import openblas_threads
from pipeline.track.finite import lateral_model, responses
from pipeline.track.outputs import provenance
from pipeline.track.rail_model import lateral_contact_vector
from pipeline.track.run import add_common
from pipeline.track.solve import compute


def bench_finite(r: dict, n_freq: int = 20) -> dict:
    """Finite lateral model with absorbing ends vs the periodic solver, s per frequency."""
    p, lat = r["p"], r["lat"]
    om = 2 * np.pi * np.geomspace(p["frequency.f_min_hz"], p["frequency.f_max_hz"], n_freq)
    with openblas_threads(1):
        t0 = time.perf_counter()
        chain = lateral_model(lat, p)
        responses(chain, p, om, lateral_contact_vector(lat), ("lat", "rot"), "bench finite")
        t_fin = (time.perf_counter() - t0) / n_freq
    t_per = r["timings"]["response_lateral_wall_s"] / len(r["f"])
    return {"finite_lateral_dofs": int(chain.K.shape[1]),
            "finite_lateral_s_per_frequency": t_fin,
            "periodic_lateral_s_per_frequency": t_per,
            "finite_over_periodic_time_ratio": t_fin / t_per}


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Options of ``python -m pipeline track bench``."""
    add_common(p)
    p.add_argument("--out", type=Path, required=True, help="the bench file to write (JSON)")


def main(args: argparse.Namespace) -> None:
    """Time the track computation and write the bench file."""
    r = compute(args.track, args.profile)
    b = dict(r["timings"])
    b["frequencies"] = int(len(r["f"]))
    b["dofs_vertical"] = int(r["dofs"]["vert"])
    b["dofs_lateral"] = int(r["dofs"]["lat"])
    b["peak_rss_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    b.update(bench_finite(r))
    io.write_json(args.out, b, provenance(r, args.track, args.profile))
