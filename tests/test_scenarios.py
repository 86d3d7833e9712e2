"""Scenario files (pipeline.scenarios): validation, resolution, and the case-4 split."""

from pathlib import Path

import numpy as np
import pytest

from pipeline.__main__ import main as pipe
from pipeline.core.errors import ParameterError, ResultError
from pipeline.core.io import provenance
from pipeline.scenarios import coupled as cs
from pipeline.scenarios import resolve as sc
from pipeline.scenarios.schema import load
from pipeline.scenarios.write_resolved import write as write_resolved

ROOT = Path(__file__).resolve().parents[1]
FILES = sorted((ROOT / "params" / "scenarios").glob("*.toml"))

# a stand-in for results/piezo/summary.json: key names of the contract, made-up values
PIEZO = {
    "R_opt_R_2_0_ohm": 2.5e4, "R_opt_RL_2_0_ohm": 2.1e3, "L_opt_RL_2_0_H": 11.0,
    "R_opt_RL_3_0_ohm": 6.0e2, "L_opt_RL_3_0_H": 1.5,
    **{f"zeta_added_case{k}_{m}_0": 0.01 * k + 0.001 * m for k in range(1, 5) for m in (2, 3)},
}

HEAD = 'description = "t"\npaper_case = 1\npatches = true\n'


def _toml(tmp_path, body, name="s.toml"):
    p = tmp_path / name
    p.write_text(HEAD + body)
    return p


def _group(shunt="RL", mode="[2, 0]", circuits=None, extra=""):
    circuits = list(range(15)) if circuits is None else circuits
    m = f"target_mode = {mode}\n" if mode else ""
    return f'[[group]]\nshunt = "{shunt}"\n{m}circuits = {circuits}\n{extra}'


def test_the_five_scenario_files_are_valid_and_resolve():
    names = {p.stem for p in FILES}
    assert {"baseline", "case1_rl_2_0", "case2_rl_3_0", "case3_r_2_0", "case4_rl_multi"} <= names
    for p in FILES:
        res = sc.resolve(load(p), PIEZO)
        s = res.scenario
        if s.patches:
            assert np.all(np.isfinite(res.R_ohm)) and np.all(res.R_ohm > 0)
            assert set(res.zeta_added) == {(2, 0), (3, 0)}
        else:
            assert s.paper_case == 0 and not res.zeta_added


def test_resolution_per_circuit():
    c4 = sc.resolve(load(ROOT / "params/scenarios/case4_rl_multi.toml"), PIEZO)
    g2 = [1, 4, 6, 7, 8, 9, 11, 14]
    assert np.all(c4.L_H[g2] == 11.0) and np.all(c4.R_ohm[g2] == 2.1e3)
    rest = sorted(set(range(15)) - set(g2))
    assert np.all(c4.L_H[rest] == 1.5) and np.all(c4.R_ohm[rest] == 6.0e2)
    assert c4.zeta_added == pytest.approx({(2, 0): 0.042, (3, 0): 0.043})
    c3 = sc.resolve(load(ROOT / "params/scenarios/case3_r_2_0.toml"), PIEZO)
    assert np.all(c3.L_H == 0) and np.all(c3.R_ohm == 2.5e4)


def test_case4_split_is_the_optimal_one_against_the_node_lines():
    s = load(ROOT / "params/scenarios/case4_rl_multi.toml")
    from pipeline.piezo.design import suggest_split  # the piezo stage's rule (its package)

    theta = s.circuit_angles_rad()
    A, B = suggest_split(theta, 2, 3, 8)
    groups = {g.mode: sorted(g.circuits) for g in s.groups}
    assert groups[(2, 0)] == A and groups[(3, 0)] == B
    assert len(A) == 8 and len(B) == 7
    s2, s3 = np.cos(2 * theta) ** 2, np.cos(3 * theta) ** 2   # each circuit's coupling share
    # Σ cos² mθ_j over 15 equispaced circuits is 15/2 (2m not a multiple of 15)
    assert s2.sum() == pytest.approx(7.5) and s3.sum() == pytest.approx(7.5)
    best = s2[A].sum() + s3[B].sum()
    # brute force over all C(15, 8) = 6435 splits: none is better
    import itertools
    for pick in itertools.combinations(range(15), 8):
        rest = sorted(set(range(15)) - set(pick))
        assert s2[list(pick)].sum() + s3[rest].sum() <= best + 1e-12
    # and it is much better than an arbitrary split (first 8 / last 7)
    assert best > s2[:8].sum() + s3[8:].sum() + 1.0
    # mirror symmetric about the contact point (θ → −θ maps circuit j to 15 − j)
    assert {(15 - j) % 15 for j in A} == set(A)


