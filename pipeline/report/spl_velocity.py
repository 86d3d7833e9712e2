"""Paper Figs 16 and 18: (a) third-octave SPL at 1 m, (b) the wheel's lateral velocity.

One drawing for both figures; they differ in the scenarios shown (the paper's
grouping, §4.2: Fig 16 the RL shunts tuned to one mode, Fig 18 the R shunt and
the multimode RL shunts). Reads squeal/<s>/contact.npz and
acoustic/<s>/spectrum_1m.npz of each scenario; output: one PNG.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from pipeline.core import figures
from pipeline.report import scenario_figure
from pipeline.report.scenario_data import LABELS


def figure(path: str | Path, number: str, names, data: dict, f_modes: dict[str, float],
           what: str) -> Path:
    """Draw Fig ``number`` for the scenarios ``names``."""
    responses, bands = data["responses"], data["bands"]
    fig, (a, b) = figures.new(1, 2, width="double", height_mm=85.0)
    for s in names:
        if s in bands:
            fc, L = bands[s]
            a.semilogx(fc, L, "o-", ms=3, label=LABELS.get(s, s))
    scenario_figure.mark_modes(a, f_modes)
    for lab, f in f_modes.items():
        a.text(f, a.get_ylim()[1] if a.lines else 1, f" ({lab.replace('_', ',')})", fontsize=7,
               va="top", color="0.4")
    a.set(xlabel="third-octave band centre frequency (Hz)", ylabel="SPL at 1 m (dB re 20 µPa)",
          title="(a) sound pressure level" + ("" if bands else ": acoustics not available"))
    a.grid(True, which="both", alpha=0.3)
    for s in names:
        if s in responses:
            r = responses[s]
            b.plot(r["t_s"], r["v_wheel"][:, 0], lw=0.6, label=LABELS.get(s, s))
    b.set(xlabel="time (s)", ylabel="wheel lateral velocity at contact (m/s)",
          title="(b) wheel lateral velocity")
    src = b if b.lines else a
    if src.lines:
        fig.legend(*src.get_legend_handles_labels(), loc="outside lower center", ncol=len(names),
                   frameon=False)
    figures.title(fig, number, f"{what}: SPL at 1 m (a) and the wheel's lateral velocity (b)")
    return figures.save(fig, path)


def draw(args: argparse.Namespace, number: str, names, what: str) -> Path:
    """Read the inputs named by ``args`` and draw the figure."""
    data, f_modes = scenario_figure.inputs(args, names, ("responses", "bands"))
    return figure(args.out, number, names, data, f_modes, what)
