"""Action ``modal fig10``: Fig 10, lateral and vertical point mobility at the contact point.

Card
----
Reads ``modes.npz`` (pipeline.modal.run) and draws |Y_22| and |Y_33| of the
free wheelset at wheel 1's contact point, 50 Hz to 6 kHz, by modal
superposition with eq 1 damping (pipeline.modal.modeset.mobility), on a
logarithmic grid that also holds every natural frequency (each peak resolved
exactly); the (m, 0) axial modes are marked. Recomputes no mode.
"""

from __future__ import annotations

import argparse
from collections.abc import Mapping

import numpy as np

from pipeline.core import figures
from pipeline.core.io import read_npz
from pipeline.modal.modeset import mobility, pick_axial


def figure(modes: Mapping[str, np.ndarray], path, f_lo: float = 50.0,
           f_hi: float = 6000.0) -> None:
    """Draw Fig 10 from the arrays of modes.npz into ``path``."""
    f = np.geomspace(f_lo, f_hi, 20000)
    fr = modes["f_hz"][(modes["f_hz"] > f_lo) & (modes["f_hz"] < f_hi)]
    f = np.unique(np.concatenate([f, fr]))  # resolve every peak exactly
    Y22 = mobility(f, modes, 0, 0)
    Y33 = mobility(f, modes, 1, 1)
    fig, ax = figures.new(1, 1, width="double", height_mm=100)
    ax.loglog(f, np.abs(Y22), color="C0", lw=0.9, label="lateral, $|Y_{22}|$")
    ax.loglog(f, np.abs(Y33), color="C3", lw=0.9, label="vertical, $|Y_{33}|$")
    for m in range(7):
        i = pick_axial(modes, m)
        if i is not None and f_lo < modes["f_hz"][i] < f_hi:
            ax.axvline(modes["f_hz"][i], color="0.6", lw=0.5, ls=":")
            ax.text(modes["f_hz"][i], 1.02, f"({m},0)", transform=ax.get_xaxis_transform(),
                    ha="center", va="bottom", fontsize=7, color="0.3")
    ax.set_xlim(f_lo, f_hi)
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel("point mobility |v/F| (m/(N s))")
    ax.grid(True, which="both", lw=0.3)
    figures.legend_outside(ax)
    figures.title(fig, "10", "point mobility of the free wheelset at the contact point of "
                  "wheel 1 (modal sum, eq 1 damping)")
    figures.save(fig, path)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``modal fig10``."""
    parser.add_argument("--modes", default="results/modal/modes.npz", help="modes.npz to draw")
    parser.add_argument("--out", default="results/figures/fig10_mobility.png",
                        help="output PNG file")


def main(args: argparse.Namespace) -> None:
    """Run ``modal fig10``."""
    modes, _ = read_npz(args.modes)
    figure(modes, args.out)