@pytest.mark.parametrize("body, match", [
    (_group(mode="[2]"), "must be \\[m, n\\]"),
    (_group(mode="[42, 0]"), "unknown mode"),
    (_group(circuits=list(range(14))), "missing circuit 14"),
    (_group(circuits=list(range(15))) + _group(mode="[3, 0]", circuits=[3]),
     "circuit 3 is tuned twice"),
    (_group(circuits=list(range(16))), "circuit 15 does not exist"),
    (_group(extra="R_ohm = -5.0\n"), "R_ohm = -5.0 must be positive"),
    (_group(extra="L_H = 0.0\n"), "L_H = 0.0 must be positive"),
    (_group(extra="detune_L = 0.0\n"), "detune_L = 0.0 must be positive"),
    (_group(shunt="RC"), "not one of"),
    (_group(mode=None), "needs target_mode"),
    (_group(extra="colour = 1\n"), "unknown parameter 'colour'"),
])
def test_bad_scenarios_give_one_line_errors(tmp_path, body, match):
    with pytest.raises(ParameterError, match=match) as e:
        load(_toml(tmp_path, body))
    assert "\n" not in str(e.value)


def test_unknown_mode_for_the_shunt_design(tmp_path):
    s = load(_toml(tmp_path, _group(mode="[4, 0]")))
    with pytest.raises(ParameterError, match="no shunt design for mode \\(4, 0\\)"):
        sc.resolve(s, PIEZO)


def test_shunted_scenario_needs_the_piezo_results(tmp_path):
    s = load(_toml(tmp_path, _group()))
    with pytest.raises(ResultError, match="piezo/summary.json"):
        sc.resolve(s, None)


def test_detuning_and_overrides(tmp_path):
    s = load(_toml(tmp_path, _group(extra="detune_L = 1.05\n")))
    res = sc.resolve(s, PIEZO)
    assert np.allclose(res.L_H, 11.0 * 1.05) and np.allclose(res.R_ohm, 2.1e3)
    s = load(_toml(tmp_path, _group(extra="R_ohm = 1000.0\nL_H = 3.0\n")))
    res = sc.resolve(s, PIEZO)
    assert np.allclose(res.L_H, 3.0) and np.allclose(res.R_ohm, 1e3)


def test_added_damping_goes_to_the_axial_mode_only():
    res = sc.resolve(load(ROOT / "params/scenarios/case1_rl_2_0.toml"), PIEZO)
    m = np.array([0, 2, 2, 3, 2])
    n = np.array([0, 0, 0, 0, 1])
    fam = np.array(["axial", "radial", "axial", "axial", "axial"])
    z = sc.added_zeta_vector(res, m, n, fam)
    np.testing.assert_allclose(z, [0, 0, 0.012, 0.013, 0])
    with pytest.raises(ResultError, match="not in the modal model"):
        sc.added_zeta_vector(res, m[:2], n[:2], fam[:2])


def test_cli_writes_nothing_on_bad_input(tmp_path, capsys):
    bad = _toml(tmp_path, _group(circuits=[0, 1]))
    out = tmp_path / "out" / "r.json"
    assert pipe(["scenarios", "resolve", "--scenario", str(bad), "--out", str(out)]) == 2
    assert "missing circuit 2" in capsys.readouterr().err
    assert not out.exists()


def _tiny_modes(path):
    from pipeline.core.io import provenance, write_npz
    n, s = 4, 3
    arrays = {"f_hz": np.array([300.0, 363.0, 972.0, 1500.0]),
              "zeta": np.array([1e-3, 1e-3, 1e-3, 1e-4]),
              "m_nd": np.array([0, 2, 3, 4]), "n_nc": np.array([0, 0, 0, 2]),
              "family": np.array(["axial"] * 4), "phi_contact": np.ones((n, 2)),
              "surf_r": np.ones(s), "surf_y": np.zeros(s), "surf_len": np.ones(s),
              "surf_normal": np.ones((s, 2)), "surf_face": np.array(["a"] * s),
              "surf_u": np.ones((n, s, 3))}
    return write_npz(path, arrays, provenance())


def test_damp_writes_the_papers_method_modal_file(tmp_path):
    from pipeline.core.contracts import check_modes
    from pipeline.core.io import read_npz, write_json
    piezo = tmp_path / "piezo.json"
    write_json(piezo, PIEZO)
    resolved = tmp_path / "c4.json"
    modes = _tiny_modes(tmp_path / "modes.npz")
    c4 = ROOT / "params/scenarios/case4_rl_multi.toml"
    assert pipe(["scenarios", "resolve", "--scenario", str(c4),
                 "--piezo", str(piezo), "--out", str(resolved)]) == 0
    out = tmp_path / "c4" / "modes.npz"
    assert pipe(["scenarios", "damp", "--resolved", str(resolved), "--modes", str(modes),
                 "--out", str(out)]) == 0
    arrays, prov = read_npz(out)
    check_modes(arrays)
    np.testing.assert_allclose(arrays["zeta"], [1e-3, 1e-3 + 0.042, 1e-3 + 0.043, 1e-4])
    assert str(resolved) in prov["inputs"] and str(modes) in prov["inputs"]


def _one_mode_coupling(K2=0.04, f=363.0, C=5e-9, c=15):
    """One axial (2,0) mode coupled equally to c identical circuits: total K² = K2."""
    w = 2 * np.pi * f
    th = np.sqrt(K2 * C / c) * w          # Σ_j Θ_j²/(C ω²) = K²
    return {"f_short_hz": np.array([f]), "m_nd": np.array([2]), "n_nc": np.array([0]),
            "family": np.array(["axial"]), "phi_contact": np.array([[0.03, 0.005]]),
            "Theta": np.full((1, c), th), "CS_F": np.full(c, C)}


