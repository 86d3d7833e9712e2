"""Figure plumbing shared by every figure module: one style, atomic saving.

Figure modules (``pipeline/<stage>/fig*.py``) read results from disk and call
:func:`new` and :func:`save`; nothing here computes physics.

Style: sizes follow the widths journals print (Elsevier's artwork guidelines:
single column 90 mm, double column 190 mm); fonts 8-9 pt at that size; titles
read "Fig N: what is shown" (:func:`title`); legends go outside the data
(:func:`legend_outside`) or where the caller states there is no data.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from pipeline.core.io import atomic_path  # noqa: E402

MM = 1.0 / 25.4  # inch per millimetre
WIDTH_IN = {"single": 90 * MM, "wide": 140 * MM, "double": 190 * MM}
DPI = 200

STYLE = {
    "font.size": 8,
    "axes.titlesize": 8,
    "axes.labelsize": 8,
    "xtick.labelsize": 7,
    "ytick.labelsize": 7,
    "legend.fontsize": 7,
    "figure.titlesize": 9,
    "lines.linewidth": 1.0,
    "axes.grid": True,
    "grid.alpha": 0.3,
    "savefig.dpi": DPI,
}


def new(nrows: int = 1, ncols: int = 1, *, width: str = "double", height_mm: float = 80.0, **kw):
    """Return (fig, axes) in the shared style; width is single, wide or double (column)."""
    if width not in WIDTH_IN:
        raise ValueError(f"width = {width!r}; use one of {sorted(WIDTH_IN)}")
    plt.rcParams.update(STYLE)
    return plt.subplots(nrows, ncols, figsize=(WIDTH_IN[width], height_mm * MM),
                        constrained_layout=True, **kw)


def title(fig, number: str, text: str) -> None:
    """Set the figure title "Fig <number>: <text>"."""
    fig.suptitle(f"Fig {number}: {text}")


def legend_outside(ax, **kw):
    """Place the legend to the right of the axes, outside the data."""
    return ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, **kw)


def save(fig, path: str | Path) -> Path:
    """Write fig as PNG atomically (a temporary file, then a rename) and close it."""
    path = Path(path)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=DPI, format="png")
    plt.close(fig)
    return path
