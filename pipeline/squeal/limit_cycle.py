r"""Limit-cycle amplitude of one unstable wheel mode under falling friction (energy balance).

Physics card
------------
One mass-normalised wheel mode q (kg^½ m) of angular frequency ω (rad/s) and
damping ratio ζ, with lateral contact amplitude φ2 (kg^-½) and vertical amplitude
φ3 = 0 (so F3 = N), on a rigid rail (:meth:`pipeline.squeal.model.Track.rigid`), under
the friction law of eq 7-9 (:func:`pipeline.squeal.contact.mu2_scalar`). With the relative
lateral velocity v = φ2 q̇ (m/s) and the dynamic lateral force (N)

    u2(v) = N [μ2(γ0 + v/V) − μ2(γ0)],
    q̈ + 2ζω q̇ + ω² q = −φ2 u2(φ2 q̇)                    (pipeline.squeal.model, eq 2)

**Energy balance over one cycle.** With E = ½ q̇² + ½ ω² q² (J),
dE/dt = −2ζω q̇² − v u2. Take the one-harmonic motion v = V_a sin θ, θ = ωt,
q̇ = (V_a/φ2) sin θ. Over a period 2π/ω

    ∮ 2ζω q̇² dt = π 2ζω V_a²/(φ2² ω),   ∮ v u2 dt = (V_a/ω) ∫_0^{2π} u2 sin θ dθ = π V_a² c_eq/ω

with the equivalent (describing-function) damping of the contact, in N s/m,

    c_eq(V_a) = (1/(π V_a)) ∫_0^{2π} u2(V_a sin θ) sin θ dθ
              = (2N/(π V_a)) ∫_{−π/2}^{π/2} [μ2(γ0 + V_a sin θ/V) − μ2(γ0)] sin θ dθ,

i.e. the first Fourier (sine) coefficient of u2 divided by V_a. The cosine
coefficient vanishes (u2(θ) = u2(π − θ)): no stiffness part, the cycle runs at ω
(the mean of u2 only offsets q statically). A steady cycle (∮ dE = 0) needs

    2ζω/φ2² + c_eq(V_a) = 0                                               (balance)

and is stable (an amplitude excess is damped) where dc_eq/dV_a > 0.
Linear limit: c_eq(0) = N μ2'(γ0)/V, the mode is unstable iff
2ζω + φ2² c_eq(0) < 0, growing as e^{σt}, σ = −ζω − φ2² c_eq(0)/2 (exact root of
s² + (2ζω + φ2² c_eq(0)) s + ω² = 0). The modal amplitude is A = V_a/(φ2 ω)
(kg^½ m), the contact displacement amplitude φ2 A = V_a/ω (m).

**Validity.** The balance neglects the velocity harmonics v_n that the force
harmonics drive off resonance; they are in quadrature with u2_n, so the error
is second order, O(ε²) with ε = φ2² |c_eq(0)|/(2ω) = (σ + ζω)/ω (the friction's
negative damping ratio); tests/test_limit_cycle.py checks V_a against the
transient integrator (pipeline.squeal.integrator.simulate) over a range of ε.
At Table 1's state c_eq rises from its negative value at V_a = 0 through 0 well
before γ changes sign (the steep creep branch of eq 7, |Γ| < 3, is met on the
negative swing), so every root V_a lies below the amplitude where c_eq crosses 0.

**Quadrature.** scipy.integrate.quad on [−π/2, π/2] split at the angles where
γ = 0 and |Γ| = 3 (eq 7's saturation, f ∈ C² there; the γ = 0 kink of the odd
extension), relative tolerance 1e-11: c_eq agrees with a 2000-panel 8-point
Gauss-Legendre rule to ~1e-12 relative for V_a = 1 mm/s … 1 m/s (tests). Below
V_a = 1e-6 γ0 V, where the difference μ2(γ0 + δ) − μ2(γ0) loses digits, the linear
limit is returned (its O(V_a²) error is ~1e-11 relative there).

Sources: P. A. Meehan, X. Liu, "Modelling and mitigation of wheel squeal noise amplitude",
J. Sound Vib. 413 (2018) 144-158 (energy-based closed form of the limit-cycle
amplitude); A. Gelb, W. E. Vander Velde, *Multiple-Input Describing Functions and
Nonlinear System Design*, McGraw-Hill 1968, ch. 2 (sinusoidal-input describing function).
"""

from __future__ import annotations

import math

import numpy as np
from scipy.integrate import quad
from scipy.optimize import brentq

from pipeline.core.errors import ParameterError
from pipeline.squeal import contact as ct

#: below V_a = _LINEAR γ0 V, c_eq is its linear limit (the quadrature would lose digits to
#: the cancellation μ2(γ0 + δ) − μ2(γ0); the neglected O(V_a²) term is ~1e-11 relative)
_LINEAR = 1e-6
#: root search: geometric grid of V_a / (γ0 V) from 1e-6 to 1e3, 8 points per decade
_GRID = np.logspace(-6.0, 3.0, 9 * 8 + 1)


def _mu2(gamma: float, law: ct.FrictionLaw) -> float:
    return ct.mu2_scalar(gamma, law.V, law.mu_stat, law.K, law.c1, law.c2)[0]


def _saturation_creepage(law: ct.FrictionLaw) -> float:
    """γ_s > 0 with K γ_s / μ0(γ_s) = 3 (eq 7's saturation; |Γ| ≥ 3 ⇔ |γ| ≥ γ_s)."""

    def g(x):
        return law.K * x / ct.mu0_scalar(x, law.V, law.mu_stat, law.c1, law.c2)[0] - 3.0

    return brentq(g, 1e-300, 3.0 * law.mu_stat / law.K, xtol=1e-300, rtol=1e-14)


