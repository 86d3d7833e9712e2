"""Action ``python -m pipeline track run``: compute the track stage and write its results.

Card
----
Runs ``pipeline.track.solve.compute`` (section, receptances of the infinite
periodic track, length study, passive state-space fits) and writes
``statespace.npz``, ``receptance.npz``, ``section.npz`` and ``summary.json`` into
the ``--out`` folder (``pipeline.track.outputs``). Draws no figure (Figs 1 and 11
are the actions ``fig01`` and ``fig11``). Nothing is written on bad input: the
parameters and the profile are validated before any computation.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from geometry import rail
from pipeline.track.outputs import write
from pipeline.track.schema import TRACK
from pipeline.track.solve import compute

#: summary keys echoed on the terminal
HEADLINE = ("rail_area_m2", "f_pinned_pinned_vertical_hz", "f_pinned_pinned_lateral_hz",
            "fit_max_err_db", "track_total_wall_s")


def add_common(p: argparse.ArgumentParser) -> None:
    """Add the input options shared by ``run`` and ``bench``."""
    p.add_argument("--track", type=Path, default=TRACK,
                   help="track parameters (TOML; default params/track.toml)")
    p.add_argument("--profile", type=Path, default=rail.PROFILE,
                   help="rail profile (TOML; default geometry/rail_uic60.toml)")


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Options of ``python -m pipeline track run``."""
    add_common(p)
    p.add_argument("--out", type=Path, required=True,
                   help="output folder (statespace.npz, receptance.npz, section.npz, summary.json)")


def main(args: argparse.Namespace) -> None:
    """Compute and write the track results."""
    r = compute(args.track, args.profile)
    summ = write(r, args.track, args.profile, args.out)
    print(json.dumps({k: summ[k] for k in HEADLINE}, indent=1))
