"""Fully coupled shunt model (pipeline.scenarios.coupled) against independent references.

The reference is a small *physical* lumped piezo structure, not the modal
formulas under test: a chain of 3 masses on springs, two of the springs being
piezo stacks with charge Q_j = α_j (x_a − x_b) + C_j V_j. Its open-circuit
frequencies come from the physical stiffness K_E + Σ α_j α_jᵀ / C_j
(k_D = k_E + α²/C, i.e. k_D = k_E/(1 − k33²), IEEE Std 176 §5) solved on the
physical mass matrix; the model under test sees only the short-circuit modal
data (Ω, φ, Θ = Φᵀα, C).
"""

from pathlib import Path

import numpy as np
import pytest
import scipy.linalg as sla

from pipeline.core.errors import ParameterError
from pipeline.scenarios import coupled as cs
from pipeline.scenarios.write_coupled import write as write_coupled
from pipeline.squeal.run import run_scenario

M = np.diag([3.0, 2.0, 1.5])                      # kg
KE = 1e6 * np.array([[3.0, -1.0, 0.0], [-1.0, 2.5, -1.5], [0.0, -1.5, 1.5]])   # N/m
# two stacks: between ground and mass 0, between mass 1 and mass 2
ALPHA = np.array([[0.8, 0.0], [0.0, -0.6], [0.0, 0.6]])                         # C/m
CAP = np.array([2e-7, 1.5e-7])                    # F


def _modal():
    w2, Phi = sla.eigh(KE, M)                     # mass-normalised: Φᵀ M Φ = I
    f_short = np.sqrt(w2) / (2 * np.pi)
    Theta = Phi.T @ ALPHA                         # charge per unit modal coordinate
    phi_c = np.stack([Phi[2], Phi[1]], axis=1)    # "contact" = dofs 2 and 1
    w2o = sla.eigh(KE + (ALPHA / CAP) @ ALPHA.T, M, eigvals_only=True)
    return f_short, Theta, phi_c, np.sqrt(w2o) / (2 * np.pi)


def _oscillatory_freqs(b):
    lam = np.linalg.eigvals(b.A)
    lam = lam[lam.imag > 1e-6 * np.abs(lam)]
    return np.sort(np.abs(lam)) / (2 * np.pi)


def test_open_and_short_limits_of_an_R_shunt():
    f_short, Th, phi, f_open = _modal()
    z = np.zeros(3)   # undamped, so that |λ| is exactly the natural frequency
    # the coupling must matter for the test to mean anything: > 1 % shift
    assert np.max(f_open / f_short - 1) > 0.01
    big = cs.blocks(f_short, z, phi, Th, CAP, np.full(2, 1e12), np.zeros(2))
    small = cs.blocks(f_short, z, phi, Th, CAP, np.full(2, 1e-6), np.zeros(2))
    # RC time constants: 1e12*2e-7 = 2e5 s (≫ 1/f) and 1e-13 s (≪ 1/f): limits to 1e-6
    np.testing.assert_allclose(_oscillatory_freqs(big), f_open, rtol=1e-6)
    np.testing.assert_allclose(_oscillatory_freqs(small), f_short, rtol=1e-6)
    # exact limits (R = inf, R = 0) reproduce them to round-off
    op = cs.blocks(f_short, z, phi, Th, CAP, np.full(2, np.inf), np.zeros(2))
    sh = cs.blocks(f_short, z, phi, Th, CAP, np.zeros(2), np.zeros(2))
    np.testing.assert_allclose(_oscillatory_freqs(op), f_open, rtol=1e-9)
    np.testing.assert_allclose(_oscillatory_freqs(sh), f_short, rtol=1e-9)
    assert op.A.shape == (6, 6) and sh.A.shape == (6, 6)   # no circuit states when R = 0 or inf


def test_open_limit_of_an_RL_shunt():
    f_short, Th, phi, f_open = _modal()
    # R/L = 2e9 1/s: overdamped circuit (real poles); the wheel sees 1/C − O(1/(ωRC)):
    # frequency error O((ωRC)⁻²) ~ 1e-10; eigen-solver round-off eps·‖A‖ ~ 1e-9 relative
    b = cs.blocks(f_short, np.zeros(3), phi, Th, CAP, np.full(2, 1e9), np.full(2, 0.5))
    np.testing.assert_allclose(_oscillatory_freqs(b), f_open, rtol=1e-6)


