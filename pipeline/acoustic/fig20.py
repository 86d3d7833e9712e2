"""Fig 20: SPL reduction maps (without minus with shunts) on the near and far planes.

Reads the maps written by ``acoustic compare`` (x1_m, x3_m, distance_m,
reduction_db (2, n, n), t_window_s); recomputes nothing. One diverging colour
scale for both planes, 0 dB in white. Output: the PNG ``--out``.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from pipeline.core import figures
from pipeline.core.io import read_npz


def figure(data: dict, path: str | Path, label: str = "") -> Path:
    """Draw Fig 20 from the reduction maps; ``label`` names the two responses."""
    dL, x1, x3 = data["reduction_db"], data["x1_m"], data["x3_m"]
    fig, axes = figures.new(1, 2, width="double", height_mm=95.0)
    lim = float(np.max(np.abs(dL[np.isfinite(dL)]))) if np.isfinite(dL).any() else 1.0
    for ip, ax in enumerate(axes):
        im = ax.pcolormesh(x1, x3, dL[ip].T, shading="auto", cmap="RdBu_r", vmin=-lim, vmax=lim)
        ax.set_aspect("equal")
        ax.invert_yaxis()
        ax.grid(False)
        ax.set_xlabel("X1 (m), rolling direction")
        ax.set_ylabel("X3 (m), down from the axle")
        ax.set_title(f"{'near' if ip == 0 else 'far'} field, X = {data['distance_m'][ip]:g} m")
    fig.colorbar(im, ax=axes, label="SPL reduction (dB); < 0: louder with the shunts",
                 shrink=0.85)
    t0, t1 = (float(v) for v in data["t_window_s"])
    figures.title(fig, "20", f"SPL reduction {label}: RMS over {t0:g}-{t1:g} s")
    return figures.save(fig, path)


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Options of ``python -m pipeline acoustic fig20``."""
    p.add_argument("--maps", required=True,
                   help="the reduction maps of `acoustic compare` (results/acoustic/compare_*.npz)")
    p.add_argument("--label", default="", help="what is compared, e.g. 'baseline - case4_rl_multi'")
    p.add_argument("--out", required=True, help="the PNG to write")


def main(args: argparse.Namespace) -> None:
    """Draw Fig 20."""
    data, _ = read_npz(args.maps)
    figure(data, args.out, args.label)
