"""Fig 11: track point mobility at the railhead, its state-space fit, and the decay rates.

Card
----
Reads ``results/track/receptance.npz`` (receptances at mid-span and above a
sleeper, the fitted contact receptances, decay rates) and
``results/track/summary.json`` (the track model's pinned-pinned frequencies, the
sleeper spacing);
recomputes nothing. Top: |Y| = |iωH| of the vertical and the multiple-beam
lateral rail at mid-span and above a sleeper, their state-space fits at the
contact, and the bending-only lateral rail (no head roll) at the contact; the
vertical lines mark the pinned-pinned frequency of each direction (the peak of
the mid-span/sleeper receptance ratio, where the rail vibrates with nodes at the
sleepers). Middle: phase of Y. Bottom: decay rate along the rail (EN 15461).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from pipeline.core import figures
from pipeline.core.io import read_json, read_npz

STYLES = {"vert": ("C0", "vertical"), "lat": ("C3", "lateral")}
PINNED = {"vert": "f_pinned_pinned_vertical_track_model_hz",
          "lat": "f_pinned_pinned_lateral_track_model_hz"}


def _mobility(axs, rec: dict, om: np.ndarray) -> None:
    f = rec["f_hz"]
    for d in ("vert", "lat"):
        c, lab = STYLES[d]
        for name, ls in (("midspan", "-"), ("sleeper", "--")):
            Y = 1j * om * rec[f"H_{d}_{name}"]
            where = "mid-span" if name == "midspan" else "above a sleeper"
            axs[0].loglog(f, np.abs(Y), ls, color=c, lw=1.2, label=f"{lab}, {where}")
            axs[1].semilogx(f, np.degrees(np.angle(Y)), ls, color=c, lw=1.0)
        Yf = 1j * om * rec[f"H_fit_{d}"]
        axs[0].loglog(f, np.abs(Yf), ":", color="k", lw=1.0,
                      label="state-space fit (contact)" if d == "vert" else None)
    # the bending-only lateral rail (no head roll, no web): thin dashed, its own colour
    Yb = 1j * om * rec["H_lat_bending_contact"]
    axs[0].loglog(f, np.abs(Yb), "--", color="C1", lw=0.7,
                  label="lateral, bending only\n(no head roll), contact")
    axs[1].semilogx(f, np.degrees(np.angle(Yb)), "--", color="C1", lw=0.7)


def figure(receptance_npz: str | Path, summary_json: str | Path, path: str | Path) -> Path:
    """Draw Fig 11 from the receptances and the track summary."""
    rec, _ = read_npz(receptance_npz)
    summ = read_json(summary_json)
    f = rec["f_hz"]
    om = 2 * np.pi * f
    fig, axs = figures.new(3, 1, width="double", height_mm=170, sharex=True,
                           gridspec_kw={"height_ratios": [3, 1.6, 1.6]})
    _mobility(axs, rec, om)
    for d in ("vert", "lat"):
        c, lab = STYLES[d]
        fpp = summ[PINNED[d]]
        axs[0].axvline(fpp, color=c, lw=0.6, ls="-.", alpha=0.8,
                       label=f"{lab} pinned-pinned frequency ({fpp:.0f} Hz)")
        axs[2].semilogx(f, rec[f"decay_{'vertical' if d == 'vert' else 'lateral'}_db_per_m"],
                        color=c, label=lab)
    axs[0].set_ylabel("point mobility |Y| (m/(N s))")
    axs[0].set_title(f"UIC60 track, sleeper spacing L_s = {summ['sleeper_spacing_m']:g} m, "
                     "supports of Table 4: point mobility at the railhead")
    axs[1].set_ylabel("phase of Y (°)")
    axs[1].set_ylim(-100, 100)
    axs[2].set_ylabel("decay rate (dB/m)")
    axs[2].set_yscale("log")
    axs[2].set_xlabel("frequency (Hz)")
    axs[2].set_xlim(f[0], f[-1])
    for a in axs:
        a.grid(True, which="both", lw=0.3, alpha=0.5)
    figures.legend_outside(axs[0], frameon=False)
    figures.legend_outside(axs[2], frameon=False)
    figures.title(fig, "11", "track point mobility (mid-span, above a sleeper), its fit, "
                  "and the decay rate along the rail")
    return figures.save(fig, path)


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Options of ``python -m pipeline track fig11``."""
    p.add_argument("--receptance", required=True, help="results/track/receptance.npz")
    p.add_argument("--summary", required=True, help="results/track/summary.json")
    p.add_argument("--out", required=True, help="the PNG to write")


def main(args: argparse.Namespace) -> None:
    """Draw Fig 11."""
    figure(args.receptance, args.summary, args.out)