def test_state_space_receptance_equals_impedance_formula():
    f_short, Th, phi, _ = _modal()
    z = np.array([2e-3, 1e-3, 5e-4])
    R = np.array([800.0, 3e3])
    L = np.array([0.0, 2.0])                       # one R circuit, one RL circuit
    b = cs.blocks(f_short, z, phi, Th, CAP, R, L)
    assert b.A.shape == (6 + 1 + 2, 6 + 1 + 2)
    f = np.linspace(20.0, 400.0, 57)
    H_ss = cs.receptance_ss(b, f)
    D = cs.dynamic_stiffness(f, f_short, z, Th, CAP, R, L)
    H_imp = np.einsum("ia,pij,jb->pab", phi, np.linalg.inv(D), phi)
    np.testing.assert_allclose(H_ss, H_imp, rtol=1e-8, atol=1e-12 * np.abs(H_imp).max())


def test_shunt_is_passive_and_adds_damping():
    f_short, Th, phi, _ = _modal()
    z = np.full(3, 1e-4)
    b = cs.blocks(f_short, z, phi, Th, CAP, np.array([2e3, 2e3]), np.zeros(2))
    lam = np.linalg.eigvals(b.A)
    assert np.all(lam.real < 0)
    bare = cs.blocks(f_short, z, phi, Th, CAP, np.zeros(2), np.zeros(2))
    for i in range(3):
        assert cs.least_damping(b, f_short, i) >= cs.least_damping(bare, f_short, i) - 1e-12


def test_tuned_rl_splits_the_mode_and_beats_r():
    """Single mode, single circuit: Hagood & von Flotow's RL tuning (δ = √(1+K²),
    r = √2 K/(1+K²)) gives a larger ζ_eq than the best R shunt, whose peak is
    max|H/H_static| ≈ 2/K² (Hagood & von Flotow 1991, resistive shunting), i.e.
    ζ_eq ≈ K²/4 for K² ≪ 1; the scan over R must find that optimum."""
    fE, th, C = 300.0, 0.13, 1e-7
    wE = 2 * np.pi * fE
    K2 = th**2 / (C * wE**2)
    assert 0.01 < K2 < 0.2
    z = np.array([1e-4])
    delta, r = np.sqrt(1 + K2), np.sqrt(2 * K2) / (1 + K2)
    R_rl, L_rl = r / (C * wE), 1 / (C * (delta * wE) ** 2)
    zeta_rl = cs.zeta_eq_frf([fE], z, [[th]], [C], [R_rl], [L_rl], 0)
    # R shunt: scan R around the optimum 1/(C ω) (Hagood eq 36)
    zeta_r = max(cs.zeta_eq_frf([fE], z, [[th]], [C], [R], [0.0], 0)
                 for R in np.geomspace(0.2, 5, 41) / (C * wE))
    assert zeta_r <= K2 / 4 * 1.05                 # closed-form bound (ζ_eq,R ≈ K²/4 at best)
    assert zeta_r >= K2 / 4 * 0.8
    assert zeta_rl > 2 * zeta_r
    # two eigenvalue pairs near the mode, both far more damped than the bare ζ
    b = cs.blocks([fE], z, np.array([[1e-2, 0.0]]), [[th]], [C], [R_rl], [L_rl])
    eig = [e for e in cs.eigen_modes(b) if abs(e["f_hz"] - fE) < 0.3 * fE]
    assert len(eig) == 2
    assert min(e["zeta"] for e in eig) > 20 * z[0]


def test_bad_circuit_values_are_clear_errors():
    f_short, Th, phi, _ = _modal()
    with pytest.raises(ParameterError, match="R must be"):
        cs.blocks(f_short, np.zeros(3), phi, Th, CAP, np.array([-1.0, 1.0]), np.zeros(2))


def test_wheel_model_maps_piezo_modes_by_label():
    f_short, Th, phi, _ = _modal()
    modes = {"f_hz": f_short * 0.99, "zeta": np.full(3, 1e-3), "phi_contact": phi,
             "m_nd": np.array([0, 2, 3]), "n_nc": np.array([0, 0, 0]),
             "family": np.array(["axial"] * 3)}
    # piezo model lists the same modes in another order, plus one the bare model lacks
    perm = [2, 0, 1]
    coupling = {"f_short_hz": np.append(f_short[perm], 5000.0), "CS_F": CAP,
                "Theta": np.vstack([Th[perm], [1.0, 1.0]]),
                "phi_contact": np.vstack([phi[perm], [0, 0]]),
                "m_nd": np.array([3, 0, 2, 5]), "n_nc": np.zeros(4, int),
                "family": np.array(["axial"] * 4)}
    idx = cs.match_modes(coupling, modes)
    np.testing.assert_array_equal(idx, [1, 2, 0])
    b, f = cs.wheel_model(modes, coupling, np.full(2, np.inf), np.zeros(2))
    np.testing.assert_allclose(f, f_short)
    np.testing.assert_allclose(b.Theta, Th)


