"""Fig 1: the UIC60 (60E1) rail section, its head/web/foot regions and main dimensions.

Card
----
Reads ``results/track/section.npz`` (the FE mesh of the section, the region of
each triangle, the head/foot cut heights and the profile dimensions) and
``results/track/summary.json`` (area, second moments, torsion constant, centroid
and shear centre of the whole section); recomputes nothing. The regions are the
ones of the multiple-beam lateral rail (paper §2.2, Fig 1).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
from matplotlib.colors import ListedColormap

from pipeline.core import figures
from pipeline.core.io import read_json, read_npz

REGIONS = ("head", "web", "foot")
COLOURS = ("#c44e52", "#8c8c8c", "#4c72b0")
MM = 1e3


def _dimension(ax, x0, y0, x1, y1, text, off=(0, 0)) -> None:
    ax.annotate("", (x0, y0), (x1, y1), arrowprops=dict(arrowstyle="<->", lw=0.8))
    ax.text((x0 + x1) / 2 + off[0], (y0 + y1) / 2 + off[1], text, ha="center", va="center",
            fontsize=7, bbox=dict(fc="w", ec="none", pad=0.5))


def _dimensions(ax, s: dict) -> None:
    """Head and foot width, height, web thickness (mm) and the region cut heights."""
    H, bh = float(s["height_m"]), float(s["head_width_m"])
    bf, tw = float(s["foot_width_m"]), float(s["web_thickness_m"])
    zh, zf = float(s["z_head_cut_m"]), float(s["z_foot_cut_m"])
    _dimension(ax, -bh / 2 * MM, (H + 0.008) * MM, bh / 2 * MM, (H + 0.008) * MM, f"{bh * MM:.0f}")
    _dimension(ax, -bf / 2 * MM, -0.010 * MM, bf / 2 * MM, -0.010 * MM, f"{bf * MM:.0f}")
    _dimension(ax, 0.085 * MM, 0, 0.085 * MM, H * MM, f"{H * MM:.0f}", off=(4, 0))
    zc = 0.5 * (zh + zf)
    _dimension(ax, -tw / 2 * MM, zc * MM, tw / 2 * MM, zc * MM, "")
    ax.text(tw / 2 * MM + 3, zc * MM, f"{tw * MM:.1f}", fontsize=7, va="center")
    for z in (zh, zf):
        ax.axhline(z * MM, color="k", lw=0.4, ls=":")
        ax.text(-0.074 * MM, z * MM + 2, f"z = {z * MM:.1f}", fontsize=6)


def figure(section_npz: str | Path, summary_json: str | Path, path: str | Path) -> Path:
    """Draw Fig 1 from the section mesh and the track summary."""
    s, _ = read_npz(section_npz)
    w = read_json(summary_json)
    pts, tri, reg = s["points_m"], s["triangles"], s["region"]
    fig, ax = figures.new(1, 1, width="double", height_mm=130)
    for k, name in enumerate(REGIONS):
        ax.tripcolor(pts[:, 0] * MM, pts[:, 1] * MM, tri[reg == k],
                     facecolors=np.ones((reg == k).sum()), cmap=ListedColormap([COLOURS[k]]),
                     edgecolors="w", linewidth=0.08, alpha=0.85)
        ax.plot([], [], "s", color=COLOURS[k], label=name)
    zc, zs = w["rail_centroid_height_m"], w["rail_shear_centre_height_m"]
    ax.plot(0, zc * MM, "k+", ms=10, label=f"centroid ({zc * MM:.1f} mm)")
    ax.plot(0, zs * MM, "kx", ms=8, label=f"shear centre ({zs * MM:.1f} mm)")
    ax.plot([], [], ":", color="k", lw=0.4, label="head / foot region cuts")
    _dimensions(ax, s)
    ax.set_aspect("equal")
    ax.set_xlim(-0.095 * MM, 0.1 * MM)
    ax.set_ylim(-0.02 * MM, 0.19 * MM)
    ax.set_xlabel("lateral y (mm)")
    ax.set_ylabel("height z above the foot (mm)")
    ax.grid(False)
    ax.set_title(f"A = {w['rail_area_m2'] * 1e4:.2f} cm², "
                 f"I_y = {w['rail_I_vertical_bending_m4'] * 1e8:.0f} cm⁴,\n"
                 f"I_z = {w['rail_I_lateral_bending_m4'] * 1e8:.1f} cm⁴, "
                 f"J = {w['rail_J_torsion_m4'] * 1e8:.0f} cm⁴ ({len(tri)} P2 triangles); "
                 "dimensions in mm")
    figures.legend_outside(ax, frameon=False)
    figures.title(fig, "1", "the UIC60 (60E1) rail section by FE, its head, web and foot regions")
    return figures.save(fig, path)


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Options of ``python -m pipeline track fig01``."""
    p.add_argument("--section", required=True, help="results/track/section.npz")
    p.add_argument("--summary", required=True, help="results/track/summary.json")
    p.add_argument("--out", required=True, help="the PNG to write")


def main(args: argparse.Namespace) -> None:
    """Draw Fig 1."""
    figure(args.section, args.summary, args.out)
