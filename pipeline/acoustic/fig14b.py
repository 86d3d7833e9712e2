"""Fig 14b: SPL in third-octave bands at the 1 m point, with the axial (m, 0) modes marked.

Reads the spectrum written by ``acoustic run`` (spectrum_1m.npz: band_fc_hz,
band_fm_hz, L_db, LA_db, spl_db, point_m, t_s) and the modes (modes.npz: f_hz,
m_nd, n_nc, family) for the labels; recomputes nothing. Bands without energy
(−inf dB) are drawn at the axis floor. Output: the PNG ``--out``.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from pipeline.acoustic import bands
from pipeline.core import figures
from pipeline.core.io import read_npz

M_MAX = 6  # the (m, 0) modes marked: m <= 6


def _label(modes: dict, i: int) -> str:
    return f"({int(modes['m_nd'][i])},{int(modes['n_nc'][i])})"


def mode_labels(modes: dict, band_fm_hz: np.ndarray) -> dict[int, list[str]]:
    """Bar index -> labels of the axial (m, 0) modes (m <= 6, each once) in that band."""
    fam = np.asarray(modes["family"]).astype(str)
    band_of = bands.band_index(band_fm_hz)
    labels: dict[int, list[str]] = {}
    seen: set[str] = set()
    for i in np.nonzero((fam == "axial") & (np.asarray(modes["n_nc"]) == 0))[0]:
        if int(modes["m_nd"][i]) > M_MAX or _label(modes, i) in seen:
            continue  # each label once: the lowest mode that carries it
        seen.add(_label(modes, i))
        hit = np.nonzero(band_of == bands.band_index(float(modes["f_hz"][i])))[0]
        if hit.size:
            labels.setdefault(int(hit[0]), []).append(_label(modes, i))
    return labels


def figure(spec: dict, modes: dict, path: str | Path) -> Path:
    """Draw Fig 14b from the spectrum and the modes."""
    fc = spec["band_fc_hz"]
    fig, ax = figures.new(1, 1, width="double", height_mm=110.0)
    xs = np.arange(fc.size)
    finite = np.isfinite(spec["L_db"])
    top = float(np.max(spec["L_db"][finite])) if np.any(finite) else 100.0
    floor = max(0.0, top - 80)

    def shown(L):  # bands without energy (−inf dB) drawn at the axis floor
        return np.where(np.isfinite(L), L, floor)

    ax.bar(xs - 0.2, shown(spec["L_db"]), width=0.4, color="0.3", label="Z (unweighted)")
    ax.bar(xs + 0.2, shown(spec["LA_db"]), width=0.4, color="tab:orange",
           label="A-weighted (IEC 61672-1)")
    ax.set_xticks(xs)
    ax.set_xticklabels([f"{f:g}" for f in fc], rotation=90)
    ax.set_xlabel("third-octave band, nominal midband frequency (Hz)")
    ax.set_ylabel("SPL (dB re 20 µPa)")
    ax.set_ylim(floor, top + 18)
    ax.grid(axis="x", visible=False)
    for k, labs in mode_labels(modes, spec["band_fm_hz"]).items():
        ax.annotate(" ".join(labs), (k, top + 1.5), ha="center", va="bottom", fontsize=7,
                    color="tab:blue", rotation=90)
    pt = spec["point_m"]
    la = spec["LA_db"][np.isfinite(spec["LA_db"])]
    overall_a = f", {bands.sum_levels_db(la):.1f} dB(A)" if la.size else ""
    figures.title(fig, "14b", f"SPL in third-octave bands at X = ({pt[0]:.2f}, {pt[1]:.2f}, "
                  f"{pt[2]:.2f}) m, {spec['t_s'][0]:.2f}-{spec['t_s'][-1]:.2f} s\noverall "
                  f"{float(spec['spl_db']):.1f} dB unweighted{overall_a}; blue: the bands of "
                  "the axial (m,0) modes")
    figures.legend_outside(ax)
    return figures.save(fig, path)


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Options of ``python -m pipeline acoustic fig14b``."""
    p.add_argument("--spectrum", required=True, help="results/acoustic/baseline/spectrum_1m.npz")
    p.add_argument("--modes", required=True, help="results/modal/modes.npz (mode labels)")
    p.add_argument("--out", required=True, help="the PNG to write")


def main(args: argparse.Namespace) -> None:
    """Draw Fig 14b."""
    spec, _ = read_npz(args.spectrum)
    modes, _ = read_npz(args.modes)
    figure(spec, modes, args.out)
