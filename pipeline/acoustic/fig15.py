"""Fig 15: SPL maps on the near and far planes at two instants (rows: times, columns: planes).

Reads the maps written by ``acoustic run`` (maps.npz: x1_m, x3_m, distance_m,
t_s, window_s, L_db (time, plane, x1, x3), r_rim_m for the wheel outline);
recomputes nothing. One colour scale for all four maps (50 dB deep below the
maximum), so that near and far field compare at a glance. Output: the PNG ``--out``.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from pipeline.core import figures
from pipeline.core.io import read_npz

DEPTH_DB = 50.0  # colour scale: the maximum down to this many dB below it


def figure(maps: dict, path: str | Path) -> Path:
    """Draw Fig 15 from the maps."""
    L = maps["L_db"]  # (time, plane, x1, x3)
    fig, axes = figures.new(2, 2, width="double", height_mm=170.0)
    vmax = float(np.max(L[np.isfinite(L)]))
    vmin = max(float(np.min(L[np.isfinite(L)])), vmax - DEPTH_DB)
    r_rim = float(maps["r_rim_m"]) if "r_rim_m" in maps else None
    th = np.linspace(-0.6, 0.6, 200)
    for it in range(2):
        for ip in range(2):
            ax = axes[it, ip]
            im = ax.pcolormesh(maps["x1_m"], maps["x3_m"], L[it, ip].T, shading="auto",
                               cmap="inferno", vmin=vmin, vmax=vmax)
            if r_rim:
                ax.plot(r_rim * np.sin(th), r_rim * np.cos(th), "w--", lw=0.8)
            ax.set_aspect("equal")
            ax.invert_yaxis()
            ax.grid(False)
            ax.set_xlabel("X1 (m), rolling direction")
            ax.set_ylabel("X3 (m), down from the axle")
            ax.set_title(f"({'abcd'[2 * it + ip]}) X = {maps['distance_m'][ip]:g} m, "
                         f"t = {maps['t_s'][it]:.4f} s")
    fig.colorbar(im, ax=axes, label="SPL (dB re 20 µPa), one scale for all four maps",
                 shrink=0.85)
    outline = f"; dashed: the wheel's rim, r = {r_rim:.2f} m" if r_rim else ""
    figures.title(fig, "15", f"SPL over 0.5 m x 0.5 m planes at two distances X from the "
                  f"wheel, RMS over {1e3 * float(maps['window_s']):.2f} ms centred on t"
                  f"\n(rows: two instants, columns: near and far plane{outline})")
    return figures.save(fig, path)


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Options of ``python -m pipeline acoustic fig15``."""
    p.add_argument("--maps", required=True, help="results/acoustic/baseline/maps.npz")
    p.add_argument("--out", required=True, help="the PNG to write")


def main(args: argparse.Namespace) -> None:
    """Draw Fig 15."""
    maps, _ = read_npz(args.maps)
    figure(maps, args.out)
