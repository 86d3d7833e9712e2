"""Action ``modal fig-conv-axisym``: the axisymmetric h/p convergence figure.

Card
----
Reads ``convergence_axisym.json`` (pipeline.modal.convergence_axisym) and
draws the relative error |f − f∞| / f∞ of (0,0), (2,0), (3,0), (4,0) against
the bulk element size and against the number of DOFs, for P1, P2 and P3,
f∞ the file's Richardson reference; the 0.1 % line dotted. Recomputes nothing.
"""

from __future__ import annotations

import argparse

import numpy as np
from matplotlib.ticker import NullFormatter

from pipeline.core import figures
from pipeline.core.io import read_json

MARKS = {"1": "s", "2": "o", "3": "^"}
COLOURS = ("C0", "C1", "C2", "C3")


def figure(out: dict, path) -> None:
    """Draw the convergence figure from the study's JSON content into ``path``."""
    modes = [tuple(int(x) for x in k[5:].split("_")) for k in out["reference"]
             if k.startswith("f_hz_")]
    fig, axes = figures.new(1, 2, width="double", height_mm=80)
    for p, rows in out["table"].items():
        hs = np.array([r["h_m"] for r in rows.values()])
        dofs = np.array([r["ndof"] for r in rows.values()])
        for (m, n), c in zip(modes, COLOURS, strict=True):
            e = np.array([abs(r["rel_err"][f"f_hz_{m}_{n}"]) for r in rows.values()])
            e = np.maximum(e, 1e-12)
            lab = f"({m},{n})" if p == "2" else None
            axes[0].loglog(hs * 1e3, e, marker=MARKS[p], color=c, label=lab, lw=1)
            axes[1].loglog(dofs, e, marker=MARKS[p], color=c, lw=1)
    for ax in axes:
        ax.axhline(1e-3, color="k", ls=":", lw=0.8)
        ax.set_ylabel("relative error |f − f∞| / f∞")
        ax.grid(True, which="both", lw=0.3)
        ax.xaxis.set_minor_formatter(NullFormatter())
    h_mm = sorted(1e3 * h for h in out["h_list_m"])
    axes[0].set_xticks(h_mm, [f"{h:g}" for h in h_mm])
    axes[0].set_xlabel("bulk element size h (mm)")
    axes[1].set_xlabel("degrees of freedom")
    axes[1].set_title(f"f∞: Richardson extrapolation of P{out['reference']['order']}")
    handles, labels = axes[0].get_legend_handles_labels()
    figures.legend_outside(axes[1], handles=handles, labels=labels,
                           title="mode (m,n)\n□ P1 ○ P2 △ P3")
    fig.suptitle("Convergence: h- and p-convergence of the axial modes of the free wheelset, "
                  "axisymmetric FE (dotted: 0.1 %)")
    figures.save(fig, path)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``modal fig-conv-axisym``."""
    parser.add_argument("--convergence", default="results/modal/convergence_axisym.json",
                        help="the study's JSON file")
    parser.add_argument("--out", default="results/figures/fig_conv_axisym.png",
                        help="output PNG file")


def main(args: argparse.Namespace) -> None:
    """Run ``modal fig-conv-axisym``."""
    figure(read_json(args.convergence), args.out)
