"""Fig 14c: why the baseline squeals where it does, from ``results/squeal/sensitivity.json``.

Top: |c| Re Y_rail against 1 (c = N dμ2/dγ / V, the friction's negative
damping; Y_rail the rail's lateral point mobility) per rail loss factor, and
|c| Re[Y/(1 + iωτ)] for the relaxed variants: above 1 the rail alone is
unstable under the friction contact. Bottom: wheel and rail lateral r.m.s. in
the limit cycle per variant, labelled with the peak frequency and the wheel
mode with most energy. Reads only the sensitivity table
(pipeline.squeal.sensitivity); recomputes nothing.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from pipeline.core import figures
from pipeline.core.figures import plt
from pipeline.core.io import read_json


def _criterion_panel(ax, res: dict) -> None:
    f = np.asarray(res["mobility_f_hz"])
    c = abs(res["negative_damping_N_s_per_m"])
    for key in sorted(k for k in res if k.startswith("rail_re_mobility_eta")):
        lab = key.removeprefix("rail_re_mobility_eta").removesuffix("_m_per_N_s")
        ax.semilogx(f, c * np.asarray(res[key]), label=f"η_rail = {lab}")
    re0 = np.asarray(res["rail_re_mobility_eta0_m_per_N_s"])
    im0 = np.asarray(res["rail_im_mobility_eta0_m_per_N_s"])
    relaxed = [r for r in res["variants"]
               if r.get("creep_relaxation_time_s", 0.0) > 0 and not r.get("rigid")]
    for i, r in enumerate(relaxed):
        wt = 2 * np.pi * f * r["creep_relaxation_time_s"]
        ax.semilogx(f, c * (re0 + wt * im0) / (1 + wt**2), lw=1.0, ls=":",
                    color=plt.cm.plasma(i / max(len(relaxed), 1)),
                    label=f"η = 0, relaxed L = {r['relax_L_a']:g} a")
    ax.axhline(1.0, color="k", ls="--", lw=0.8, label="threshold 1")
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel("|N dμ2/dγ / V| · Re Y_rail,lat (-)")
    ax.set_title("rail under the friction contact, wheel held still (> 1: the friction's "
                 "negative resistance exceeds the rail's)", fontsize=8)
    ax.grid(alpha=0.3, which="both")
    figures.legend_outside(ax, fontsize=7, frameon=False)


def _variant_panel(ax, res: dict) -> None:
    rows = res["variants"]
    x = np.arange(len(rows))
    ax.bar(x - 0.2, [r["v_lat_wheel_rms_m_per_s"] for r in rows], 0.4, label="wheel")
    ax.bar(x + 0.2, [r["v_lat_rail_rms_m_per_s"] for r in rows], 0.4, label="rail")
    for i, r in enumerate(rows):
        if not r["unstable"]:
            lab = "stable"
        elif r["limit_cycle_rms_drift"] > 0.1:
            lab = "still\ngrowing"  # no limit cycle within the run
        else:
            lab = f"{r['squeal_freq_hz']:.0f} Hz\n({r['dominant_mode_energy'].replace('_', ',')})"
        ax.text(i, 1.02 * max(r["v_lat_wheel_rms_m_per_s"], r["v_lat_rail_rms_m_per_s"]), lab,
                ha="center", va="bottom", fontsize=6)
    ax.set_xticks(x, [r["variant"] for r in rows], rotation=60, ha="right", fontsize=6.5)
    ax.set_ylabel("lateral velocity r.m.s., limit cycle (m/s)")
    top = max(max(r["v_lat_wheel_rms_m_per_s"], r["v_lat_rail_rms_m_per_s"]) for r in rows)
    ax.set_ylim(0, 1.2 * top if top > 0 else 1.0)  # room for the labels
    ax.set_title(f"per variant ({res['t_end_s']} s transients, relaxed: longer); label: peak "
                 "frequency,\nwheel mode with most energy (limit cycle = 2nd half)", fontsize=8)
    ax.grid(alpha=0.3, axis="y")
    figures.legend_outside(ax, fontsize=7, frameon=False)


def figure(sensitivity_json: str | Path, path: str | Path) -> Path:
    """Draw Fig 14c from the sensitivity table."""
    res = read_json(sensitivity_json)
    fig, ax = figures.new(2, 1, width="double", height_mm=220,
                          gridspec_kw={"height_ratios": [1, 1.3]})
    _criterion_panel(ax[0], res)
    _variant_panel(ax[1], res)
    figures.title(fig, "14c", "squeal sensitivity: the rail's friction criterion (top) and "
                  "the limit cycle per model variant (bottom)")
    return figures.save(fig, path)


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Options of ``python -m pipeline squeal fig14c``."""
    p.add_argument("--sensitivity", required=True, help="results/squeal/sensitivity.json")
    p.add_argument("--out", required=True, help="the PNG to write")


def main(args: argparse.Namespace) -> None:
    """Draw Fig 14c."""
    figure(args.sensitivity, args.out)
