"""Shunt design and single-mode shunted responses (pipeline.piezo.shunt)."""

import numpy as np
import pytest
from scipy.optimize import minimize_scalar
from scipy.signal import find_peaks

from pipeline.core.errors import ParameterError
from pipeline.piezo import shunt

W_E = 2 * np.pi * 363.0   # rad/s
C_F = 6e-9                # F
G = np.linspace(0.85, 1.2, 140001)  # ω/ω_E


def _H(K2, Y, zeta=0.0):
    """|H| ω_E² (receptance over the static modal receptance) on G."""
    w = G * W_E
    return np.abs(shunt.single_mode_receptance(w, W_E, K2, lambda w: 1 / Y(w), zeta, C_F)) * W_E**2


@pytest.mark.parametrize("K2", [0.01, 0.05])
def test_optimal_R_shunt_peak_is_2_over_K2(K2):
    R_opt = shunt.R_shunt_exact(C_F, W_E, K2)
    best = minimize_scalar(lambda R: _H(K2, shunt.admittance(R)).max(),
                           bounds=(0.5 * R_opt, 2 * R_opt), method="bounded",
                           options={"xatol": 1e-6 * R_opt})
    assert best.x == pytest.approx(R_opt, rel=2e-3)
    assert _H(K2, shunt.admittance(R_opt)).max() == pytest.approx(2 / K2, rel=1e-4)
    # Hagood & von Flotow's √(1 − k²)/(C ω_E) is the same to O(K²)
    assert shunt.R_shunt_hvf(C_F, W_E, K2) == pytest.approx(R_opt, rel=K2)


def test_tuned_RL_has_equal_fixed_points_and_two_equal_peaks():
    K2 = 0.01
    R, L = shunt.RL_shunt(C_F, W_E, K2, "hvf")
    # L = 1/(C (δ ω_E)²): the electrical resonance sits at ω_E √(1 + K²)
    assert 1 / np.sqrt(L * C_F) == pytest.approx(W_E * np.sqrt(1 + K2), rel=1e-12)
    a_lo, a_hi = _H(K2, shunt.admittance(0.3 * R, L)), _H(K2, shunt.admittance(3 * R, L))
    cross = np.flatnonzero(np.diff(np.sign(a_lo - a_hi)))
    assert len(cross) == 2
    h_fixed = a_lo[cross]
    assert h_fixed[0] == pytest.approx(h_fixed[1], rel=2e-3)       # equal-height fixed points
    a = _H(K2, shunt.admittance(R, L))
    p, _ = find_peaks(a)
    assert len(p) == 2                                              # two peaks ...
    assert a[p[0]] == pytest.approx(a[p[1]], rel=0.03)             # ... of (nearly) equal height
    # ... close to the fixed points: H&vF's r_opt is a Den Hartog-type compromise between the
    # two r that make either fixed point a maximum; the peaks exceed them by O(K) (here K = 0.1)
    assert h_fixed.mean() < a[p].max() < 1.05 * h_fixed.mean()
    # the fixed-point height is √(2/K²) to O(K)
    assert h_fixed.mean() == pytest.approx(np.sqrt(2 / K2), rel=0.02)
    # the paper's eq 15 as printed mistunes (δ = 1 + K²): one higher peak
    Rp, Lp = shunt.RL_shunt(C_F, W_E, K2, "paper")
    ap = _H(K2, shunt.admittance(Rp, Lp))
    assert ap.max() > 1.2 * a.max()


def test_half_power_and_peak_damping_of_a_viscous_mode():
    zeta = 0.01
    w = G * W_E
    H = shunt.single_mode_receptance(w, W_E, 0.0, 0.0, zeta)
    z17, w1, w2, wn = shunt.half_power_damping(w, H)
    assert z17 == pytest.approx(zeta, rel=2e-3)   # half-power: exact to O(ζ²)
    assert shunt.peak_damping(H, 1 / W_E**2) == pytest.approx(zeta, rel=1e-3)
    with pytest.raises(ValueError, match="half-power"):
        shunt.half_power_damping(w[:10], H[:10])


def test_bad_shunt_values():
    with pytest.raises(ParameterError, match="resistance"):
        shunt.admittance(-5.0)
    with pytest.raises(ParameterError, match="resistance"):
        shunt.admittance(0.0, 1.0)
    with pytest.raises(ParameterError, match="inductance"):
        shunt.admittance(100.0, -1.0)
    with pytest.raises(ParameterError, match="C_F"):
        shunt.RL_shunt(0.0, W_E, 0.01)
    with pytest.raises(ParameterError, match="variant"):
        shunt.RL_tuning(0.01, "vendor")
    assert shunt.admittance(np.inf)(100.0) == 0


def test_reduced_receptance_of_one_mode_and_one_circuit_is_the_closed_form():
    """Model (3) with one mode and one RL circuit: H = φ² × (S1), K² = θ²/(C ω_E²)."""
    K2, zeta, phi = 0.02, 1e-3, 0.7
    theta = np.sqrt(K2 * C_F) * W_E
    R, L = shunt.RL_shunt(C_F, W_E, K2, "hvf")
    w = G[::100] * W_E
    H = shunt.reduced_receptance(w, np.array([W_E**2]), np.array([[theta]]), np.array([[C_F]]),
                                 shunt.admittance(np.array([R]), np.array([L])),
                                 np.array([phi]), np.array([phi]),
                                 lambda x: np.array([2j * zeta * W_E * x]))
    ref = phi**2 * shunt.single_mode_receptance(w, W_E, K2, lambda x: R + 1j * x * L, zeta, C_F)
    assert np.max(np.abs(H / ref - 1)) < 1e-10


def test_reduced_receptance_is_the_lu_solution_of_the_whole_system_even_on_a_resonance():
    """Several modes and circuits, residuals included, against the (k + c) system solved whole.

    The grid holds each undamped mode's own frequency, where the circuits' Schur
    complement alone would lose the digits (the function solves those frequencies whole).
    """
    rng = np.random.default_rng(3)
    k, c = 9, 4
    om2 = (2 * np.pi * np.sort(rng.uniform(200.0, 2000.0, k))) ** 2
    Theta = rng.standard_normal((k, c)) * 3e-5 * np.sqrt(om2)[:, None]
    CS = np.diag(rng.uniform(5e-9, 8e-9, c)) + 1e-10
    phi_in, phi_out, rho = rng.standard_normal(k), rng.standard_normal(k), rng.standard_normal(c)
    Y = shunt.admittance(rng.uniform(1e3, 5e3, c), rng.uniform(1.0, 30.0, c))
    w = np.concatenate([2 * np.pi * np.linspace(150.0, 2100.0, 301), np.sqrt(om2)])
    for damping in (None, lambda x: 2j * 1e-3 * np.sqrt(om2) * x):
        H = shunt.reduced_receptance(w, om2, Theta, CS, Y, phi_in, phi_out, damping, rho, 1e-9)
        ref = []
        for x in w:
            A = np.zeros((k + c, k + c), dtype=complex)
            A[:k, :k] = np.diag(om2 - x**2 + (0 if damping is None else damping(x)))
            A[:k, k:], A[k:, :k] = -Theta, -Theta.T
            A[k:, k:] = -CS - np.diag(Y(x) / (1j * x))
            sol = np.linalg.solve(A, np.concatenate([phi_in, rho]))
            ref.append(sol[:k] @ phi_out + sol[k:] @ rho + 1e-9)
        ref = np.array(ref)
        assert np.max(np.abs(H - ref) / np.abs(ref)) < 1e-9
        assert np.all(np.isfinite(H))
