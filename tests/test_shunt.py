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
