"""Fig 17: RL shunts tuned to one mode, spectra of the wheel's lateral velocity (paper §4.2).

Draws pipeline.report.velocity_spectrum for the scenarios of Fig 16. Inputs:
squeal/<s>/contact.npz under ``--results``, results/modal/summary.json.
Output: the PNG ``--out``.
"""

from __future__ import annotations

import argparse

from pipeline.report import scenario_figure, velocity_spectrum
from pipeline.report.scenario_data import FIG16_17

add_arguments = scenario_figure.add_arguments


def main(args: argparse.Namespace) -> None:
    """Draw Fig 17."""
    velocity_spectrum.draw(args, "17", FIG16_17, "RL shunts tuned to one mode")