def test_open_circuit_wheel_through_the_squeal_integrator(tmp_path):
    """End to end with the squeal stage's integrator (--wheel-ss): all circuits open (R = ∞) is the
    bare wheel with the open-circuit frequency f_D = f_E √(1 + K²) (eq 16), exactly.

    One circuit couples to (2,0) only, so Θ C⁻¹ Θᵀ is diagonal and the open wheel is
    a modal model with Ω_D² = Ω_E² + Θ²/C; its damping term 2ζΩ_E q̇ is carried
    over by giving the bare model ζ Ω_E/Ω_D.
    """
    from pipeline.core.io import provenance, read_npz, write_json, write_npz

    n, s = 3, 1
    F = np.array([300.0, 363.0, 972.0])
    modes = {"f_hz": F, "zeta": np.full(n, 1e-3), "m_nd": np.array([0, 2, 3]),
             "n_nc": np.zeros(n, int), "family": np.array(["axial"] * n),
             "phi_contact": np.array([[0.02, 0.004], [0.03, 0.006], [0.03, -0.005]]),
             "surf_r": np.ones(s), "surf_y": np.zeros(s), "surf_len": np.ones(s),
             "surf_normal": np.ones((s, 2)), "surf_face": np.array(["a"]),
             "surf_u": np.ones((n, s, 3)), "contact_ry": np.array([0.46, 0.0134])}
    write_npz(tmp_path / "modes.npz", modes, provenance())
    C, K2 = 5e-9, 0.04
    th = np.sqrt(K2 * C) * 2 * np.pi * F[1]
    write_npz(tmp_path / "coupling.npz",
              {"f_short_hz": F, "m_nd": modes["m_nd"], "n_nc": modes["n_nc"],
               "family": modes["family"], "phi_contact": modes["phi_contact"],
               "Theta": np.array([[0.0], [th], [0.0]]), "CS_F": np.array([C]), "f_open_hz": F},
              provenance())
    write_json(tmp_path / "open.json", {"scenario": "open", "paper_case": 1, "patches": True,
                                        "R_ohm": ["inf"], "L_H": [0.0]}, provenance())
    ss = write_coupled(tmp_path / "modes.npz", tmp_path / "coupling.npz", tmp_path / "open.json",
                       tmp_path / "c" / "wheel_ss.npz", 1e4)
    params = Path(__file__).resolve().parents[1] / "params" / "curving.toml"
    run_scenario(tmp_path / "modes.npz", None, params, tmp_path / "sq_c", wheel_ss=ss,
                t_end_s=0.05)
    ratio = np.array([1.0, np.sqrt(1 + K2), 1.0])
    bare = {**modes, "f_hz": F * ratio, "zeta": modes["zeta"] / ratio}
    write_npz(tmp_path / "bare_open.npz", bare, provenance())
    run_scenario(tmp_path / "bare_open.npz", None, params, tmp_path / "sq_b", t_end_s=0.05)
    a, _ = read_npz(tmp_path / "sq_c" / "response.npz")
    b, _ = read_npz(tmp_path / "sq_b" / "response.npz")
    for f in ("sq_c", "sq_b"):
        (a if f == "sq_c" else b).update(read_npz(tmp_path / f / "contact.npz")[0])
    for key in ("v_wheel", "qddot", "F"):
        scale = np.abs(b[key]).max()
        assert scale > 0
        np.testing.assert_allclose(a[key], b[key], rtol=0, atol=1e-8 * scale)


CAP_FULL = np.array([[2e-7, 5e-8], [5e-8, 1.5e-7]])   # F: two circuits coupled electrically


@pytest.mark.parametrize("R, L", [
    (np.array([800.0, 3e3]), np.array([0.0, 2.0])),        # R and RL
    (np.array([np.inf, 3e3]), np.array([0.0, 2.0])),       # open and RL
    (np.array([0.0, 1e3]), np.array([0.0, 0.0])),          # short and R
])
def test_full_capacitance_matrix(R, L):
    """A full C (e.g. the piezo stage's residual capacitance of a truncated model): the state space
    (time-domain elimination) equals eq (4) ((Y + sC)⁻¹ in the frequency domain), and the
    open wheel is the physical K_E + α C⁻¹ αᵀ on the mass matrix."""
    f_short, Th, phi, _ = _modal()
    z = np.array([2e-3, 1e-3, 5e-4])
    b = cs.blocks(f_short, z, phi, Th, CAP_FULL, R, L)
    f = np.linspace(20.0, 400.0, 41)
    D = cs.dynamic_stiffness(f, f_short, z, Th, CAP_FULL, R, L)
    H_imp = np.einsum("ia,pij,jb->pab", phi, np.linalg.inv(D), phi)
    np.testing.assert_allclose(cs.receptance_ss(b, f), H_imp, rtol=1e-8,
                               atol=1e-12 * np.abs(H_imp).max())
    op = cs.blocks(f_short, np.zeros(3), phi, Th, CAP_FULL, np.full(2, np.inf), np.zeros(2))
    w2o = sla.eigh(KE + ALPHA @ np.linalg.solve(CAP_FULL, ALPHA.T), M, eigvals_only=True)
    np.testing.assert_allclose(_oscillatory_freqs(op), np.sqrt(w2o) / (2 * np.pi), rtol=1e-9)


