"""Action ``piezo bench``: wall time and peak memory of the short + open solves.

Runs the stage (pipeline.piezo.run) at the given mesh with no full-FE check,
its results into ``--work`` (a folder, kept apart from results/piezo/), and writes
the bench record (solve wall time, peak RSS of the process tree, problem size)
to ``--out``.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from pipeline.piezo.run import add_solve_arguments, check_solve_arguments, stage


def add_arguments(ap: argparse.ArgumentParser) -> None:
    """Options of ``python -m pipeline piezo bench``."""
    add_solve_arguments(ap)
    ap.add_argument("--work", required=True,
                    help="folder for the run's own results (<work>/piezo/coupling.npz, ...)")
    ap.add_argument("--out", required=True, help="the file results/bench/piezo.json")


def main(args: argparse.Namespace) -> None:
    """Time the piezo solves."""
    check_solve_arguments(args)
    stage(args.wheel, args.piezo, Path(args.work) / "piezo" / "coupling.npz",
          h_scale=args.h_scale, n_modes=args.modes, d31_source=args.d31, full_fe_points=0,
          bench=args.out, mesh_toml=args.mesh, cyclic=not args.full_ring,
          modes_per_harmonic=args.modes_per_harmonic, workers=args.workers)
