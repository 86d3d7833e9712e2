"""Paper Figs 17 and 19: spectrum of the wheel's lateral velocity, baseline against the shunts.

One drawing for both figures (the scenarios differ, as in Figs 16 and 18):
amplitude spectrum over the last ``WINDOW_S`` of each record, Hann window,
amplitude-corrected (pipeline.report.scenario_data.velocity_spectrum).
Reads squeal/<s>/contact.npz of each scenario; output: one PNG.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from pipeline.core import figures
from pipeline.report import scenario_figure
from pipeline.report.scenario_data import LABELS, WINDOW_S, velocity_spectrum


def figure(path: str | Path, number: str, names, responses: dict, f_modes: dict[str, float],
           what: str, length_s: float = WINDOW_S) -> Path:
    """Draw Fig ``number`` for the scenarios ``names``."""
    fig, ax = figures.new(1, 1, width="double", height_mm=85.0)
    res_hz = None
    for s in names:
        if s in responses:
            f, A = velocity_spectrum(responses[s], length_s)
            res_hz = f[1]
            ax.semilogy(f, np.maximum(A, 1e-12), lw=0.7, label=LABELS.get(s, s))
    scenario_figure.mark_modes(ax, f_modes)
    ax.set(xlim=(0, scenario_figure.F_MAX_HZ), xlabel="frequency (Hz)",
           ylabel="amplitude of wheel lateral velocity (m/s)")
    ax.grid(True, which="both", alpha=0.3)
    if ax.lines:
        figures.legend_outside(ax)
    note = f"; Hann window, last {length_s} s, Δf = {res_hz:.2f} Hz" if res_hz else ""
    figures.title(fig, number, f"{what}: spectrum of the wheel's lateral velocity{note}")
    return figures.save(fig, path)


def draw(args: argparse.Namespace, number: str, names, what: str) -> Path:
    """Read the inputs named by ``args`` and draw the figure."""
    data, f_modes = scenario_figure.inputs(args, names, ("responses",))
    return figure(args.out, number, names, data["responses"], f_modes, what)
