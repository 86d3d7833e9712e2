"""Action ``modal fig00``: Fig 0, the wheel section with its named faces and the wheelset.

Card
----
Drawn from the geometry file alone (geometry.wheel: the outline the meshes
are built from, no mesh needed). Panel (a): the meridional section of the
wheel, one colour per named face (the gmsh physical groups), the flat rim
faces with the patch widths they must carry (Table 6, from the geometry
file) and the contact point (Table 1). Panel (b): the free wheelset section
(two wheels and the axle) with its symmetry plane.
"""

from __future__ import annotations

import argparse
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from geometry.wheel import (
    contact_point,
    flat_faces,
    load_wheel,
    mirror_plane_y,
    sample_segment,
    section_outlines,
)
from pipeline.core import figures
from pipeline.core.figures import plt


def _draw_section(ax, params: Mapping[str, Any]) -> None:
    """Panel (a): the wheel section by named face, flat faces, contact point."""
    segs = section_outlines(params)["wheel"]
    names = list(dict.fromkeys(s.name for s in segs))
    cmap = plt.get_cmap("tab20")
    for i, name in enumerate(names):
        col = cmap(i % 20)
        first = True
        for s in segs:
            if s.name != name:
                continue
            pts = sample_segment(s, 200)
            ax.plot(pts[:, 1] * 1e3, pts[:, 0] * 1e3, color=col, lw=2.2,
                    label=name if first else None)
            first = False
    rc, yc = contact_point(params)
    ax.plot([yc * 1e3], [rc * 1e3], "k*", ms=12, label=f"contact, x_c = {yc * 1e3:.1f} mm")
    for name, (lo, hi, y) in flat_faces(params).items():
        need = params["rim.patch_width_field_m" if "field" in name else "rim.patch_width_flange_m"]
        off = 4.0 if "field" in name else -4.0
        ax.annotate("", xy=(y * 1e3 + off, hi * 1e3), xytext=(y * 1e3 + off, lo * 1e3),
                    arrowprops={"arrowstyle": "<->", "color": "0.3"})
        ax.text(y * 1e3 + 2 * off, 0.5 * (lo + hi) * 1e3,
                f"flat {1e3 * (hi - lo):.1f} mm\n(patch {1e3 * need:.0f} mm)",
                ha="left" if off > 0 else "right", va="center", fontsize=7)
    ax.axhline(params["tread.rolling_radius_m"] * 1e3, color="0.6", ls=":", lw=0.8)
    ax.axvline(0.0, color="0.6", ls=":", lw=0.8)
    ax.set_xlabel("axial coordinate y (mm), +y toward the field side")
    ax.set_ylabel("radius r (mm)")
    ax.set_title("(a) UIC 920 mm freight wheel: meridional section and named faces")
    ax.set_aspect("equal")
    ax.set_xlim(-160, 160)
    figures.legend_outside(ax)


def _draw_wheelset(bx, params: Mapping[str, Any]) -> None:
    """Panel (b): the free wheelset section and its symmetry plane."""
    ws = section_outlines(params, wheelset=True)
    colours = {"wheel_1": "C3", "wheel_2": "C0", "axle": "0.35"}
    for sname, ssegs in ws.items():
        pts = np.vstack([sample_segment(s, 60) for s in ssegs])
        bx.fill(pts[:, 1] * 1e3, pts[:, 0] * 1e3, color=colours[sname], alpha=0.35, lw=0)
        bx.plot(pts[:, 1] * 1e3, pts[:, 0] * 1e3, color=colours[sname], lw=0.8, label=sname)
    rc, yc = contact_point(params)
    ym = mirror_plane_y(params)
    bx.axvline(ym * 1e3, color="0.5", ls="--", lw=0.8)
    bx.text(ym * 1e3, 30, " symmetry plane", fontsize=7, color="0.3")
    bx.plot([yc * 1e3], [rc * 1e3], "k*", ms=8)
    bx.set_aspect("equal")
    bx.set_xlabel("axial coordinate y (mm)")
    bx.set_ylabel("r (mm)")
    bx.set_title(f"(b) free wheelset section, back-to-back "
                 f"{params['wheelset.back_to_back_m'] * 1e3:.0f} mm")
    figures.legend_outside(bx)
    bx.set_ylim(0, 560)


def figure(params: Mapping[str, Any], path: str | Path) -> Path:
    """Draw Fig 0 for the wheel parameters ``params`` into ``path``."""
    fig, (ax, bx) = figures.new(2, 1, width="double", height_mm=230, height_ratios=[3.2, 1.0])
    _draw_section(ax, params)
    _draw_wheelset(bx, params)
    figures.title(fig, "0", "the wheel's meridional section with its named faces, and the "
                  "free wheelset")
    return figures.save(fig, path)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``modal fig00``."""
    parser.add_argument("--geometry", default="geometry/wheel.toml", help="wheel parameter file")
    parser.add_argument("--out", default="results/figures/fig00_wheel_section.png",
                        help="output PNG file")


def main(args: argparse.Namespace) -> None:
    """Run ``modal fig00``."""
    figure(load_wheel(args.geometry), args.out)
