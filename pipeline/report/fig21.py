"""Fig 21 (beyond the paper): the paper's added modal damping against the circuits as states.

Per shunted scenario, one column: (top) the spectrum of the wheel's lateral
velocity, (bottom) the third-octave SPL at 1 m; each without shunts, with the
paper's added damping (squeal/<s>/, acoustic/<s>/) and with the fully coupled
circuits (squeal_coupled/<s>/, acoustic_coupled/<s>/). Inputs under
``--results``, results/modal/summary.json. Output: the PNG ``--out``.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from pipeline.core import figures
from pipeline.report import scenario_figure
from pipeline.report.scenario_data import LABELS, WINDOW_S, velocity_spectrum

#: the three variants drawn in each column: label, colour
VARIANTS = (("no shunt", "0.6"), ("added damping (paper)", "C0"), ("coupled circuits", "C3"))


def _column(a, b, s: str, data: dict, f_modes: dict, length_s: float) -> None:
    """Spectra (a) and band levels (b) of scenario s, its three variants."""
    srcs = {"no shunt": (data["responses"].get("baseline"), data["bands"].get("baseline")),
            "added damping (paper)": (data["responses"].get(s), data["bands"].get(s)),
            "coupled circuits": (data["coupled"].get(s), data["bands_c"].get(s))}
    for lab, colour in VARIANTS:
        resp, band = srcs[lab]
        if resp is not None:
            f, A = velocity_spectrum(resp, length_s)
            a.semilogy(f, np.maximum(A, 1e-12), color=colour, lw=0.7, label=lab)
        if band is not None:
            b.semilogx(band[0], band[1], "o-", ms=2.5, color=colour, label=lab)
    for ax in (a, b):
        scenario_figure.mark_modes(ax, f_modes)
        ax.grid(True, which="both", alpha=0.3)
    a.set(xlim=(0, scenario_figure.F_MAX_HZ), title=LABELS.get(s, s), xlabel="frequency (Hz)")
    b.set(xlabel="band centre (Hz)")


def figure(path: str | Path, scenarios, data: dict, f_modes: dict[str, float],
           length_s: float = WINDOW_S) -> Path:
    """Draw Fig 21 for the shunted scenarios among ``scenarios``."""
    shunted = [s for s in scenarios if s != "baseline"]
    ncol = max(len(shunted), 1)
    fig, axes = figures.new(2, ncol, width="double", height_mm=130.0, squeeze=False)
    for k, s in enumerate(shunted):
        _column(axes[0, k], axes[1, k], s, data, f_modes, length_s)
    axes[0, 0].set_ylabel("wheel lateral velocity amplitude (m/s)")
    axes[1, 0].set_ylabel("SPL at 1 m (dB re 20 µPa)")
    src = next((ax for ax in axes.ravel() if ax.lines), None)
    if src is not None:
        handles, labels = src.get_legend_handles_labels()
        keep = {lab: h for h, lab in zip(handles, labels, strict=True)}
        fig.legend(keep.values(), keep.keys(), loc="outside lower center", ncol=3, frameon=False)
    figures.title(fig, "21", "the circuits as states against the paper's added modal damping\n"
                  "spectra of the wheel's lateral velocity (top), SPL at 1 m (bottom)")
    return figures.save(fig, path)


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Options of ``python -m pipeline report fig21``."""
    scenario_figure.add_arguments(p)
    p.add_argument("--scenarios", nargs="+", required=True, help="baseline and the shunt cases")


def main(args: argparse.Namespace) -> None:
    """Draw Fig 21."""
    data, f_modes = scenario_figure.inputs(args, args.scenarios,
                                           ("responses", "bands", "coupled", "bands_c"))
    figure(args.out, args.scenarios, data, f_modes)
