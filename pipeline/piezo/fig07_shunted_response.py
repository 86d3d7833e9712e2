"""Fig 7: the shunted lateral receptance at the contact around (2,0) and (3,0).

One panel per target mode: |H22| (unit lateral force, lateral response at the
contact) of the reduced model with eq 1's damping, short circuit, open circuit
and the tuned RL case of Table 8 (case 1 at (2,0), case 2 at (3,0)); and, when
the stage ran its full-FE check, the full FE with the same shunts (circles)
beside the reduced model without structural damping (dashed), the pair that
check compares.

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
TARGETS = ("2_0", "3_0")


def _panel(ax, r: dict, key: str, label_case: str) -> None:
    f = r[f"w_{key}"] / TWO_PI
    ax.semilogy(f, np.abs(r[f"short_H_{key}"]), "-", color="k", label="short circuit")
    ax.semilogy(f, np.abs(r[f"open_H_{key}"]), ":", color="k", label="open circuit")
    ax.semilogy(f, np.abs(r[f"H_case{label_case[0]}_{key}"]), "-", color="tab:red",
                label=label_case[1])
    if f"full_f_hz_{key}" in r:
        ax.semilogy(r[f"full_f_hz_{key}"], np.abs(r[f"full_H_{key}"]), "o", mfc="none",
                    color="tab:blue", label="full FE, same shunt, no structural damping")
        ax.semilogy(f, np.abs(r[f"undamped_H_{key}"]), "--", color="tab:blue", lw=0.8,
                    label="reduced model, no structural damping")
    m, n = key.split("_")
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel("|H22| at the contact (m/N)")
    ax.set_title(f"around mode ({m},{n})")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.18), frameon=False)


def figure(response_npz, tables_json, path) -> None:
    """Draw Fig 7 from the stage's response arrays and tables."""
    r, _ = read_npz(response_npz)
    tuned = read_json(tables_json)["tuned_case"]
    fig, axes = figures.new(1, 2, width="double", height_mm=105)
    for ax, key in zip(axes, TARGETS, strict=True):
        _panel(ax, r, key, (tuned[key]["case"], tuned[key]["label"]))
    figures.title(fig, "7", "lateral receptance at the contact: the tuned RL shunt "
                            "against short and open circuit")
    figures.save(fig, path)


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Options of ``python -m pipeline piezo fig07``."""
    p.add_argument("--response", required=True, help="results/piezo/response.npz")
    p.add_argument("--tables", required=True, help="results/piezo/tables.json")
    p.add_argument("--out", required=True, help="the PNG to write")


def main(args: argparse.Namespace) -> None:
    """Draw Fig 7."""
    figure(args.response, args.tables, args.out)
