"""Fig 12 (the paper's Figs 5 and 12): the patch layout on both rim faces.

Each panel is one flat rim face seen from the field side (X1 to the right, −X3
up, the contact point at the bottom, θ = 0): the face's annulus, its patches
(orange, with the patch index), and the node lines of the squeal partners of
(2,0) and (3,0) (u_y ∝ cos mθ vanishes at θ = (2k+1)π/(2m)).

Reads the layout from ``results/piezo/tables.json`` (pipeline.piezo.run);
recomputes nothing.
"""

from __future__ import annotations

import argparse
import math

import numpy as np
from matplotlib.patches import Wedge

from pipeline.core import figures
from pipeline.core.figures import plt
from pipeline.core.io import read_json

#: the rim face of each patch side, and the words the figure uses for it
FACES = {"front": ("rim_face_field", "field-side rim face"),
         "back": ("rim_face_flange", "flange-side rim face")}
NODE_LINES = ((2, "tab:blue"), (3, "tab:red"))
CONTACT_XY = (0.0, -0.46)  # the contact point in the plot plane (m), θ = 0


def _patches(ax, patches: list[dict], side: str) -> None:
    for p in patches:
        if p["side"] != side:
            continue
        # plot in the (X1, −X3) view from the field side: angle θ from the contact
        # point (bottom) toward +X1; polar angle of the plot = θ − 90°
        a0 = math.degrees(p["theta_c"] - p["dtheta"] / 2) - 90
        ax.add_patch(Wedge((0, 0), p["r_out"], a0, a0 + math.degrees(p["dtheta"]),
                           width=p["r_out"] - p["r_in"], color="tab:orange", ec="k", lw=0.5))
        tx = 1.12 * p["r_out"]
        ax.text(tx * math.cos(math.radians(a0) + p["dtheta"] / 2),
                tx * math.sin(math.radians(a0) + p["dtheta"] / 2),
                f"{p['index']}", ha="center", va="center", fontsize=6)


def _node_lines(ax) -> None:
    for m, col in NODE_LINES:
        for k in range(m):
            th = (2 * k + 1) * math.pi / (2 * m)
            d = np.array([math.cos(th - math.pi / 2), math.sin(th - math.pi / 2)])
            ax.plot([-0.55 * d[0], 0.55 * d[0]], [-0.55 * d[1], 0.55 * d[1]], color=col,
                    lw=1.0, ls="--")


def figure(tables_json, path) -> None:
    """Draw Fig 12 from the stage's tables."""
    layout = read_json(tables_json)["layout"]
    fig, axes = figures.new(1, 2, width="double", height_mm=105)
    for ax, (side, (face, words)) in zip(axes, FACES.items(), strict=True):
        fc = layout["rim_faces"][face]
        r_lo, r_hi = fc["r_lo"], fc["r_hi"]
        ax.add_patch(Wedge((0, 0), r_hi, 0, 360, width=r_hi - r_lo, color="0.85"))
        _patches(ax, layout["patches"], side)
        _node_lines(ax)
        ax.plot(*CONTACT_XY, "kv", ms=6)
        ax.set_aspect("equal")
        ax.set_xlim(-0.6, 0.6)
        ax.set_ylim(-0.6, 0.6)
        ax.set_xlabel("X1 (m)")
        ax.set_ylabel("−X3 (m)")
        ax.set_title(f"{side} patches on the {words}\n(r = {r_lo:.3f}–{r_hi:.3f} m)")
    handles = [plt.Rectangle((0, 0), 1, 1, color="0.85", label="rim face"),
               plt.Rectangle((0, 0), 1, 1, fc="tab:orange", ec="k", lw=0.5,
                             label="PZT patch (number: circuit)")]
    handles += [plt.Line2D([], [], color=c, ls="--", label=f"node lines of ({m},0)")
                for m, c in NODE_LINES]
    handles.append(plt.Line2D([], [], color="k", marker="v", ls="none",
                              label="contact point (θ = 0)"))
    fig.legend(handles=handles, loc="outside lower center", ncol=5, frameon=False)
    figures.title(fig, "12", "PZT patches on the two flat rim faces, seen from the field "
                             "side, with the node lines of (2,0) and (3,0)")
    figures.save(fig, path)


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Options of ``python -m pipeline piezo fig12``."""
    p.add_argument("--tables", required=True, help="results/piezo/tables.json")
    p.add_argument("--out", required=True, help="the PNG to write")


def main(args: argparse.Namespace) -> None:
    """Draw Fig 12."""
    figure(args.tables, args.out)
