"""Fig 24: where each shunt state stops squeal, and who leads it, from ``results/regimes/map.json``.

Top row, one panel per lateral rail model: the growth rate of the fastest root
against the friction slope dμ2/dγ at γ2, one line per shunt state (solid: the
paper's added damping; dashed: the circuits as states), the background coloured
by the regime of the unshunted wheel (green wheel-led, red rail-led, white
stable). Bottom row: the regime of every shunt state along the slope. Vertical
lines: eq 7-9 as printed, the paper case, Table 1's printed slope.
Reads only the map (pipeline.squeal.regimes); recomputes nothing.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
from matplotlib.patches import Patch

from pipeline.core import figures
from pipeline.core.figures import plt
from pipeline.core.io import read_json

COLOURS = {"stable": "#ffffff", "wheel": "#b9e3b0", "rail": "#f3b6b0"}
CASE_COLOURS = ("tab:blue", "tab:orange", "tab:green", "tab:purple", "tab:brown")
MARKS = {"as_printed": ("eq 7-9 as printed", "tab:blue", "-."),
         "paper_case": ("paper case", "tab:red", "--"),
         "table1": ("Table 1 (+11.7)", "0.4", ":")}


def _series(rows, rail, shunt):
    sel = sorted((r for r in rows if r["rail_model"] == rail and r["shunt"] == shunt),
                 key=lambda r: r["slope"])
    return (np.array([r["slope"] for r in sel]), np.array([r["sigma_max_per_s"] for r in sel]),
            [r["regime"] for r in sel])


def _spans(x, regimes):
    """Contiguous (x0, x1, regime) spans, cut half-way between grid points."""
    edges = np.concatenate([[x[0]], 0.5 * (x[1:] + x[:-1]), [x[-1]]])
    out, start = [], 0
    for i in range(1, len(x) + 1):
        if i == len(x) or regimes[i] != regimes[start]:
            out.append((edges[start], edges[i], regimes[start]))
            start = i
    return out


def figure(map_json: str | Path, path: str | Path) -> Path:
    """Draw Fig 24 from the map file."""
    data = read_json(map_json)
    rows, marks = data["rows"], data["marks"]
    rails = [r for r in ("head_roll", "bending_only", "rigid") if any(
        x["rail_model"] == r for x in rows)]
    shunts = list(dict.fromkeys(r["shunt"] for r in rows))
    cases = [s.split(":")[0] for s in shunts if s != "none"]
    cases = list(dict.fromkeys(cases))
    colour = {c: CASE_COLOURS[i % len(CASE_COLOURS)] for i, c in enumerate(cases)}
    fig, ax = plt.subplots(2, len(rails), figsize=(4.2 * len(rails), 7.6), sharex=True,
                           gridspec_kw={"height_ratios": [3, 2]}, squeeze=False)
    for j, rail in enumerate(rails):
        top, bot = ax[0, j], ax[1, j]
        x, s, reg = _series(rows, rail, "none")
        for x0, x1, g in _spans(x, reg):
            top.axvspan(x0, x1, color=COLOURS[g], lw=0, zorder=0)
        top.plot(x, s, "k", lw=2.0, label="no shunt", zorder=3)
        for shunt in shunts:
            if shunt == "none":
                continue
            case, kind = shunt.split(":")
            xs, ss, _ = _series(rows, rail, shunt)
            top.plot(xs, ss, color=colour[case], lw=1.1, ls="-" if kind == "added" else "--",
                     zorder=2)
        top.axhline(0.0, color="0.3", lw=0.8)
        top.set_yscale("symlog", linthresh=10.0)
        top.set_title(f"{rail.replace('_', ' ')} rail")
        top.grid(alpha=0.3, which="both")
        for i, shunt in enumerate(shunts):
            xs, _, rg = _series(rows, rail, shunt)
            for x0, x1, g in _spans(xs, rg):
                bot.fill_between([x0, x1], i - 0.45, i + 0.45, color=COLOURS[g], lw=0,
                                 edgecolor="none")
            bot.axhline(i + 0.5, color="0.85", lw=0.5)
        bot.set_yticks(range(len(shunts)))
        bot.set_yticklabels([s.replace(":added", " (added ζ)").replace(":coupled", " (circuits)")
                             for s in shunts] if j == 0 else [], fontsize=7)
        bot.set_ylim(len(shunts) - 0.5, -0.5)
        bot.set_xlabel("friction slope dμ2/dγ at γ2 (-)")
        for a in (top, bot):
            for key, (_lab, col, ls) in MARKS.items():
                if key in marks:
                    a.axvline(marks[key], color=col, ls=ls, lw=1.2, zorder=4)
        bot.set_xlim(x.min(), x.max())
    ax[0, 0].set_ylabel("growth rate of the fastest root σ (1/s)")
    handles = [plt.Line2D([], [], color="k", lw=2, label="no shunt")]
    handles += [plt.Line2D([], [], color=colour[c], lw=1.1, label=c) for c in cases]
    handles += [plt.Line2D([], [], color="0.3", lw=1.1, ls="-", label="added damping (paper)"),
                plt.Line2D([], [], color="0.3", lw=1.1, ls="--", label="circuits as states")]
    handles += [plt.Line2D([], [], color=col, ls=ls, lw=1.2, label=lab)
                for lab, col, ls in MARKS.values()]
    handles += [Patch(facecolor=COLOURS[g], edgecolor="0.5", label=f"{g}-led" if g != "stable"
                      else "stable") for g in ("wheel", "rail", "stable")]
    fig.legend(handles=handles, loc="lower center", ncol=6, fontsize=7.5, frameon=False)
    fig.suptitle("Fig 24: squeal regimes at Table 1's state: growth rate of the fastest root "
                 "(top) and its regime per shunt state (bottom)", fontsize=10)
    fig.tight_layout(rect=(0, 0.08, 1, 0.96))
    return figures.save(fig, path)


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Options of ``python -m pipeline squeal fig24``."""
    p.add_argument("--map", required=True, help="results/regimes/map.json")
    p.add_argument("--out", required=True, help="the PNG to write")


def main(args: argparse.Namespace) -> None:
    """Draw Fig 24 from the map."""
    figure(args.map, args.out)
