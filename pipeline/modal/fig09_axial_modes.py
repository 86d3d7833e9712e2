"""Action ``modal fig09``: Fig 9, the axial modes (m, 0) of wheel 1 as revolved 3D surfaces.

Card
----
Reads ``modes.npz`` (pipeline.modal.run: the radiating surface samples
``surf_r``, ``surf_y``, ``surf_normal`` and the mode values ``surf_u``) and
draws, for m = 0..5, the lowest axial (m, 0) mode of wheel 1
(pipeline.modal.modeset.pick_axial) revolved about the axle: u_r = U cos mθ,
u_θ = V sin mθ, u_y = W cos mθ, deformation exaggerated (largest displacement
50 mm), coloured by the lateral displacement u₂. Only the faces seen from the
field side and the tread are drawn: matplotlib's 3D renderer does not sort
hidden surfaces. Recomputes nothing.
"""

from __future__ import annotations

import argparse
from collections.abc import Mapping

import numpy as np
from matplotlib import cm

from pipeline.core import figures
from pipeline.core.io import read_npz
from pipeline.modal.modeset import pick_axial


def _visible_runs(modes: Mapping[str, np.ndarray]) -> list[np.ndarray]:
    """Contiguous runs of surface samples facing the field side (n_y > 0) or the tread."""
    keep = np.flatnonzero((modes["surf_normal"][:, 1] > 0.2) | (modes["surf_normal"][:, 0] > 0.9))
    runs = np.split(keep, np.flatnonzero(np.diff(keep) > 1) + 1)
    return [np.concatenate([[k[0] - 1] if k[0] > 0 else [], k]).astype(int) for k in runs]


def _draw_mode(ax, modes: Mapping[str, np.ndarray], i: int, m: int, runs, th) -> None:
    """Draw mode ``i`` (harmonic m) revolved about the axle on the 3D axes ``ax``."""
    r, y = modes["surf_r"], modes["surf_y"]
    u = modes["surf_u"][i]
    scale = 0.05 / max(np.abs(u).max(), 1e-30)  # largest displacement drawn as 50 mm
    vmax = np.abs(u[:, 2]).max()
    for seg_ in runs:
        rr, yy = r[seg_][:, None], y[seg_][:, None]
        ur, ut, uy = (u[seg_, c][:, None] for c in range(3))
        c, s = np.cos(m * th)[None, :], np.sin(m * th)[None, :]
        st, ct = np.sin(th)[None, :], np.cos(th)[None, :]
        urad, utan, uax = ur * c, ut * s, uy * c
        X1 = rr * st + scale * (urad * st + utan * ct)
        X3 = rr * ct + scale * (urad * ct - utan * st)
        X2 = yy + scale * uax + 0 * th[None, :]
        col = cm.coolwarm(0.5 + 0.5 * (uax / vmax))
        ax.plot_surface(X1, X2, -X3, facecolors=col, rstride=1, cstride=1,
                        linewidth=0, antialiased=False, shade=False)
    lim = 1.12 * r.max()
    ax.set_xlim(-lim, lim)
    ax.set_zlim(-lim, lim)
    ax.set_ylim(-0.4 * lim, 0.4 * lim)
    ax.set_box_aspect((1, 0.4, 1))
    ax.view_init(elev=15, azim=-70)


def figure(modes: Mapping[str, np.ndarray], path, m_list=range(6)) -> None:
    """Draw Fig 9 from the arrays of modes.npz into ``path``."""
    runs = _visible_runs(modes)
    th = np.linspace(0, 2 * np.pi, 121)
    fig, axes = figures.new(2, 3, width="double", height_mm=130,
                            subplot_kw={"projection": "3d"})
    for ax, m in zip(axes.ravel(), m_list, strict=False):
        ax.set_axis_off()
        i = pick_axial(modes, m)
        if i is None:
            ax.set_title(f"({m},0): not found below the cut")
            continue
        _draw_mode(ax, modes, i, m, runs, th)
        ax.set_title(f"mode ({m},0): {modes['f_hz'][i]:.1f} Hz")
    figures.title(fig, "9", "axial modes (m, 0) of the free wheelset, wheel 1 (axisymmetric FE, "
                  "P2)\ncolour: lateral displacement u₂ (red +, blue −), deformation exaggerated")
    figures.save(fig, path)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``modal fig09``."""
    parser.add_argument("--modes", default="results/modal/modes.npz", help="modes.npz to draw")
    parser.add_argument("--out", default="results/figures/fig09_axial_modes.png",
                        help="output PNG file")


def main(args: argparse.Namespace) -> None:
    """Run ``modal fig09``."""
    modes, _ = read_npz(args.modes)
    figure(modes, args.out)
