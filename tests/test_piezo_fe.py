"""Coupled piezo-elastic FE (pipeline.piezo.fe) against IEEE Std 176 closed forms.

Slender PZT-5A bars, P2 tetrahedra. The 1D closed forms assume uniaxial stress
and (k31) a uniform field between the thickness electrodes or (k33) a uniform D
along the rod. Their error for these slenderness ratios (L/w = 20) is the
Rayleigh lateral-inertia correction, (π ν r_g / L)² / 2 ~ 1e-4, and the P2
discretisation error of a half wave on 20 elements is ~ 1e-5, so 0.5 % is a safe
bound that a wrong coupling sign, a missing condensation or a wrong ε^S (k²
errors of 10 % move the open-circuit frequency by ~ 1 %) would still violate.
"""

import numpy as np
import pytest
from scipy.optimize import brentq
from skfem import MeshTet

from pipeline.piezo import fe as pf
from pipeline.piezo import material as pm

L_M, W_M = 0.04, 0.002  # bar length and cross-section side (m)


@pytest.fixture(scope="module")
def mat():
    return pm.dataset_material(pm.load())


def _box(nx, ny, nz, lx, ly, lz):
    return MeshTet.init_tensor(np.linspace(0, lx, nx + 1), np.linspace(0, ly, ny + 1),
                               np.linspace(0, lz, nz + 1))


def _region(m, mat, axis_len):
    C, e, eps = pm.rotated_tensors(mat, [0.0, 0.0, 1.0])
    hot = m.facets_satisfying(lambda x: x[2] > axis_len - 1e-12)
    gnd = m.facets_satisfying(lambda x: x[2] < 1e-12)
    return pf.PiezoRegion("bar", np.arange(m.t.shape[1]), C, e, eps, mat.rho, hot, gnd, 0)


def _extensional(a, cond, f_guess, comp):
    """Frequency (Hz) of the mode with the largest kinetic-energy share in ``comp``."""
    lam, phi = pf.modes(a, cond, 8, (2 * np.pi * 0.9 * f_guess) ** 2)
    Mphi = a.M @ phi
    share = np.einsum("ij,ij->j", Mphi[comp::3], phi[comp::3])
    j = int(np.argmax(share))
    assert share[j] > 0.95
    return np.sqrt(lam[j]) / (2 * np.pi)


@pytest.fixture(scope="module")
def k31_bar(mat):
    # length along x, electrodes on the z faces (thickness), poling z
    m = _box(20, 1, 2, L_M, W_M, W_M)
    a = pf.assemble(m, [], [_region(m, mat, W_M)], 1)
    v = 1.0 / np.sqrt(mat.rho * mat.sE[0, 0])
    f_short = v / (2 * L_M)                       # IEEE Std 176: f_r of the 31 bar
    k2 = mat.k31_sq                               # k31² = d31²/(s11E ε33T)
    # anti-resonance: (1 − k31²) + k31² tan x / x = 0, x = ω L / (2 v), x in (π/2, π)
    x = brentq(lambda x: np.tan(x) / x + (1 - k2) / k2, np.pi / 2 + 1e-9, np.pi - 1e-9)
    f_open = f_short * x / (np.pi / 2)
    return a, f_short, f_open


def test_k31_bar_short_and_open(k31_bar):
    a, f_short, f_open = k31_bar
    assert _extensional(a, "short", f_short, 0) == pytest.approx(f_short, rel=5e-3)
    assert _extensional(a, "open", f_open, 0) == pytest.approx(f_open, rel=5e-3)


def test_dropping_the_equipotential_constraint_is_measurably_wrong(k31_bar):
    # Without the equipotential hot electrode each node carries zero charge, i.e.
    # D3 ≈ 0 locally: the bar stiffens to 1/s11D (f ≈ f_short/√(1 − k31²)), 1.2 % above
    # the true anti-resonance, more than twice the 0.5 % tolerance; the constrained
    # model sits within 0.1 % of it.
    a, f_short, f_open = k31_bar
    f_free = _extensional(a, "free", f_open, 0)
    f_eq = _extensional(a, "open", f_open, 0)
    assert abs(f_eq / f_open - 1) < 1e-3
    assert f_free / f_open - 1 > 8e-3


def test_k33_rod_short_and_open(mat):
    # length and poling along z, electrodes on the end faces
    m = _box(1, 1, 20, W_M, W_M, L_M)
    a = pf.assemble(m, [], [_region(m, mat, L_M)], 1)
    k2 = mat.k33_sq
    s33D = mat.sE[2, 2] * (1 - k2)                 # IEEE Std 176: s33D = s33E (1 − k33²)
    f_open = 1 / (2 * L_M) / np.sqrt(mat.rho * s33D)
    # resonance: tan x / x = 1/k33², x = (π/2) f_r/f_a (k33² = x cot x)
    x = brentq(lambda x: np.tan(x) / x - 1 / k2, 1e-6, np.pi / 2 - 1e-9)
    f_short = f_open * x / (np.pi / 2)
    assert _extensional(a, "short", f_short, 2) == pytest.approx(f_short, rel=5e-3)
    assert _extensional(a, "open", f_open, 2) == pytest.approx(f_open, rel=5e-3)


