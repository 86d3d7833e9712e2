"""Fig 18: the R shunt and the multimode RL shunts, SPL at 1 m and wheel lateral velocity.

Draws pipeline.report.spl_velocity for the baseline, the R shunt at (2,0) and the
multimode RL shunts (paper §4.2). Inputs: squeal/<s>/contact.npz,
acoustic/<s>/spectrum_1m.npz under ``--results``, results/modal/summary.json.
Output: the PNG ``--out``.
"""

from __future__ import annotations

import argparse

from pipeline.report import scenario_figure, spl_velocity
from pipeline.report.scenario_data import FIG18_19

add_arguments = scenario_figure.add_arguments


def main(args: argparse.Namespace) -> None:
    """Draw Fig 18."""
    spl_velocity.draw(args, "18", FIG18_19, "R and multimode RL shunts")
