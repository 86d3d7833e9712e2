"""Richardson extrapolation of a mesh-convergence sequence: observed order and limit.

Card
----
For f(h) = f∞ + C h^p on three meshes (Roache, Verification and Validation in
Computational Science and Engineering, 1998, §5.4). Used by the axisymmetric
and 3D convergence studies here and by the piezo stage's convergence study.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np


def richardson(f: Sequence[float], h: Sequence[float]) -> tuple[float, float]:
    """Return (observed order p, extrapolated value) from the three finest (h descending).

    p = ln((f₁ − f₂)/(f₂ − f₃)) / ln(r) for a constant ratio r = h₁/h₂ = h₂/h₃
    (Roache, Verification and Validation in Computational Science and
    Engineering, 1998, §5.4); f∞ = f₃ + (f₃ − f₂)/(r^p − 1). Non-constant
    ratios are handled by solving the same three-term model by bisection.
    """
    f1, f2, f3 = f[-3:]
    h1, h2, h3 = h[-3:]
    d12, d23 = f1 - f2, f2 - f3
    if d23 == 0 or d12 / d23 <= 0:
        return float("nan"), float(f3)

    def g(p):  # (f1 - f2)/(f2 - f3) as a function of p for f = f∞ + c h^p
        return (h1**p - h2**p) / (h2**p - h3**p) - d12 / d23

    lo, hi = 0.05, 20.0
    if g(lo) * g(hi) > 0:
        return float("nan"), float(f3)
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if g(lo) * g(mid) <= 0:
            hi = mid
        else:
            lo = mid
    p = 0.5 * (lo + hi)
    c = d23 / (h2**p - h3**p)
    return float(p), float(f3 - c * h3**p)


def observed_order(h: np.ndarray, f: np.ndarray) -> tuple[float, float]:
    """Return (p, f∞) of f(h) = f∞ + C h^p through the three finest points (Richardson).

    h is the bulk element size of a geometrically similar mesh family (every
    size ∝ h, :func:`geometry.wheel.build_solid` with ``similar``); the sizes
    need not be in a constant ratio. Computed by :func:`richardson`
    (Roache 1998, §5.4); (NaN, NaN) if the differences do not have one sign
    (not in the asymptotic range).
    """
    o = np.argsort(h)[::-1]  # coarse to fine
    p, finf = richardson(np.asarray(f)[o], np.asarray(h)[o])
    return (p, finf) if math.isfinite(p) else (float("nan"), float("nan"))
