"""Fig 14a: amplitude spectrum of the wheel's lateral contact velocity in the limit cycle.

Reads ``contact.npz`` (``t_s``, ``v_wheel``) and ``linear.json`` (eigenvalues,
retained wheel modes, store rate, case label) of a run (pipeline.squeal.run).
The spectrum is the Hann amplitude spectrum of pipeline.core.signal over the
limit-cycle window (pipeline.squeal.windows);
marked: the axial (m,0) wheel modes (blue) and the unstable eigenvalues of the
linearised system (red dashed).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from pipeline.core import figures
from pipeline.core.io import read_json, read_npz
from pipeline.core.signal import amplitude_spectrum
from pipeline.squeal.windows import limit_cycle_mask


def figure(contact: str | Path, linear: str | Path, path: str | Path) -> Path:
    """Draw Fig 14a from a run's contact record and linear record."""
    arr, _ = read_npz(contact)
    lin = read_json(linear)
    fs, label = lin["store_rate_hz"], lin["case_label"]
    labels, f_modes = lin["wheel_modes"]["labels"], np.asarray(lin["wheel_modes"]["f_hz"])
    t, v2 = np.asarray(arr["t_s"]), np.asarray(arr["v_wheel"])[:, 0]
    lc = limit_cycle_mask(t)
    f, A = amplitude_spectrum(v2[lc], fs)
    T = t[lc][-1] - t[lc][0]
    fig, ax = figures.new(1, 1, width="double", height_mm=110)
    ax.semilogy(f, np.maximum(A, 1e-12), lw=0.6, color="k", label="wheel v2")
    ax.set_ylim(max(A.max() * 1e-7, 1e-12), A.max() * 3)
    top = min(fs / 2, max(6000.0, 1.1 * float(f_modes.max())))
    first = True
    for fr, lab in zip(f_modes, labels, strict=True):
        if lab.count("_") == 1 and lab.endswith("_0") and fr < top:
            ax.axvline(fr, color="tab:blue", lw=0.5, alpha=0.5,
                       label="axial (m,0) wheel modes" if first else None)
            ax.text(fr, ax.get_ylim()[1], f"({lab.replace('_', ',')})", rotation=90, va="top",
                    ha="right", fontsize=7, color="tab:blue")
            first = False
    first = True
    for e in lin["eigenvalues"]:
        if e["sigma_per_s"] > 0:
            ax.axvline(e["f_hz"], color="tab:red", lw=0.8, ls="--",
                       label="unstable eigenvalues" if first else None)
            first = False
    ax.set_xlim(0, top)
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel("amplitude of wheel lateral velocity (m/s)")
    ax.grid(alpha=0.3, which="both")
    figures.legend_outside(ax, fontsize=8, frameon=False)
    figures.title(fig, "14a", f"spectrum of the wheel lateral velocity v2 ({label}), Hann window "
                  f"{t[lc][0]:.2f}-{t[lc][-1]:.2f} s, Δf = {1 / T:.2f} Hz")
    return figures.save(fig, path)


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Options of ``python -m pipeline squeal fig14a``."""
    p.add_argument("--contact", required=True, help="results/squeal/baseline/contact.npz")
    p.add_argument("--linear", required=True, help="results/squeal/baseline/linear.json")
    p.add_argument("--out", required=True, help="the PNG to write")


def main(args: argparse.Namespace) -> None:
    """Draw Fig 14a."""
    figure(args.contact, args.linear, args.out)
