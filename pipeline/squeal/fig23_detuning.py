"""Fig 23: robustness of the shunts to inductance detuning, from the detuning sweep's CSV.

Left: the least damping ratio of the coupled wheel + circuits near (2,0) and
(3,0) against the inductance detuning; right: the largest growth rate σ of the
squeal system with that wheel (pipeline.squeal.sweep, study ``detuning``).
Reads only the table (pipeline.squeal.sweep_table).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from pipeline.core import figures
from pipeline.squeal.sweep_table import read_results


def figure(csv_path: str | Path, path: str | Path) -> Path:
    """Draw Fig 23 from ``sweep/detuning.csv``."""
    results = read_results(csv_path)
    scen = list(dict.fromkeys(r["scenario"] for r in results))
    fig, (a, b) = figures.new(1, 2, width="double", height_mm=85)
    for s in scen:
        rs = [r for r in results if r["scenario"] == s]
        x = [100 * (r["detune_L"] - 1) for r in rs]
        for lab, ls in (("2_0", "-"), ("3_0", "--")):
            if f"zeta_least_{lab}" in rs[0]:
                a.plot(x, [r[f"zeta_least_{lab}"] for r in rs], ls, marker="o", ms=3,
                       label=f"{s} ({lab.replace('_', ',')})")
        b.plot(x, [r["sigma_max_per_s"] for r in rs], marker="o", ms=3, label=s)
    a.set(xlabel="inductance detuning (%)", ylabel="least damping ratio ζ of the mode",
          yscale="log")
    a.set_title("coupled wheel + circuits", fontsize=8)
    b.axhline(0, color="k", lw=0.8)
    b.set(xlabel="inductance detuning (%)", ylabel="largest growth rate σ (1/s)")
    b.set_title("squeal system (> 0: squeal)", fontsize=8)
    for ax in (a, b):
        figures.legend_outside(ax, fontsize=7, frameon=False)
    figures.title(fig, "23", "shunt detuning: damping of the coupled wheel and squeal growth "
                  "rate against the inductance factor")
    return figures.save(fig, path)


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Options of ``python -m pipeline squeal fig23``."""
    p.add_argument("--sweep", required=True, help="results/sweep/detuning.csv")
    p.add_argument("--out", required=True, help="the PNG to write")


def main(args: argparse.Namespace) -> None:
    """Draw Fig 23."""
    figure(args.sweep, args.out)