def test_clamped_capacitance_and_reduced_model(k31_bar, mat):
    a, f_short, f_open = k31_bar
    tp = pf.TwoPort.of(a)
    CS = tp.clamped_capacitance()
    # u = 0 everywhere: uniform field, C^S = ε33^S A / t exactly (linear φ is in P2)
    assert CS[0, 0] == pytest.approx(mat.epsS[2, 2] * L_M * W_M / W_M, rel=1e-9)
    # short-circuit modes + Θ + C^S reproduce the FE open-circuit frequencies (eq 3).
    # The shift sits below the first elastic mode (bending, ≈ 3.6 kHz), not at the six
    # rigid-body modes of the free bar: σ = −1e4 made (K − σM) nearly singular next to
    # eigenvalues of 1e9-1e11 and Lanczos occasionally returned a wrong vector
    sig_modes = -((2 * np.pi * 1000.0) ** 2)
    lam_s, phi = pf.modes(a, "short", 30, sig_modes)
    lam_o, _ = pf.modes(a, "open", 30, sig_modes)
    Theta = tp.theta(phi)
    # the strictly clamped C^S lacks the static response of the truncated modes (the
    # bar's free width/thickness strain): with it the reduced model is far off ...
    lam_bad = pf.reduced_open_omega2(lam_s, Theta, CS)
    # ... with the residual (statically corrected) capacitance it is exact at ω = 0
    Ceff = tp.residual_capacitance(lam_s, Theta, sigma=-1e4)
    lam_r = pf.reduced_open_omega2(lam_s, Theta, Ceff)
    # the extensional mode: Θ = e31 w (u(L) − u(0)) is as large as any (odd harmonics share it)
    js = int(np.argmin(abs(lam_s - (2 * np.pi * f_short) ** 2)))
    assert abs(Theta[js, 0]) > 0.5 * abs(Theta[:, 0]).max()
    jo = int(np.argmin(abs(lam_o - (2 * np.pi * f_open) ** 2)))
    jr = int(np.argmin(abs(lam_r - lam_o[jo])))
    assert abs(lam_r[jr] - lam_o[jo]) < 0.01 * (lam_o[jo] - lam_s[js])
    jb = int(np.argmin(abs(lam_bad - lam_o[jo])))
    assert abs(lam_bad[jb] - lam_o[jo]) > 0.2 * (lam_o[jo] - lam_s[js])
    # a free bar under uniform field is stress-free (T = 0 is in the FE space): its static
    # capacitance is exactly ε33^T A/t; the residual one lies between C^S and that
    Cf = tp.free_capacitance(-1e4)[0, 0]
    assert Cf == pytest.approx(mat.epsT[2, 2] * L_M * W_M / W_M, rel=1e-6)
    assert CS[0, 0] < Ceff[0, 0] < Cf
    # modes without charge (bending, torsion: Θ ≈ 0) do not move in either model
    quiet = np.flatnonzero(abs(Theta[:, 0]) < 1e-6 * abs(Theta[:, 0]).max())[6:]
    assert len(quiet) > 10
    quiet = quiet[quiet < len(lam_s) - 4]  # away from the end of the computed window
    nearest = np.array([lam_o[np.argmin(abs(lam_o - x))] for x in lam_s[quiet]])
    # (to the ~1e-6 eigenvalue accuracy of the pivot-perturbed LDLᵀ; the coupled mode
    # moves by 0.1 = K², five orders more)
    np.testing.assert_allclose(nearest, lam_s[quiet], rtol=1e-5)
    # a short-circuit mode is M-normalised and φᵀ K^E φ = ω² with K^E = K_uu + a positive
    # condensed term, so φᵀ K_uu φ < ω²
    assert phi[:, js] @ (a.M @ phi[:, js]) == pytest.approx(1.0, rel=1e-10)
    assert phi[:, js] @ (a.K @ phi[:, js]) < lam_s[js]


def test_one_factorisation_woodbury_open_equals_direct_open(k31_bar):
    # K^D is a rank-1 (one circuit) update of K^E: the open-circuit modes from the
    # short-circuit factor must equal those of the directly assembled open system
    a, f_short, f_open = k31_bar
    sig = (2 * np.pi * 0.9 * f_short) ** 2
    both = pf.modes_short_open(a, 8, sig)
    lam_o, _ = pf.modes(a, "open", 8, sig)
    lam_s, _ = pf.modes(a, "short", 8, sig)
    np.testing.assert_allclose(both["open"][0], lam_o, rtol=1e-9)
    np.testing.assert_allclose(both["short"][0], lam_s, rtol=1e-9)
