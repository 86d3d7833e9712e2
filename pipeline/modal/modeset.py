"""Questions asked of a modes.npz: which mode is (m, 0) axial, the contact-point mobility.

Card
----
:func:`pick_axial` picks the lowest axial (m, n) mode of wheel 1 (for a
wheelset, among the modes whose energy lies mostly in wheel 1);
:func:`mobility` is the modal sum of the contact-point mobility with the eq 1
damping stored in the file. Input: the arrays of a modes.npz
(pipeline.core.contracts). Used by Figs 9 and 10.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np


def mobility(f_hz: np.ndarray, modes: Mapping[str, np.ndarray], a: int, b: int) -> np.ndarray:
    """Return the point/transfer mobility Y_ab(f) = v_a/F_b (m/(N s)) at the contact point.

    Y(ω) = iω Σ_r φ_a,r φ_b,r / (ω_r² − ω² + 2i ζ_r ω_r ω), modal superposition
    with mass-normalised modes (e.g. Ewins, Modal Testing, 2nd ed., §2.7) and
    eq 1 damping (ζ_r from modes.npz); a, b ∈ {0: direction 2, 1: direction 3}.
    Rigid modes (ω_r = 0) contribute their mass line.
    """
    w = 2 * np.pi * np.asarray(f_hz, float)[:, None]
    wr = 2 * np.pi * modes["f_hz"][None, :]
    z = modes["zeta"][None, :]
    num = (modes["phi_contact"][:, a] * modes["phi_contact"][:, b])[None, :]
    return 1j * w[:, 0] * np.sum(num / (wr**2 - w**2 + 2j * z * wr * w), axis=1)


def pick_axial(modes: Mapping[str, np.ndarray], m: int, n: int = 0) -> int | None:
    """Return the index of the lowest axial (m, n) mode of wheel 1, or None."""
    sel = np.flatnonzero((modes["m_nd"] == m) & (modes["n_nc"] == n)
                         & (modes["family"] == "axial"))
    if sel.size == 0:
        return None
    share = modes.get("wheel1_share", np.ones(modes["f_hz"].size))[sel]
    best = sel[share >= share.max() - 0.05]
    return int(best[np.argmin(modes["f_hz"][best])])
