"""Fig 16: RL shunts tuned to one mode, SPL at 1 m and wheel lateral velocity (paper §4.2).

Draws pipeline.report.spl_velocity for the baseline and the RL shunts tuned to
(2,0) and to (3,0). Inputs: squeal/<s>/contact.npz, acoustic/<s>/spectrum_1m.npz
under ``--results``, results/modal/summary.json. Output: the PNG ``--out``.
"""

from __future__ import annotations

import argparse

from pipeline.report import scenario_figure, spl_velocity
from pipeline.report.scenario_data import FIG16_17

add_arguments = scenario_figure.add_arguments


def main(args: argparse.Namespace) -> None:
    """Draw Fig 16."""
    spl_velocity.draw(args, "16", FIG16_17, "RL shunts tuned to one mode")
