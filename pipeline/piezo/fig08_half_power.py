"""Fig 8: eq 17's half-power construction on the tuned (2,0) response.

|H22| at the contact of Table 8's case 1 (RL tuned to (2,0) on all circuits,
reduced model with eq 1's damping), its maximum / √2 and the frequencies ω₁,
ω₂ (outermost crossings of the band around the maximum) and ωₙ (the maximum)
of eq 17, ζ = (ω₂ − ω₁)/(2ωₙ) (which includes eq 1's structural ζ).

Reads ``results/piezo/response.npz`` and ``results/piezo/tables.json``
(pipeline.piezo.run); recomputes nothing.
"""

from __future__ import annotations

import argparse
import math

import numpy as np

from pipeline.core import figures
from pipeline.core.io import read_json, read_npz

TWO_PI = 2 * math.pi
KEY = "2_0"


def figure(response_npz, tables_json, path) -> None:
    """Draw Fig 8 from the stage's response arrays and tables."""
    r, _ = read_npz(response_npz)
    tuned = read_json(tables_json)["tuned_case"][KEY]
    zeta, w1, w2, wn = (float(x) for x in r[f"half_power_{KEY}"])
    f = r[f"w_{KEY}"] / TWO_PI
    H = np.abs(r[f"H_case{tuned['case']}_{KEY}"])
    fig, ax = figures.new(1, 1, width="wide", height_mm=80)
    ax.plot(f, H, "k-", label=tuned["label"])
    top = H.max()
    ax.axhline(top / math.sqrt(2), color="tab:blue", ls="--", lw=0.8, label="max/√2")
    for w, name in ((w1, "ω₁"), (w2, "ω₂"), (wn, "ωₙ")):
        ax.axvline(w / TWO_PI, color="tab:red", lw=0.8)
        ax.text(w / TWO_PI, 1.03 * top, name, ha="center", va="bottom")
    ax.plot([], [], color="tab:red", lw=0.8,
            label=f"ω₁, ω₂, ωₙ: ζ = (ω₂ − ω₁)/(2ωₙ) = {zeta:.4f}")
    ax.set_ylim(0.0, 1.15 * top)
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel("|H22| at the contact (m/N)")
    figures.legend_outside(ax)
    figures.title(fig, "8", f"half-power bandwidth of eq 17 on the ({KEY.replace('_', ',')}) "
                            f"response, case {tuned['case']}")
    figures.save(fig, path)


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Options of ``python -m pipeline piezo fig08``."""
    p.add_argument("--response", required=True, help="results/piezo/response.npz")
    p.add_argument("--tables", required=True, help="results/piezo/tables.json")
    p.add_argument("--out", required=True, help="the PNG to write")


def main(args: argparse.Namespace) -> None:
    """Draw Fig 8."""
    figure(args.response, args.tables, args.out)
