"""Fig 22: squeal occurrence over lateral creepage × train speed, from the curving sweep's CSV.

One panel per scenario: the largest growth rate σ of the linearised squeal
system (pipeline.squeal.sweep, study ``curving``) over γ2 × V, the contour σ = 0
(the squeal boundary), and the points whose fastest root is wheel-led (o) or
rail-led (x). Reads only the table (pipeline.squeal.sweep_table).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from pipeline.core import figures
from pipeline.squeal.sweep_table import read_results


def figure(csv_path: str | Path, path: str | Path) -> Path:
    """Draw Fig 22 from ``sweep/curving.csv``."""
    results = read_results(csv_path)
    scen = list(dict.fromkeys(r["scenario"] for r in results))
    g = sorted({r["gamma2"] for r in results})
    v = sorted({r["speed_m_s"] for r in results})
    fig, axes = figures.new(1, len(scen), width="double", height_mm=85, squeeze=False)
    vals = np.array([r["sigma_max_per_s"] for r in results])
    lim = max(np.nanmax(np.abs(vals)), 1e-9)
    for ax, s in zip(axes[0], scen, strict=True):
        Z = np.full((len(v), len(g)), np.nan)
        for r in results:
            if r["scenario"] == s:
                Z[v.index(r["speed_m_s"]), g.index(r["gamma2"])] = r["sigma_max_per_s"]
        im = ax.pcolormesh(np.array(g) * 1e3, v, Z, shading="nearest", cmap="RdBu_r",
                           vmin=-lim, vmax=lim)
        if len(g) > 1 and len(v) > 1 and np.nanmin(Z) < 0 < np.nanmax(Z):
            ax.contour(np.array(g) * 1e3, v, Z, levels=[0.0], colors="k", linewidths=1)
        for code, mk, lab in ((1.0, "o", "wheel-led"), (2.0, "x", "rail-led")):
            pts = [(r["gamma2"] * 1e3, r["speed_m_s"]) for r in results
                   if r["scenario"] == s and r.get("regime_code") == code]
            ax.plot(*(zip(*pts, strict=True) if pts else ([], [])), mk, color="k", ms=4,
                    mfc="none", ls="none", label=lab)
        ax.set_title(s, fontsize=8)
        ax.set_xlabel("creepage γ2 (10⁻³)", fontsize=7)
    axes[0][0].set_ylabel("train speed V (m/s)")
    fig.colorbar(im, ax=axes[0].tolist(), label="largest growth rate σ (1/s); > 0: squeal")
    fig.legend(*axes[0][0].get_legend_handles_labels(), loc="outside lower center", ncol=2,
               fontsize=7, frameon=False)
    figures.title(fig, "22", "squeal occurrence (linear stability) over creepage and speed; "
                  "black line σ = 0")
    return figures.save(fig, path)


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Options of ``python -m pipeline squeal fig22``."""
    p.add_argument("--sweep", required=True, help="results/sweep/curving.csv")
    p.add_argument("--out", required=True, help="the PNG to write")


def main(args: argparse.Namespace) -> None:
    """Draw Fig 22."""
    figure(args.sweep, args.out)
