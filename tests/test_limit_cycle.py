"""Limit-cycle amplitude by energy balance (pipeline.squeal.limit_cycle) against the transient.

One wheel mode at the (2,0) mode's frequency and eq 1 damping, φ3 = 0, on a rigid
rail, at Table 1's contact state, integrated by pipeline.squeal.integrator.simulate at the
production step (params/curving.toml: store rate, points per period).
"""

import math

import numpy as np
import pytest

from pipeline.core.errors import ParameterError
from pipeline.squeal import inputs as sq_inputs
from pipeline.squeal import integrator as sq_integ
from pipeline.squeal import limit_cycle as lc
from pipeline.squeal import model as sq_model

F_HZ, ZETA = 363.4, 1e-3  # the (2,0) mode of results/modal/modes.npz: frequency, eq 1 damping
OMEGA = 2 * np.pi * F_HZ
N_CYC = 300  # steady cycles analysed at the end of a run


@pytest.fixture(scope="module")
def params():
    # the production wheel's contact point: r_c = 0.46 − 0.025 · 0.0134 m, x_c = 13.4 mm
    return sq_inputs.with_contact_point(sq_inputs.load_params(), {"contact_ry": [0.459665, 0.0134]})


@pytest.fixture(scope="module")
def contact(params):
    return sq_inputs.contact_from_params(params)


def one_mode(contact, phi2):
    w = sq_model.Wheel(
        f_hz=np.array([F_HZ]),
        zeta=np.array([ZETA]),
        phi=np.array([[phi2, 0.0]]),
        labels=["2_0"],
        index=np.array([0]),
        n_file=1,
    )
    return sq_model.Model(w, sq_model.Track.rigid(), contact)


def step(params):
    return sq_integ.choose_step(
        F_HZ, params["simulation.store_rate_hz"], params["simulation.points_per_period"]
    )


def epsilon(contact, phi2):
    """Small parameter of the one-harmonic balance: φ2² |c_eq(0)| / (2ω) (module card)."""
    return phi2**2 * abs(lc.equivalent_damping(0.0, contact)) / (2 * OMEGA)


def cycle_frequency(t, v):
    """Mean frequency (Hz) from the upward zero crossings of v (linear interpolation)."""
    i = np.nonzero((v[:-1] < 0) & (v[1:] >= 0))[0]
    tc = t[i] - v[i] * (t[i + 1] - t[i]) / (v[i + 1] - v[i])
    return (len(tc) - 1) / (tc[-1] - tc[0])


def harmonics(t, x, f, n=5):
    """Amplitudes of harmonics 1..n of x at frequency f (least squares with a mean)."""
    cols = [np.ones_like(t)]
    for k in range(1, n + 1):
        cols += [np.cos(2 * np.pi * k * f * t), np.sin(2 * np.pi * k * f * t)]
    co = np.linalg.lstsq(np.column_stack(cols), x, rcond=None)[0]
    return np.hypot(co[1::2], co[2::2])


def limit_cycle_run(contact, params, phi2):
    """Run from a small tap to the steady cycle; return closed form and measurements."""
    V_a = lc.limit_cycle_velocity_amplitude(OMEGA, ZETA, phi2, contact)
    sigma = lc.linear_growth_rate(OMEGA, ZETA, phi2, contact)
    # averaged amplitude equation: the cycle attracts at ½ φ2² V_a dc_eq/dV_a (1/s)
    dc = (
        lc.equivalent_damping(1.001 * V_a, contact) - lc.equivalent_damping(0.999 * V_a, contact)
    ) / (0.002 * V_a)
    rate = 0.5 * phi2**2 * V_a * dc
    assert sigma > 0 and rate > 0
    t_end = math.log(1e3) / sigma + 12 / rate + N_CYC / F_HZ
    dt, every = step(params)
    model = one_mode(contact, phi2)
    resp = sq_integ.simulate(model, t_end, dt, every, impulse=1e-3 * V_a / phi2**2)
    q = sq_integ.modal_histories(model, sq_integ.diagonalise(model), resp)[0][:, 0]
    last = resp.t > t_end - N_CYC / F_HZ
    t, v = resp.t[last], resp.Y[last, 0]
    f = cycle_frequency(t, v)
    h = harmonics(t, v, f)
    half = len(t) // 2
    drift = harmonics(t[half:], v[half:], f)[0] / harmonics(t[:half], v[:half], f)[0] - 1
    return {
        "V_a": V_a,
        "f": f,
        "v1": h[0],
        "v2_v1": h[1] / h[0],
        "drift": drift,
        "v": v,
        "q1": harmonics(t, q[last], f)[0],
        "A": lc.limit_cycle_amplitude(OMEGA, ZETA, phi2, contact),
    }