def test_twin_pairs_are_rotated_to_the_partner_seen_at_the_contact():
    """A 3D solver's (2,0) pair comes in an arbitrary rotation: the cos partner is
    recovered, with Θ_j ∝ cos 2θ_j, and the sin partner has no lateral contact motion."""
    c = 15
    theta = 2 * np.pi * np.arange(c) / c
    cos_m = {"phi": np.array([0.03, 0.006]), "Th": 0.1 * np.cos(2 * theta)}
    sin_m = {"phi": np.array([0.0, 0.0]), "Th": 0.1 * np.sin(2 * theta)}
    a = 0.7                                    # arbitrary rotation of the pair
    ca, sa = np.cos(a), np.sin(a)
    coupling = {"f_short_hz": np.array([360.0, 360.5]), "m_nd": np.array([2, 2]),
                "n_nc": np.zeros(2, int), "family": np.array(["axial", "axial"]),
                "phi_contact": np.array([ca * cos_m["phi"] - sa * sin_m["phi"],
                                         sa * cos_m["phi"] + ca * sin_m["phi"]]),
                "Theta": np.array([ca * cos_m["Th"] - sa * sin_m["Th"],
                                   sa * cos_m["Th"] + ca * sin_m["Th"]]),
                "CS_F": np.full(c, 5e-9)}
    out = cs.align_twins(coupling)
    np.testing.assert_array_equal(out["is_cos"], [True, False])
    np.testing.assert_allclose(out["phi_contact"][0], cos_m["phi"], atol=1e-15)
    np.testing.assert_allclose(out["Theta"][0], cos_m["Th"], atol=1e-15)
    assert abs(out["phi_contact"][1, 0]) < 1e-15
    # into a wheelset mode with half its energy in wheel 1 and the opposite sign
    modes = {"f_hz": np.array([363.0]), "zeta": np.array([1e-3]), "m_nd": np.array([2]),
             "n_nc": np.array([0]), "family": np.array(["axial"]),
             "phi_contact": -cos_m["phi"][None] / np.sqrt(2), "wheel1_share": np.array([0.5])}
    b, f = cs.wheel_model(modes, coupling, np.full(c, np.inf), np.zeros(c))
    np.testing.assert_allclose(b.Theta[0], -cos_m["Th"] / np.sqrt(2), atol=1e-15)
    assert f[0] == pytest.approx(360.25)
    _, fb = cs.wheel_model(modes, coupling, np.full(c, np.inf), np.zeros(c), freq="bare")
    assert fb[0] == 363.0


def test_wheelset_pair_shares_one_wheel_mode():
    """The axle splits a wheel's (0,0) into a symmetric and an antisymmetric wheelset mode,
    each with half its energy in wheel 1: both take Θ/√2 of the one piezo-wheel mode, and
    the patches' frequency shift f_short/f_free (free wheel without patches) on each."""
    c = 15
    th = np.full(c, 0.02)
    coupling = {"f_short_hz": np.array([215.0]), "m_nd": np.array([0]), "n_nc": np.array([0]),
                "family": np.array(["axial"]), "phi_contact": np.array([[0.05, 0.0]]),
                "Theta": th[None], "CS_F": np.full(c, 5e-9)}
    modes = {"f_hz": np.array([221.0, 230.0]), "zeta": np.full(2, 1e-3), "m_nd": np.zeros(2, int),
             "n_nc": np.zeros(2, int), "family": np.array(["axial"] * 2),
             "phi_contact": np.array([[0.05, 0.0], [-0.05, 0.0]]) / np.sqrt(2),
             "wheel1_share": np.array([0.5, 0.5])}
    free = {"f_hz": np.array([220.0]), "m_nd": np.array([0]), "n_nc": np.array([0]),
            "family": np.array(["axial"])}
    b, f = cs.wheel_model(modes, coupling, np.full(c, np.inf), np.zeros(c), free_wheel=free)
    np.testing.assert_allclose(f, [221.0 * 215 / 220, 230.0 * 215 / 220])
    np.testing.assert_allclose(b.Theta, np.array([th, -th]) / np.sqrt(2))
