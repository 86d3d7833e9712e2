"""Fig 13: velocities at the contact point of the baseline transient, in time.

Reads ``contact.npz`` (``t_s``, ``v_wheel``, ``v_rail``) and ``linear.json``
(``case_label``) of a run (pipeline.squeal.run); recomputes nothing. Top two
panels: lateral and vertical velocity of wheel and rail as envelopes (min and
max over 5 ms blocks, longer than a period above 200 Hz); bottom: the lateral
velocities over the last 20 ms.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from pipeline.core import figures
from pipeline.core.io import read_json, read_npz


def figure(contact: str | Path, linear: str | Path, path: str | Path) -> Path:
    """Draw Fig 13 from a run's contact record and linear record."""
    arr, _ = read_npz(contact)
    label = read_json(linear)["case_label"]
    t = np.asarray(arr["t_s"])
    vw, vr = np.asarray(arr["v_wheel"]), np.asarray(arr["v_rail"])
    fig, ax = figures.new(3, 1, width="double", height_mm=200)
    blk = max(1, int(round(0.005 / (t[1] - t[0])))) if len(t) > 1 else 1
    nb = len(t) // blk
    tb = t[: nb * blk].reshape(nb, blk)[:, 0]
    for a, d, name in ((ax[0], 0, "lateral (2)"), (ax[1], 1, "vertical (3)")):
        pair = [(vw[:, d], "wheel", "tab:blue"), (vr[:, d], "rail", "tab:orange")]
        pair.sort(key=lambda x: -np.abs(x[0]).max())  # the larger behind, both visible
        for (y, lab, col), alpha in zip(pair, (0.35, 0.85), strict=True):
            yb = y[: nb * blk].reshape(nb, blk)
            a.fill_between(tb, yb.min(axis=1), yb.max(axis=1), color=col, alpha=alpha, lw=0,
                           label=f"{lab} (envelope)")
        a.set_ylabel(f"{name} velocity (m/s)")
        a.set_xlim(t[0], t[-1])
        figures.legend_outside(a, fontsize=8, frameon=False)
    ax[1].set_xlabel("time t (s)")
    zoom = t >= t[-1] - 0.02
    ax[2].plot(t[zoom], vr[zoom, 0], lw=0.8, color="tab:orange", label="rail")
    ax[2].plot(t[zoom], vw[zoom, 0], lw=0.8, color="tab:blue", label="wheel")
    ax[2].set_xlabel("time t (s), the last 20 ms")
    ax[2].set_ylabel("lateral (2) velocity (m/s)")
    figures.legend_outside(ax[2], fontsize=8, frameon=False)
    figures.title(fig, "13", f"velocities at the contact point, no shunts ({label})")
    return figures.save(fig, path)


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Options of ``python -m pipeline squeal fig13``."""
    p.add_argument("--contact", required=True, help="results/squeal/baseline/contact.npz")
    p.add_argument("--linear", required=True, help="results/squeal/baseline/linear.json")
    p.add_argument("--out", required=True, help="the PNG to write")


def main(args: argparse.Namespace) -> None:
    """Draw Fig 13."""
    figure(args.contact, args.linear, args.out)