# --- describing function ----------------------------------------------------------------------


def test_equivalent_damping_linear_limit_and_quadrature(contact):
    c, law = contact, contact.law
    c0 = c.N * c.slope_0 / law.V
    assert c0 < 0  # falling friction at Table 1's state: a negative damper (≈ −28.5 kN s/m)
    assert lc.equivalent_damping(0.0, c) == c0
    assert lc.equivalent_damping(1e-4, c) == pytest.approx(c0, rel=1e-4)  # O(V_a²): 1.3e-5
    # independent rule: 2000 panels × 8-point Gauss-Legendre, blind to the kinks
    x, w = np.polynomial.legendre.leggauss(8)
    e = np.linspace(-np.pi / 2, np.pi / 2, 2001)
    a, b = e[:-1, None], e[1:, None]
    th, W = (0.5 * (a + b) + 0.5 * (b - a) * x).ravel(), (0.5 * (b - a) * w).ravel()
    for V_a in (1e-3, 0.0325, 0.1, 1.0):  # 0.1, 1 m/s: γ changes sign and saturates twice
        mu = law.mu2(c.gamma0 + V_a * np.sin(th) / law.V)
        ref = 2 * c.N / (np.pi * V_a) * np.sum(W * (mu - c.mu2_0) * np.sin(th))
        assert lc.equivalent_damping(V_a, c) == pytest.approx(ref, rel=1e-9)  # measured ≤ 6e-12
    # module card: c_eq rises through 0 at V_a ≈ 34 mm/s ≈ 0.47 γ0 V (the creep branch)
    assert lc.equivalent_damping(0.033, c) < 0 < lc.equivalent_damping(0.035, c)


# --- closed form vs transient -------------------------------------------------------------------


@pytest.mark.parametrize("phi2", [0.05, -0.1026])  # ε = 0.016, 0.066 (−0.1026 ≈ the (2,0) mode)
def test_limit_cycle_amplitude_matches_transient(contact, params, phi2):
    """Steady fundamental of Δv2 vs the energy balance, within the neglected O(ε²).

    Measured (production step h = 1/25600 s), φ2 = 0.05 / −0.1026: fundamental +2.0e-4 /
    +4.5e-3 against ε² = 2.4e-4 / 4.3e-3; half peak-to-peak +3.5e-4 / +7.4e-3; frequency
    −3.1e-4 / −6.0e-3 of f; modal amplitude +5.1e-4 / +1.06e-2 (velocity and frequency
    errors add); |v2/v1| = 1.3e-2 / 5.9e-2. The step's own O((ωh)²) share is −3e-5 / −4e-5
    (same runs at h/16: +2.30e-4 / +4.58e-3). Tolerance 2ε² + 1e-4 (2× for A).
    """
    r = limit_cycle_run(contact, params, phi2)
    assert abs(r["drift"]) < 1e-5  # steady: the two halves of the last 300 cycles agree
    tol = 2 * epsilon(contact, phi2) ** 2 + 1e-4
    assert r["v1"] == pytest.approx(r["V_a"], rel=tol)
    assert r["f"] == pytest.approx(F_HZ, rel=tol)  # no first-harmonic stiffness: cycle at ω
    assert r["q1"] == pytest.approx(r["A"], rel=2 * tol)  # A = V_a/(|φ2| ω), f error too
    assert r["A"] == pytest.approx(r["V_a"] / (abs(phi2) * OMEGA), rel=1e-14)


