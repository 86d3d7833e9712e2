"""Eq 1 modal damping of the bare wheel: one home for ζ(n, family).

Card
----
Eq 1 of the paper gives the wheel's damping by the number of nodal circles n:
η = 1e-3 (n = 0), 1e-2 (n = 1), 1e-4 (n ≥ 2), after its ref. [35]. It is read
as the modal damping ratio ζ (the factor that multiplies 2ω_r in the modal
equation), not as a loss factor 2ζ: the paper uses it that way in its modal
superposition. Eq 1 is stated for every wheel mode by its nodal circles, so
radial and circumferential modes get it through their n too (no source gives
them separately). Axle modes (bending, torsion or axial motion of the axle,
n undefined = −1) get 1e-2, like the n = 1 modes that the axle and hub
dominate; rigid-body modes get 0.

Input: the label (n, family) of a mode (pipeline.modal.classify). Output: ζ.
Used by the axisymmetric and the 3D models, the piezo stage and the scenarios.
"""

from __future__ import annotations

import numpy as np

ZETA_EQ1 = {0: 1e-3, 1: 1e-2}  # eq 1 (η read as ζ) for n = 0 and n = 1
ZETA_EQ1_HIGH = 1e-4  # eq 1, n >= 2
ZETA_AXLE = 1e-2  # axle modes (n undefined), as n = 1


def damping_ratio(n: int, family: str) -> float:
    """Return ζ of a mode with ``n`` nodal circles of ``family`` (eq 1; module card)."""
    if family == "rigid":
        return 0.0
    if family == "axle" or n < 0:
        return ZETA_AXLE
    return ZETA_EQ1.get(n, ZETA_EQ1_HIGH)


def damping_ratios(n_nc, family) -> np.ndarray:
    """Return ζ of every mode, given their nodal circles and families (eq 1; module card)."""
    return np.array([damping_ratio(int(n), str(f)) for n, f in zip(n_nc, family, strict=True)])