def equivalent_damping(V_a: float, contact_state: ct.ContactState) -> float:
    """Describing-function damping c_eq(V_a) of the lateral contact force (N s/m).

    Parameters
    ----------
    V_a
        Amplitude of the relative lateral velocity v = V_a sin ωt at the contact (m/s), ≥ 0.
    contact_state
        The steady contact (N, γ0, law), e.g. :func:`pipeline.squeal.inputs.contact_from_params`.

    Returns
    -------
    float
        (2N/(π V_a)) ∫_{−π/2}^{π/2} [μ2(γ0 + V_a sin θ/V) − μ2(γ0)] sin θ dθ (module
        card); N μ2'(γ0)/V for V_a ≤ 1e-6 γ0 V.
    """
    c, law = contact_state, contact_state.law
    V_a = float(V_a)
    if not (math.isfinite(V_a) and V_a >= 0):
        raise ParameterError(f"velocity amplitude V_a = {V_a} m/s must be finite and >= 0")
    if V_a <= _LINEAR * c.gamma0 * law.V:  # the O(V_a²) correction is below roundoff
        return c.N * c.slope_0 / law.V
    mu2_g0, r = c.mu2_0, V_a / law.V
    gs = _saturation_creepage(law)
    cuts = [math.asin((g - c.gamma0) / r) for g in (-gs, 0.0, gs) if abs(g - c.gamma0) < r]
    edges = [-0.5 * math.pi, *sorted(cuts), 0.5 * math.pi]

    def f(th):
        return (_mu2(c.gamma0 + r * math.sin(th), law) - mu2_g0) * math.sin(th)

    total = sum(
        quad(f, a, b, epsabs=0.0, epsrel=1e-11, limit=200)[0]
        for a, b in zip(edges[:-1], edges[1:], strict=True)
    )
    return 2.0 * c.N * total / (math.pi * V_a)


def linear_growth_rate(
    omega: float, zeta: float, phi2: float, contact_state: ct.ContactState
) -> float:
    """σ = −ζω − φ2² c_eq(0)/2 (1/s): the linear growth rate of the mode (module card)."""
    omega, zeta, phi2 = _check_mode(omega, zeta, phi2)
    return -zeta * omega - 0.5 * phi2**2 * equivalent_damping(0.0, contact_state)


def _check_mode(omega: float, zeta: float, phi2: float) -> tuple[float, float, float]:
    omega, zeta, phi2 = float(omega), float(zeta), float(phi2)
    if not (math.isfinite(omega) and omega > 0):
        raise ParameterError(f"angular frequency omega = {omega} rad/s must be positive")
    if not (math.isfinite(zeta) and 0 <= zeta < 1):
        raise ParameterError(f"damping ratio zeta = {zeta} must be in [0, 1)")
    if not (math.isfinite(phi2) and phi2 != 0):
        raise ParameterError(f"lateral contact amplitude phi2 = {phi2} kg^-1/2 must be nonzero")
    return omega, zeta, phi2


def limit_cycle_velocity_amplitude(
    omega: float, zeta: float, phi2: float, contact_state: ct.ContactState
) -> float:
    """Relative lateral velocity amplitude V_a (m/s) of the stable limit cycle (module card).

    Solves 2ζω/φ2² + c_eq(V_a) = 0 by brentq in the first interval of a geometric
    grid (V_a/(γ0 V) = 1e-6 … 1e3) where the left side changes sign (upward: a
    stable cycle). Raises :class:`~pipeline.core.errors.ParameterError` if the mode is
    linearly stable or no root lies on the grid.

    Parameters
    ----------
    omega, zeta
        Natural angular frequency (rad/s) and damping ratio (-) of the mode.
    phi2
        Lateral contact amplitude of the mass-normalised mode (kg^-½); its sign is irrelevant.
    contact_state
        The steady contact, e.g. :func:`pipeline.squeal.inputs.contact_from_params`.
    """
    omega, zeta, phi2 = _check_mode(omega, zeta, phi2)
    c_mode = 2.0 * zeta * omega / phi2**2

    def balance(V_a):
        return c_mode + equivalent_damping(V_a, contact_state)

    if balance(0.0) >= 0.0:
        raise ParameterError(
            f"the mode is linearly stable (2 zeta omega/phi2^2 = {c_mode:.4g} N s/m >= "
            f"-c_eq(0) = {-balance(0.0) + c_mode:.4g} N s/m): no limit cycle"
        )
    scale = contact_state.gamma0 * contact_state.law.V
    lo = scale * _GRID[0]
    for hi in scale * _GRID[1:]:
        if balance(hi) > 0.0:
            return brentq(balance, lo, hi, xtol=1e-15, rtol=1e-13)
        lo = hi
    raise ParameterError(
        f"no limit cycle up to V_a = {lo:.3g} m/s: the friction law never balances "
        f"the modal damping {c_mode:.4g} N s/m"
    )


def limit_cycle_amplitude(
    omega: float, zeta: float, phi2: float, contact_state: ct.ContactState
) -> float:
    """Modal displacement amplitude A = V_a/(φ2 ω) (kg^½ m) of the limit cycle (> 0)."""
    V_a = limit_cycle_velocity_amplitude(omega, zeta, phi2, contact_state)
    return V_a / (abs(float(phi2)) * float(omega))
