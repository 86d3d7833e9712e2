"""Fig 19: R and multimode RL shunts, spectra of the wheel's lateral velocity (paper §4.2).

Draws pipeline.report.velocity_spectrum for the scenarios of Fig 18. Inputs:
squeal/<s>/contact.npz under ``--results``, results/modal/summary.json.
Output: the PNG ``--out``.
"""

from __future__ import annotations

import argparse

from pipeline.report import scenario_figure, velocity_spectrum
from pipeline.report.scenario_data import FIG18_19

add_arguments = scenario_figure.add_arguments


def main(args: argparse.Namespace) -> None:
    """Draw Fig 19."""
    velocity_spectrum.draw(args, "19", FIG18_19, "R and multimode RL shunts")
