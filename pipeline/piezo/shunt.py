"""Piezoelectric shunt design and shunted responses (paper §2.6.1, eq 13-17; eq 3).

Single-mode model (Hagood & von Flotow, J. Sound Vib. 146(2) 1991 243-268;
pipeline.piezo.fe eq 3 with one mode and one circuit): modal coordinate q,
circuit voltage V, charge Q, shunt impedance Z(ω) (Ω),

    q̈ + ω_E² q − θ V = f,     Q = C V + θ q,     V = −jω Z Q,

so that, with the generalised coupling K² = θ²/(C ω_E²) = (ω_D² − ω_E²)/ω_E²
(eq 16), the receptance is

    H(ω) = q/f = 1 / (ω_E² − ω² + ω_E² K² · jωZC / (1 + jωZC)).      (S1)

Short circuit Z = 0 gives ω_E, open circuit Z = ∞ gives ω_D = ω_E √(1 + K²).

R shunt. Every curve |H(ω; R)| passes through the fixed point where the short-
and open-circuit curves cross, ω*² = ω_E² (1 + K²/2), with |H| ω_E² = 2/K²; the
optimum R puts the maximum there: R C ω* = 1 (derived from (S1); checked
numerically in tests/test_shunt.py), so the optimal peak is 2/K² × static.
Hagood & von Flotow's form is R = √(1 − k²)/(C ω) with the modal coupling
k² = K²/(1 + K²) (= 1/(C ω_D) at ω = ω_E); the paper's eq 13 uses the material
k31 and the target frequency; its printed frequency is read as in Hz, times 2π
(so that ω is in rad/s).

RL shunt (resonant). Electrical frequency ω_e = 1/√(L C), tuning δ = ω_e/ω_E,
damping r = R C ω_E. Hagood & von Flotow: δ_opt = √(1 + K²),
r_opt = √2 K/(1 + K²) (equal-height fixed points, Den Hartog-like); the
paper's eq 15 prints δ = 1 + K², r = 2 √(K²/(1 + K²)³). In both,
eq 14 with its misprint corrected: R = r/(C ω_E),
L = 1/(C (δ ω_E)²).

Added damping. Eq 17 (half-power bandwidth): ζ = (ω_2 − ω_1)/(2 ω_n), ω_n the
frequency of the maximum, ω_1, ω_2 where |H| = max/√2 (ill-defined for two
peaks: we take the outermost crossings of the connected band around the
maximum). Peak form: ζ_eq = 1/(2 max|H/H_static|).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from pipeline.core.errors import ParameterError


def K2_from_frequencies(f_open: float, f_short: float) -> float:
    """Return the generalised coupling K² = (ω_D² − ω_E²)/ω_E² (eq 16); any frequency unit."""
    return (f_open**2 - f_short**2) / f_short**2


def _positive(name: str, value: float) -> float:
    v = float(value)
    if not np.isfinite(v) or v <= 0:
        raise ParameterError(f"{name} = {value!r} must be positive")
    return v


def R_shunt_paper(C: float, f_hz: float, k31_sq: float) -> float:
    """Paper eq 13: R = √(1 − k31²)/(C^S 2π f) (Ω); k31² the material coupling."""
    C, f_hz = _positive("C_F", C), _positive("f_hz", f_hz)
    return np.sqrt(1.0 - k31_sq) / (C * 2 * np.pi * f_hz)


def R_shunt_hvf(C: float, omega_E: float, K2: float) -> float:
    """Hagood & von Flotow: R = √(1 − k²)/(C ω_E), k² = K²/(1 + K²) (Ω)."""
    C, omega_E = _positive("C_F", C), _positive("omega_E", omega_E)
    k2 = K2 / (1.0 + K2)
    return np.sqrt(1.0 - k2) / (C * omega_E)


def R_shunt_exact(C: float, omega_E: float, K2: float) -> float:
    """Single-mode optimum of (S1): R C ω* = 1, ω* = ω_E √(1 + K²/2) (Ω)."""
    C, omega_E = _positive("C_F", C), _positive("omega_E", omega_E)
    return 1.0 / (C * omega_E * np.sqrt(1.0 + K2 / 2))


def RL_tuning(K2: float, variant: str = "hvf") -> tuple[float, float]:
    """Return (δ_opt, r_opt) of eq 15: ``hvf`` (Hagood & von Flotow) or ``paper`` (as printed)."""
    K2 = _positive("K2", K2)
    if variant == "hvf":
        return np.sqrt(1.0 + K2), np.sqrt(2.0 * K2) / (1.0 + K2)
    if variant == "paper":
        return 1.0 + K2, 2.0 * np.sqrt(K2 / (1.0 + K2) ** 3)
    raise ParameterError(f"RL tuning variant {variant!r} must be 'hvf' or 'paper'")


def RL_shunt(C: float, omega_E: float, K2: float, variant: str = "hvf") -> tuple[float, float]:
    """Return (R (Ω), L (H)) by eq 14 corrected: R = r/(C ω_E), L = 1/(C (δ ω_E)²)."""
    C, omega_E = _positive("C_F", C), _positive("omega_E", omega_E)
    delta, r = RL_tuning(K2, variant)
    return r / (C * omega_E), 1.0 / (C * (delta * omega_E) ** 2)


def admittance(R: float | np.ndarray, L: float | np.ndarray | None = None) -> Callable:
    """Return ω ↦ Y = 1/(R + jωL) (S) per circuit; R, L > 0 (L omitted or 0: R shunt).

    ``np.inf`` for R means open circuit (Y = 0).
    """
    R = np.atleast_1d(np.asarray(R, dtype=float))
    L = np.zeros_like(R) if L is None else np.asarray(L, dtype=float) * np.ones_like(R)
    if np.any(~(R > 0)):
        raise ParameterError(f"shunt resistance R = {R[~(R > 0)][0]} Ω must be positive")
    if np.any(~(L >= 0)) or np.any(~np.isfinite(L)):
        raise ParameterError(f"shunt inductance L = {L[~(L >= 0)][0]} H must be positive")

    def Y(w):
        Z = R + 1j * w * L
        return np.where(np.isinf(R), 0.0, 1.0 / np.where(np.isinf(R), 1.0, Z))

    return Y


def single_mode_receptance(omega: np.ndarray, omega_E: float, K2: float, Z,
                           zeta: float = 0.0, C: float = 1.0) -> np.ndarray:
    """Return H(ω) of (S1) (per unit modal mass: m/N · kg), with structural viscous ζ.

    ``Z`` is a callable ω ↦ impedance (Ω) or a constant; C the capacitance (F)
    the impedance is referred to.
    """
    omega = np.asarray(omega, dtype=float)
    z = np.asarray(Z(omega) if callable(Z) else Z * np.ones_like(omega), dtype=complex)
    jwzc = 1j * omega * z * C
    elec = np.where(np.isinf(z.real), 1.0 + 0j, jwzc / np.where(np.isinf(z.real), 1.0, 1.0 + jwzc))
    return 1.0 / (omega_E**2 - omega**2 + 2j * zeta * omega_E * omega + omega_E**2 * K2 * elec)


def half_power_damping(omega: np.ndarray, H: np.ndarray) -> tuple[float, float, float, float]:
    """Eq 17 on a sampled response: return (ζ, ω_1, ω_2, ω_n).

    ω_n: the frequency of max|H|; ω_1, ω_2: the crossings of max/√2 bounding
    the connected band above that level around ω_n (linear interpolation).
    Raises if the band reaches the ends of the sampled range.
    """
    a = np.abs(H)
    n = int(np.argmax(a))
    level = a[n] / np.sqrt(2.0)
    lo = n
    while lo > 0 and a[lo - 1] >= level:
        lo -= 1
    hi = n
    while hi < len(a) - 1 and a[hi + 1] >= level:
        hi += 1
    if lo == 0 or hi == len(a) - 1:
        raise ValueError("half-power band not contained in the frequency range; widen it")
    w1 = np.interp(level, [a[lo - 1], a[lo]], [omega[lo - 1], omega[lo]])
    w2 = np.interp(level, [a[hi + 1], a[hi]], [omega[hi + 1], omega[hi]])
    return (w2 - w1) / (2 * omega[n]), w1, w2, omega[n]


def peak_damping(H: np.ndarray, H_static: float) -> float:
    """Return ζ_eq = 1/(2 max|H/H_static|) (exact for a viscously damped single mode)."""
    return 1.0 / (2.0 * np.max(np.abs(np.asarray(H) / H_static)))


#: frequencies per batch of :func:`reduced_receptance` (bounds its memory: the whole-system
#: fallback of 256 frequencies at 60 unknowns is 15 MB)
_BATCH = 256

#: smallest |Ω_i² − ω² + d_i(ω)| / Ω_i² at which :func:`reduced_receptance` eliminates the
#: modal coordinates; at a frequency nearer an undamped mode it solves the whole system
_SAFE_DETUNING = 1e-6


def reduced_receptance(omega: np.ndarray, omega2_short: np.ndarray, Theta: np.ndarray,
                       CS: np.ndarray, Y, phi_in: np.ndarray, phi_out: np.ndarray,
                       damping=None, rho: np.ndarray | None = None,
                       h_res: float = 0.0) -> np.ndarray:
    """Return the receptance u_out/f_in (m/N) of the reduced model (3) with shunts.

    With the static residuals of the truncated modes
    (:func:`pipeline.piezo.fe.truncation_residuals`,
    point receptance: in = out) the model reads

        D(ω) q − Θ V = φ_in f,     D = diag(Ω² − ω² + d(ω)),
        −Θᵀ q − (C_eff + Y/(jω)) V = ρ f,
        u_out = φ_outᵀ q + ρᵀ V + h_res f.

    The modal block is diagonal, so q = D⁻¹ (φ_in f + Θ V) is eliminated and only the
    circuits' Schur complement is solved at each ω,

        (Θᵀ D⁻¹ Θ + C_eff + Y/(jω)) V = −(ρ + Θᵀ D⁻¹ φ_in) f

    (c × c instead of (k + c) × (k + c)). Where some |D_i| is below
    :data:`_SAFE_DETUNING` Ω_i² (an undamped mode at its own frequency, where that
    elimination loses the digits the coupling restores) the whole system is solved
    by LU with partial pivoting instead.

    Parameters
    ----------
    omega : (p,) angular frequencies (rad/s)
    omega2_short : (k,) Ω² of the short-circuit modes
    Theta, CS : (k, c) coupling and (c, c) capacitance (C_eff for a truncated basis)
    Y : callable ω ↦ (c,) shunt admittances 1/Z (S); 0 = open circuit
    phi_in, phi_out : (k,) modal amplitudes at the force and response dofs
    damping : (k,), callable ω ↦ (k,), or None: the modal structural term d(ω) added
        to Ω² − ω² (e.g. 2jζΩω for viscous modal damping, eq 1)
    rho, h_res : the static residuals (None, 0: pure modal truncation)
    """
    k, c = Theta.shape
    omega = np.asarray(omega, dtype=float)
    om2 = np.asarray(omega2_short, dtype=float)
    rho = np.zeros(c) if rho is None else np.asarray(rho, dtype=float)
    phi_in = np.asarray(phi_in)
    out = np.empty(omega.size, dtype=complex)
    for lo in range(0, omega.size, _BATCH):
        w = omega[lo : lo + _BATCH]
        D = np.broadcast_to(om2 - w[:, None] ** 2, (w.size, k)).astype(complex)
        if damping is not None:
            D = D + (np.stack([np.asarray(damping(x), dtype=complex) for x in w])
                     if callable(damping) else np.asarray(damping, dtype=complex))
        Yj = np.stack([np.asarray(Y(x), dtype=complex) for x in w]) / (1j * w[:, None])
        safe = np.all(np.abs(D) >= _SAFE_DETUNING * np.abs(om2), axis=1)
        blk = np.empty(w.size, dtype=complex)
        if np.any(safe):
            Di = 1.0 / D[safe]
            TD = Theta.T[None, :, :] * Di[:, None, :]           # Θᵀ D⁻¹, (p, c, k)
            S = TD @ Theta + CS
            S[:, np.arange(c), np.arange(c)] += Yj[safe]
            V = np.linalg.solve(S, -(rho + TD @ phi_in)[..., None])[..., 0]
            q = Di * (phi_in + V @ Theta.T)
            blk[safe] = q @ phi_out + V @ rho + h_res
        if not np.all(safe):
            blk[~safe] = _receptance_lu(D[~safe], Yj[~safe], Theta, CS, phi_in, phi_out,
                                        rho, h_res)
        out[lo : lo + _BATCH] = blk
    return out


def _receptance_lu(D, Yj, Theta, CS, phi_in, phi_out, rho, h_res) -> np.ndarray:
    """:func:`reduced_receptance` by LU of the whole (k + c) system at each row of ``D``."""
    k, c = Theta.shape
    dk, dc = np.arange(k), k + np.arange(c)
    A = np.zeros((D.shape[0], k + c, k + c), dtype=complex)
    A[:, dk, dk] = D
    A[:, :k, k:] = -Theta
    A[:, k:, :k] = -Theta.T
    A[:, k:, k:] = -CS
    A[:, dc, dc] -= Yj
    rhs = np.concatenate([phi_in, rho]).astype(complex)
    x = np.linalg.solve(A, np.broadcast_to(rhs, (D.shape[0], k + c))[..., None])[..., 0]
    return x[:, :k] @ phi_out + x[:, k:] @ rho + h_res
