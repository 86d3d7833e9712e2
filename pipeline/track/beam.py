"""Timoshenko beam: the element, and the closed forms that verify the track models.

Card
----
* :class:`Beam`: EI (N m²), κGA (N), ρA (kg/m), ρI (kg m) of one Timoshenko beam.
* :func:`timoshenko_element`: stiffness, consistent mass and Winkler foundation
  matrices of one element with interdependent interpolation (Friedman &
  Kosmatka, Computers & Structures 47 (1993) 473-481), exact for the static
  homogeneous beam.
* :func:`winkler_timoshenko_receptance`, :func:`winkler_timoshenko_wavenumbers`:
  the infinite Timoshenko beam on a continuous Winkler foundation (Thompson,
  Railway Noise and Vibration, 2009, §3.2; Grassie et al., J. Mech. Eng. Sci. 24
  (1982) 77-90), the closed form the periodic track solver is checked against.
* :func:`pinned_pinned_frequency`: natural frequencies of a simply supported
  Timoshenko beam (Timoshenko 1921), the pinned-pinned frequency of a bay.

Inputs and outputs: SI floats and arrays; no files.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Beam:
    """Timoshenko beam: EI (N m²), κGA (N), ρA (kg/m), ρI (kg m)."""

    EI: float
    kGA: float
    rhoA: float
    rhoI: float


def _shape(xi: np.ndarray, L: float, Phi: float):
    """Interdependent-interpolation Timoshenko element shape functions.

    Friedman & Kosmatka, Computers & Structures 47 (1993) 473-481; exact for
    the static homogeneous beam. DOFs (w1, ψ1, w2, ψ2), Φ = 12EI/(κGA L²).
    Returns N_w, dN_w/dx, N_ψ, dN_ψ/dx, each (4, len(xi)).
    """
    mu = 1.0 / (1.0 + Phi)
    x1, x2, x3 = xi, xi**2, xi**3
    Nw = mu * np.array([2 * x3 - 3 * x2 - Phi * x1 + 1 + Phi,
                        L * (x3 - (2 + Phi / 2) * x2 + (1 + Phi / 2) * x1),
                        -(2 * x3 - 3 * x2 - Phi * x1),
                        L * (x3 - (1 - Phi / 2) * x2 - (Phi / 2) * x1)])
    dNw = mu / L * np.array([6 * x2 - 6 * x1 - Phi,
                             L * (3 * x2 - (4 + Phi) * x1 + 1 + Phi / 2),
                             -(6 * x2 - 6 * x1 - Phi),
                             L * (3 * x2 - (2 - Phi) * x1 - Phi / 2)])
    Np = mu * np.array([6 / L * (x2 - x1), 3 * x2 - (4 + Phi) * x1 + 1 + Phi,
                        -6 / L * (x2 - x1), 3 * x2 - (2 - Phi) * x1])
    dNp = mu / L * np.array([6 / L * (2 * x1 - 1), 6 * x1 - (4 + Phi),
                             -6 / L * (2 * x1 - 1), 6 * x1 - (2 - Phi)])
    return Nw, dNw, Np, dNp


def timoshenko_element(b: Beam, L: float, kf: complex = 0.0):
    """Element stiffness K, consistent mass M and foundation matrix (4×4) by 5-point Gauss.

    Strain energy ½∫[EI ψ'² + κGA (w' − ψ)²] dx, kinetic ½∫[ρA ẇ² + ρI ψ̇²] dx,
    Winkler foundation ½∫ k_f w² dx (k_f in N/m per m).
    """
    g, wg = np.polynomial.legendre.leggauss(5)
    xi, wq = (g + 1) / 2, wg / 2 * L
    Phi = 12 * b.EI / (b.kGA * L**2)
    Nw, dNw, Np, dNp = _shape(xi, L, Phi)
    gam = dNw - Np
    K = b.EI * (dNp * wq) @ dNp.T + b.kGA * (gam * wq) @ gam.T
    M = b.rhoA * (Nw * wq) @ Nw.T + b.rhoI * (Np * wq) @ Np.T
    F = kf * (Nw * wq) @ Nw.T
    return K, M, F


def winkler_timoshenko_receptance(omega, b: Beam, kf: complex) -> np.ndarray:
    """Point receptance (m/N) of an infinite Timoshenko beam on a Winkler foundation.

    Closed form (Thompson 2009 §3.2; Grassie et al. 1982): with s = κGA and
    e^{λx} waves, (sλ² − k')(EIλ² − s + ρIω²) + s²λ² = 0, k' = k_f − ρAω², a
    quadratic in λ²; for x > 0 take the two roots with Re λ < 0; ψ_j =
    (sλ_j² − k')/(sλ_j) w_j; symmetry and the shear jump give Σψ_j = 0,
    Σ λ_j w_j = −F/(2s). Needs a damped foundation (Im k_f ≠ 0) for an
    unambiguous root choice.
    """
    omega = np.atleast_1d(np.asarray(omega, dtype=float))
    out = np.empty(omega.shape, dtype=complex)
    s = b.kGA
    for i, w in enumerate(omega):
        kp = kf - b.rhoA * w**2
        c4 = b.EI * s
        c2 = s * b.rhoI * w**2 - kp * b.EI
        c0 = -kp * (b.rhoI * w**2 - s)
        lam2 = np.roots([c4, c2, c0]).astype(complex)
        lam = -np.sqrt(lam2)
        lam = np.where(lam.real > 0, -lam, lam)
        ratio = (s * lam**2 - kp) / (s * lam)          # ψ_j / w_j
        Amat = np.array([ratio, lam])
        wj = np.linalg.solve(Amat, np.array([0.0, -1.0 / (2 * s)]))
        out[i] = wj.sum()
    return out


def winkler_timoshenko_wavenumbers(omega: float, b: Beam, kf: complex) -> np.ndarray:
    """Return the two decaying roots λ (1/m, Re λ < 0) of the Winkler-Timoshenko dispersion."""
    kp = kf - b.rhoA * omega**2
    s = b.kGA
    lam2 = np.roots([b.EI * s, s * b.rhoI * omega**2 - kp * b.EI,
                     -kp * (b.rhoI * omega**2 - s)]).astype(complex)
    lam = -np.sqrt(lam2)
    return np.where(lam.real > 0, -lam, lam)


def pinned_pinned_frequency(L: float, b: Beam, n: int = 1) -> float:
    """n-th natural frequency (Hz) of a simply supported Timoshenko beam of span L.

    Timoshenko (1921): with k = nπ/L,
    ρAρI ω⁴ − ω²[ρA(EIk² + s) + ρI s k²] + EI s k⁴ = 0, lower root
    (s = κGA). Euler-Bernoulli limit ω = k² √(EI/ρA).
    """
    k = n * np.pi / L
    s = b.kGA
    a2, a1, a0 = b.rhoA * b.rhoI, -(b.rhoA * (b.EI * k**2 + s) + b.rhoI * s * k**2), b.EI * s * k**4
    w2 = 2 * a0 / (-a1 + np.sqrt(a1**2 - 4 * a2 * a0))   # the lower root, without cancellation
    return float(np.sqrt(w2) / (2 * np.pi))