def test_paper_method_damping_of_an_optimal_R_shunt():
    """Single mode, all circuits resistive at R = 1/(C ω) (the R-shunt optimum of Hagood &
    von Flotow for K² ≪ 1): the peak of |H/H_static| is 2/K², so ζ_added = K²/4
    (ζ_eq = 1/(2 max|H/H_st|)), and the second implementation (coupled) agrees."""
    K2, C, f = 0.04, 5e-9, 363.0
    cp = _one_mode_coupling(K2, f, C)
    R = np.full(15, 1 / (C * 2 * np.pi * f))
    z = sc.paper_method_damping(cp, R, np.zeros(15), (2, 0))
    assert z == pytest.approx(K2 / 4, rel=0.05)
    z2 = cs.zeta_eq_frf(cp["f_short_hz"], [1e-3], cp["Theta"], cp["CS_F"], R, np.zeros(15), 0,
                        n_freq=3001, band=0.15) - 1e-3
    assert z == pytest.approx(z2, rel=1e-6)
    # open circuits only stiffen: Ω_D = Ω_E √(1+K²), and with the viscous term 2ζΩ_E ω and
    # H_static = φ²/Ω_E² (the definition) the peak gives ζ_eq = ζ √(1+K²): added ζ(√(1+K²) − 1)
    z_open = sc.paper_method_damping(cp, np.full(15, np.inf), np.zeros(15), (2, 0))
    assert z_open == pytest.approx(1e-3 * (np.sqrt(1 + K2) - 1), rel=1e-3)


def test_scenario_damping_from_its_own_circuits(tmp_path):
    from pipeline.core.io import read_json, write_json, write_npz
    cp = _one_mode_coupling()
    cp3 = {k: np.concatenate([v, v]) if k != "Theta" and k != "CS_F" else v for k, v in cp.items()}
    cp3["f_short_hz"] = np.array([363.0, 972.0])
    cp3["m_nd"] = np.array([2, 3])
    cp3["Theta"] = np.vstack([cp["Theta"], 0 * cp["Theta"]])   # (3,0) uncoupled
    write_npz(tmp_path / "c.npz", cp3, provenance())
    write_json(tmp_path / "p.json", PIEZO, provenance())
    out = write_resolved(ROOT / "params/scenarios/case3_r_2_0.toml", tmp_path / "p.json",
                         tmp_path / "r.json", tmp_path / "c.npz")
    d = read_json(out)
    assert d["added_damping_source"].startswith("reduced piezo model")
    assert d["zeta_added_2_0"] > 1e-3 and abs(d["zeta_added_3_0"]) < 1e-6   # (2,0) residual only


def test_circuit_angles_must_match_the_piezo_model():
    cp = _one_mode_coupling()
    cp["circuit_theta_rad"] = 2 * np.pi * np.arange(15) / 15 + 0.1     # patches rotated
    s = load(ROOT / "params/scenarios/case3_r_2_0.toml")
    with pytest.raises(ParameterError, match="circuit angles"):
        sc.resolve(s, PIEZO, cp)
    cp["circuit_theta_rad"] = 2 * np.pi * np.arange(15) / 15
    assert sc.resolve(s, PIEZO, cp).zeta_added[(2, 0)] > 0


def test_circuit_count_must_be_the_piezo_models(tmp_path, capsys):
    """A scenario with another number of circuits than the piezo model's patch circuits is
    refused with one line naming the scenario file (summary count, then coupling.npz)."""
    from pipeline.core.io import write_json, write_npz
    body = 'n_circuits = 14\n' + _group(shunt="R", circuits=list(range(14)))
    s = load(_toml(tmp_path, body))
    with pytest.raises(ParameterError, match=r"s\.toml: n_circuits = 14, but the piezo model "
                                              r"has 15 patch circuits \(results/piezo/summary"):
        sc.resolve(s, {**PIEZO, "n_circuits": 15})
    cp = _one_mode_coupling()                    # 15 circuits
    with pytest.raises(ParameterError, match=r"has 15 patch circuits \(results/piezo/coupling"):
        sc.resolve(s, PIEZO, cp)
    # through the command line: one line, exit 2, nothing written
    write_npz(tmp_path / "c.npz", cp, provenance())
    write_json(tmp_path / "p.json", PIEZO, provenance())
    out = tmp_path / "out" / "r.json"
    assert pipe(["scenarios", "resolve", "--scenario", str(tmp_path / "s.toml"), "--piezo",
                 str(tmp_path / "p.json"), "--coupling", str(tmp_path / "c.npz"),
                 "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert "s.toml" in err and "14" in err and len(err.splitlines()) == 1
    assert not out.exists()
    # the matching count resolves
    assert sc.resolve(load(_toml(tmp_path, _group(shunt="R", mode="[2, 0]"))), PIEZO, cp).zeta_added
