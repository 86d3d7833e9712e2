"""What the scenario figures (Figs 16-19, 21) share: their options and their inputs.

Each figure action reads, under one operating case's results root, the squeal
responses and 1 m spectra it draws (pipeline.report.scenario_data.collect) and
the frequencies of (2,0) and (3,0) from results/modal/summary.json, which are
marked on every frequency axis. Nothing is recomputed beyond the spectra drawn.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from pipeline.report.scenario_data import collect, mode_frequencies

F_MAX_HZ = 3000.0  # frequency axis of the velocity spectra


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Options shared by the scenario figures."""
    p.add_argument("--results", required=True, help="results root of the operating case")
    p.add_argument("--modal-summary", required=True, help="results/modal/summary.json")
    p.add_argument("--out", required=True, help="the PNG to write")


def inputs(args: argparse.Namespace, scenarios, stores) -> tuple[dict, dict[str, float]]:
    """Return the inputs of ``scenarios`` (only ``stores``) and the mode frequencies."""
    data, _ = collect(Path(args.results), scenarios, stores=stores)
    return data, mode_frequencies(args.modal_summary)


def mark_modes(ax, f_modes: dict[str, float], **kw) -> None:
    """Dotted vertical lines at the frequencies of (2,0) and (3,0)."""
    for f in f_modes.values():
        ax.axvline(f, color="0.6", lw=0.8, ls=":", **kw)