def test_closed_form_fails_for_strongly_unstable_mode(contact, params):
    """ε = 0.56: far outside the one-harmonic regime (module card, "Validity").

    Measured: fundamental +52 % above the closed form, cycle at 219 Hz (0.60 f), and the
    creepage never reverses (min Δv2 = −0.62 γ0 V): the creep branch limits the swing.
    """
    r = limit_cycle_run(contact, params, 0.3)
    assert r["v1"] / r["V_a"] - 1 > 0.3
    assert r["f"] < 0.7 * F_HZ
    assert r["v"].min() > -contact.gamma0 * contact.law.V


# --- linear phase -----------------------------------------------------------------------------


def test_linear_growth_rate_matches_transient(contact, params):
    """Early growth of the modal filter η = w·[q̇, q] (w: left eigenvector) vs σ.

    Measured: −7.1e-4 relative at the production step, −1.8e-4 at h/2 (the O((ωh)²)
    force quadrature of the integrator); tolerance 2e-3.
    """
    phi2 = 0.05
    sigma = lc.linear_growth_rate(OMEGA, ZETA, phi2, contact)
    c0 = lc.equivalent_damping(0.0, contact)
    assert sigma == pytest.approx(-ZETA * OMEGA - 0.5 * phi2**2 * c0, rel=1e-14)
    A = np.array([[-(2 * ZETA * OMEGA + phi2**2 * c0), -(OMEGA**2)], [1.0, 0.0]])
    lam, left = np.linalg.eig(A.T)
    k = int(np.argmax(lam.imag))
    assert lam[k].real == pytest.approx(sigma, rel=1e-12)
    model = one_mode(contact, phi2)
    dt, every = step(params)
    # from |Δv2| = 1e-9 m/s to 1e-4 m/s: c_eq departs from c_eq(0) by < 1.3e-5 there
    resp = sq_integ.simulate(model, math.log(1e5) / sigma, dt, every, impulse=1e-9 / phi2**2)
    assert np.abs(resp.Y[:, 0]).max() < 1.1e-4
    q, qd, _ = sq_integ.modal_histories(model, sq_integ.diagonalise(model), resp)
    eta = np.abs(left[0, k] * qd[:, 0] + left[1, k] * q[:, 0])
    assert np.polyfit(resp.t, np.log(eta), 1)[0] == pytest.approx(sigma, rel=2e-3)


# --- errors -----------------------------------------------------------------------------------


def test_stable_mode_and_bad_input_raise(contact, monkeypatch):
    phi2 = 0.05
    zeta_crit = -(phi2**2) * lc.equivalent_damping(0.0, contact) / (2 * OMEGA)
    assert lc.linear_growth_rate(OMEGA, 1.5 * zeta_crit, phi2, contact) < 0
    with pytest.raises(ParameterError, match="linearly stable"):
        lc.limit_cycle_velocity_amplitude(OMEGA, 1.5 * zeta_crit, phi2, contact)
    with pytest.raises(ParameterError, match="linearly stable"):
        lc.limit_cycle_amplitude(OMEGA, ZETA, 1e-3, contact)  # ε tiny: modal damping wins
    for omega, zeta, p2 in ((0.0, ZETA, phi2), (OMEGA, -1e-3, phi2), (OMEGA, ZETA, 0.0)):
        with pytest.raises(ParameterError):
            lc.limit_cycle_velocity_amplitude(omega, zeta, p2, contact)
    with pytest.raises(ParameterError):
        lc.equivalent_damping(-1.0, contact)
    # a law that never turns the damping positive: no root on the search grid
    monkeypatch.setattr(lc, "equivalent_damping", lambda V_a, c: -1e5)
    with pytest.raises(ParameterError, match="no limit cycle"):
        lc.limit_cycle_velocity_amplitude(OMEGA, ZETA, phi2, contact)
