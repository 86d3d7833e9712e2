"""Squeal regime map (pipeline.squeal.regimes) on the synthetic wheel and track of test_squeal.

The map's fastest root is checked against an independent full eigendecomposition
of the same linearised system (pipeline.squeal.linear.stability), its regime against the
transient it predicts, and its outputs against the contract the figure reads.
"""

import numpy as np
import pytest
from test_squeal import modes_dict, sdof, track_dict

from pipeline.core import io
from pipeline.core.parallel import openblas_threads
from pipeline.squeal import fig24_regimes as regimes_figure
from pipeline.squeal import inputs as sq_inputs
from pipeline.squeal import linear as sq_linear
from pipeline.squeal import model as sq_model
from pipeline.squeal import operating_point as opmod
from pipeline.squeal import rank_one, regimes
from pipeline.squeal import run as sq_run

CASE = '[case]\nname = "t"\nwhy = "test"\n[operating_point]\n'


@pytest.fixture(scope="module")
def tree(tmp_path_factory):
    d = tmp_path_factory.mktemp("regimes")
    tr = track_dict()
    A, B, C = sdof(15.0, 4e8, 1.5e4)  # a stiffer lateral rail: the "bending only" stand-in
    tr.update({"A_lat_bending": A, "B_lat_bending": B, "C_lat_bending": C})
    io.write_npz(d / "modes.npz", modes_dict(), io.provenance())
    io.write_npz(d / "statespace.npz", tr, io.provenance())
    (d / "case.toml").write_text(CASE + 'friction_slope = "prescribed"\nprescribed_slope = -2.0\n'
                                 'rail_model = "rigid"\n')
    return d


def _variants(tree):
    modes, _ = io.read_npz(tree / "modes.npz")
    p = sq_inputs.with_contact_point(sq_inputs.load_params(), modes)
    tr, _ = io.read_npz(tree / "statespace.npz")
    return regimes.variants(modes, tr, p, {}), sq_inputs.as_printed_contact(p)


@pytest.mark.parametrize("slope", [-8.0, -2.0, 5.0])
def test_fastest_root_matches_the_full_eigendecomposition(tree, slope):
    vs, base = _variants(tree)
    for v in vs:
        row = regimes.evaluate(v, slope, base)
        c = opmod.with_creep_factor(base, opmod.creep_factor_for_slope(base, slope))
        model = sq_model.Model(v.model.wheel, v.model.track, c)
        eig = [e for e in sq_linear.stability(model) if e["f_hz"] > 1.0]
        top = eig[0]
        assert row["sigma_max_per_s"] == pytest.approx(top["sigma_per_s"], rel=1e-9, abs=1e-9)
        assert row["f_fastest_hz"] == pytest.approx(top["f_hz"], rel=1e-9)
        # the eigenvector by inverse iteration against numpy's, through the outputs
        rs = sq_model.real_system(model)
        Acl = rs.A + rs.B @ sq_model.contact_jacobian(model) @ rs.C[:2]
        lam, V = np.linalg.eig(Acl)
        j = int(np.argmin(np.abs(lam - (top["sigma_per_s"] + 2j * np.pi * top["f_hz"]))))
        y = rs.C @ V[:, j]
        ratio = abs(y[4]) / abs(y[2])
        assert row["vr_over_vw"] == pytest.approx(ratio, rel=1e-6, abs=1e-12)
        assert row["wheel_mode_fastest"] == top["mode"]


def _with_unreached(wheel, f_file, f_hz, zeta) -> dict:
    """A coupled-wheel state space (pipeline.scenarios.coupled's layout: [q̇, q] of the
    retained modes first) with extra oscillators the contact force does not reach, as a
    mode's antisymmetric twin with the circuit combinations that drive only it."""
    Aw, Bw, Cv, Cd = wheel.state_space()
    n, N = wheel.n, Aw.shape[0]
    k = 2 * len(f_hz)
    A = np.zeros((N + k, N + k))
    A[:N, :N] = Aw
    for i, (f, z) in enumerate(zip(f_hz, zeta, strict=True)):
        w, j = 2 * np.pi * f, N + 2 * i
        A[j : j + 2, j : j + 2] = [[-2 * z * w, -w * w], [1.0, 0.0]]
    pad = np.zeros((2, k))
    return {"A": A, "B": np.vstack([Bw, np.zeros((k, 2))]), "C_vel": np.hstack([Cv, pad]),
            "C_disp": np.hstack([Cd, pad]), "A_qdd": np.hstack([Aw[:n], np.zeros((n, k))]),
            "B_qdd": Bw[:n], "f_hz": f_file, "index": wheel.index}


def test_unreached_states_keep_their_roots_and_the_map_point_its_values(tree):
    """The per-slope problems without the states the contact cannot reach give the map
    point of the full matrix: the fastest root to 1e-9 (a fixed root where it is the
    least damped), its eigenvector's outputs to 1e-6, the same labels and counts."""
    vs0, base = _variants(tree)
    modes, _ = io.read_npz(tree / "modes.npz")
    p = sq_inputs.with_contact_point(sq_inputs.load_params(), modes)
    tr, _ = io.read_npz(tree / "statespace.npz")
    # twins of (2,0) and (3,0); the second is the least damped root of all
    f_tw, z_tw = [366.0, 975.0], [0.002, 1e-6]
    ss = _with_unreached(vs0[0].model.wheel, modes["f_hz"], f_tw, z_tw)
    vs = [v for v in regimes.variants(modes, tr, p, {"tw": {"added": None, "wheel_ss": ss}})
          if v.shunt == "tw:coupled"]
    assert len(vs) == 3
    slow = -z_tw[1] * 2 * np.pi * f_tw[1]
    fixed_root_fastest = False
    for v in vs:
        reached = regimes.reachable_part(v.rs)
        assert reached is not None and reached.fixed.size == 2 * len(f_tw)
        assert np.allclose(np.sort(np.abs(reached.fixed)),
                           np.repeat(2 * np.pi * np.array(f_tw), 2), rtol=1e-9)
        for slope in (-8.0, -2.0, 5.0, 11.7):
            full, red = regimes.evaluate(v, slope, base), regimes.evaluate(v, slope, base, reached)
            for k in ("sigma_max_per_s", "f_fastest_hz"):
                assert red[k] == pytest.approx(full[k], rel=1e-9, abs=1e-9), (v.rail_model, slope)
            assert red["vr_over_vw"] == pytest.approx(full["vr_over_vw"], rel=1e-6, abs=1e-12)
            for k in ("wheel_mode_fastest", "label_fastest", "regime", "n_unstable"):
                assert red[k] == full[k], (v.rail_model, slope, k)
            fixed_root_fastest |= red["sigma_max_per_s"] == pytest.approx(slow, rel=1e-9)
    assert fixed_root_fastest  # the fixed-root path was taken at least once
    # a wheel whose every mode moves at the contact: nothing to split off
    assert all(regimes.reachable_part(v.rs) is None for v in vs0)


def test_regimes_and_rail_margin(tree):
    vs, base = _variants(tree)
    by = {(v.rail_model, v.shunt): v for v in vs}
    rigid = regimes.evaluate(by[("rigid", "none")], -2.0, base)
    assert rigid["vr_over_vw"] == 0.0 and rigid["rail_margin"] == 0.0
    assert rigid["regime"] == "wheel" and rigid["label_fastest"] == rigid["wheel_mode_fastest"]
    rising = regimes.evaluate(by[("head_roll", "none")], 11.7, base)
    assert rising["regime"] == "stable" and rising["rail_margin"] == 0.0
    # the rail margin is |c| max Re Y_rail of the rail's own state space
    f = regimes.RAIL_MARGIN_F_HZ
    row = regimes.evaluate(by[("head_roll", "none")], -8.0, base)
    y = sq_linear.rail_mobility(by[("head_roll", "none")].model.track, f)
    assert row["rail_margin"] == pytest.approx(-row["c_N_s_per_m"] * y.real.max(), rel=1e-12)


def test_map_point_agrees_with_the_transient(tree, tmp_path):
    """The paper-like case (rigid rail, slope -2): the transient squeals at the map's root."""
    out = tmp_path / "run"
    sq_run.run_scenario(tree / "modes.npz", tree / "statespace.npz", sq_inputs.PARAMS, out,
                        t_end_s=0.6,
                case_path=tree / "case.toml")
    s = io.read_json(out / "summary.json")
    vs, base = _variants(tree)
    v = next(x for x in vs if x.rail_model == "rigid" and x.shunt == "none")
    row = regimes.evaluate(v, -2.0, base)
    assert row["regime"] == "wheel"
    assert s["fastest_unstable_mode"] == row["wheel_mode_fastest"]
    assert s["fastest_growth_rate_per_s"] == pytest.approx(row["sigma_max_per_s"], rel=1e-9)
    # the limit cycle: the spectral peak of the wheel's lateral velocity at the fastest root
    assert s["spectral_peak_1_hz"] == pytest.approx(row["f_fastest_hz"], rel=0.02)


def test_main_writes_the_contract_and_the_figure(tree, tmp_path):
    out = tmp_path / "regimes"
    regimes.run_map(tree / "modes.npz", tree / "statespace.npz", sq_inputs.PARAMS,
                    tree / "case.toml",
                 out, bench=tmp_path / "bench.json")
    m = io.read_json(out / "map.json")
    need = {"slope", "c_N_s_per_m", "rail_model", "shunt", "sigma_max_per_s", "f_fastest_hz",
            "label_fastest", "vr_over_vw", "rail_margin", "regime"}
    assert m["rows"] and all(need <= set(r) for r in m["rows"])
    assert {r["rail_model"] for r in m["rows"]} == set(opmod.RAIL_MODELS)
    s = io.read_json(out / "summary.json")
    assert s["paper_case_rail_model"] == "rigid"
    assert s["paper_case_slope"] == pytest.approx(-2.0, abs=1e-9)
    assert s["as_printed_slope"] == pytest.approx(
        sq_inputs.as_printed_contact(sq_inputs.with_contact_point(sq_inputs.load_params(),
                                                            modes_dict())).slope_0)
    slopes = sorted({r["slope"] for r in m["rows"]})
    assert slopes[0] <= s["as_printed_slope"] and slopes[-1] >= s["table1_slope"]
    # the marked slopes are exact grid points
    for key in ("as_printed_slope", "paper_case_slope", "table1_slope"):
        assert min(abs(x - s[key]) for x in slopes) < 1e-9
    assert io.read_json(tmp_path / "bench.json")["regimes_wall_s"] > 0
    # eq 1 read as a loss factor halves the wheel's damping: on the rigid rail the
    # fastest root (an isolated axial mode) grows faster by zeta omega / 2 of that mode
    z = s["paper_case__none__zeta__sigma_max_per_s"]
    lf = s["paper_case__none__loss_factor__sigma_max_per_s"]
    lab = s["paper_case__none__zeta__label_fastest"]
    md = modes_dict()
    i = [f"{m}_{n}" for m, n in zip(md["m_nd"], md["n_nc"], strict=True)].index(lab)
    assert lf - z == pytest.approx(0.5 * md["zeta"][i] * 2 * np.pi * md["f_hz"][i], rel=0.05)
    fig = regimes_figure.figure(out / "map.json", tmp_path / "fig24.png")
    assert fig.stat().st_size > 10_000


def test_forked_workers_give_the_serial_rows(tree):
    vs, base = _variants(tree)
    slopes = [-8.0, -2.0, 3.0]
    assert regimes.compute(vs, slopes, base, workers=2) == regimes.compute(vs, slopes, base,
                                                                          workers=1)


def test_a_named_scenario_without_its_coupled_wheel_is_an_error(tree, tmp_path):
    from pipeline.core.errors import ResultError

    r = tmp_path / "results"
    io.write_json(r / "scenarios" / "c1.json", {"zeta_added_2_0": 0.02}, io.provenance())
    with pytest.raises(ResultError, match="coupled/c1/wheel_ss.npz: missing"):
        regimes.load_scenarios(["c1"], r)


def test_parts_assemble_to_the_map_computed_at_once(tree, tmp_path):
    """`squeal regimes-part` + `squeal regimes --parts` (the Makefile's way) = `run_map`."""
    from pipeline.__main__ import main as pipeline_main

    common = ["--modes", str(tree / "modes.npz"), "--params", str(sq_inputs.PARAMS),
              "--operating-point", str(tree / "case.toml")]
    part = tmp_path / "parts" / "none.json"
    assert pipeline_main(["squeal", "regimes-part", *common, "--track",
                          str(tree / "statespace.npz"), "--out", str(part)]) == 0
    assert pipeline_main(["squeal", "regimes", *common, "--parts", str(part),
                          "--out", str(tmp_path / "assembled")]) == 0
    regimes.run_map(tree / "modes.npz", tree / "statespace.npz", sq_inputs.PARAMS,
                    tree / "case.toml", tmp_path / "once")
    for f in ("map.json", "summary.json"):
        a, b = io.read_json(tmp_path / "assembled" / f), io.read_json(tmp_path / "once" / f)
        for d in (a, b):
            d.pop("_provenance")
            d.pop("map_wall_s", None)
        assert a == b


def test_assemble_orders_rail_then_group_and_refuses_a_stale_part(tree):
    modes, _ = io.read_npz(tree / "modes.npz")
    p = sq_inputs.with_contact_point(sq_inputs.load_params(), modes)
    pc = sq_inputs.with_contact_point(sq_inputs.load_params(sq_inputs.PARAMS, tree / "case.toml"),
                                      modes)
    slopes = [float(s) for s in regimes.slopes_with(regimes.marks_of(p, pc))]

    def part(group, shunts):
        rows = [{"rail_model": r, "shunt": s, "slope": x, "regime": "stable",
                 "sigma_max_per_s": -1.0, "f_fastest_hz": 1.0, "label_fastest": "0_0",
                 "vr_over_vw": 0.1}
                for r in opmod.RAIL_MODELS for s in shunts for x in slopes]
        return {"group": group, "rows": rows, "slopes": slopes, "damping_reading": {},
                "wall_s": 1.0}

    parts = [part("none", ["none"]), part("c1", ["c1:added", "c1:coupled"])]
    mp, summ = regimes.assemble(parts, p, pc)
    order = list(dict.fromkeys((r["rail_model"], r["shunt"]) for r in mp["rows"]))
    assert order == [(r, s) for r in opmod.RAIL_MODELS for s in ("none", "c1:added", "c1:coupled")]
    assert summ["map_wall_s"] == 2.0 and summ["n_points"] == len(mp["rows"])
    stale = part("c1", ["c1:added"])
    stale["slopes"] = slopes[:-1]
    with pytest.raises(Exception, match="another slope grid"):
        regimes.assemble([parts[0], stale], p, pc)
    with pytest.raises(Exception, match="must come first"):
        regimes.assemble(parts[::-1], p, pc)


def _random_system(n=40, seed=5):
    """A stable real system with two inputs and two outputs (a stand-in for the reached block)."""
    rng = np.random.default_rng(seed)
    A = rng.normal(size=(n, n)) - 8.0 * np.eye(n)
    return A, rng.normal(size=(n, 2)), rng.normal(size=(2, n))


def _declines_along(A, B, C, js) -> int:
    """Follow the roots of A + B J C along ``js`` as the map does (LAPACK's where the iteration
    declines); check every accepted step against LAPACK's eigenvalues, each within 1e-10 of a
    computed root and one computed root per eigenvalue. Return the number of declines."""
    track = rank_one.RankOne.of(A, B, C, js[0])
    declined = 0
    for J in js:
        z = track.roots(J)
        ref = np.linalg.eigvals(A + B @ J @ C)
        if z is None:
            declined += 1
            track.restart(ref)
            continue
        gap = np.abs(ref[:, None] - z[None, :])
        assert np.all(gap.min(axis=1) <= 1e-10 * np.abs(ref).max()), J
        assert len(set(gap.argmin(axis=1))) == ref.size
    return declined


def test_rank_one_roots_are_lapacks_along_a_slope_sweep():
    """The secular-equation roots, followed from slope to slope, against LAPACK's eigenvalues of
    A + B J C at every step, with J of the contact's form."""
    A, B, C = _random_system()
    k_h = 3.0
    js = [np.array([[c, 0.4 * k_h * (1 + 0.1 * c)], [0.0, k_h]]) for c in np.linspace(-6, 6, 61)]
    assert _declines_along(A, B, C, js) <= 3  # it is the fast path, not the exception


def _system_with_unreached_states():
    """:func:`_random_system` and a decoupled block of six states that the outputs see but
    neither input reaches."""
    A1, B1, C1 = _random_system()
    rng = np.random.default_rng(11)
    A2 = rng.normal(size=(6, 6)) - 5.0 * np.eye(6)
    A = np.block([[A1, np.zeros((40, 6))], [np.zeros((6, 40)), A2]])
    return A, np.vstack([B1, np.zeros((6, 2))]), np.hstack([C1, rng.normal(size=(2, 6))])


def test_rank_one_deflates_the_states_the_contact_does_not_reach():
    """Six states that neither input reaches (a decoupled block, as the circuits of the coupled
    wheel that the contact does not excite): their roots stay on their poles, are deflated, and
    the sweep stays on the fast path, every root within 1e-10 of LAPACK's."""
    A, B, C = _system_with_unreached_states()
    k_h = 3.0
    js = [np.array([[c, 0.4 * k_h], [0.0, k_h]]) for c in np.linspace(-6, 6, 41)]
    # the fast path stays the rule (without deflation it declined on 25 of these 41 points; the
    # few declines left are where two of the reached roots nearly meet, as in the sweep above)
    assert _declines_along(A, B, C, js) <= len(js) // 10


def test_rank_one_vectors_are_eigenvectors_of_every_root_the_deflated_ones_included():
    """The secular equation's eigenvectors V (z − Λ)⁻¹ u, and those of the roots left on their
    poles (six states the contact sees but does not reach: not the poles' own vectors), each
    satisfy (A + B J C) x = z x to 1e-10; a row subset is those rows of the whole vectors."""
    A, B, C = _system_with_unreached_states()
    k_h = 3.0
    track = rank_one.RankOne.of(A, B, C, np.array([[-1.0, 0.4 * k_h], [0.0, k_h]]))
    J = np.array([[2.5, 0.4 * k_h], [0.0, k_h]])
    z = track.roots(J)
    assert z is not None
    assert np.count_nonzero(np.isin(z, track.lam)) >= 6   # the deflated roots sit on poles
    X = track.vectors(z, J)
    M = A + B @ J @ C
    res = np.linalg.norm(M @ X - X * z, axis=0) / (np.linalg.norm(M, 2) * np.linalg.norm(X, axis=0))
    assert res.max() < 1e-10
    assert np.abs(track.vectors(z, J, slice(0, 10)) - X[:10]).max() <= 1e-13 * np.abs(X).max()


def test_rank_one_declines_a_jacobian_of_another_form_and_an_iteration_it_cannot_trust(
        monkeypatch):
    A, B, C = _random_system()
    J = np.array([[-2.0, 1.0], [0.0, 3.0]])
    track = rank_one.RankOne.of(A, B, C, J)
    assert track.roots(np.array([[-2.0, 1.0], [0.0, 3.5]])) is None  # another k_h
    assert track.roots(np.array([[-2.0, 1.0], [0.1, 3.0]])) is None  # not the contact's form
    monkeypatch.setattr(rank_one, "MAX_STEPS", 0)
    assert track.roots(np.array([[-1.0, 1.0], [0.0, 3.0]])) is None


def test_the_map_with_roots_followed_from_slope_to_slope_is_the_map_solved_slope_by_slope(
        tree, monkeypatch):
    """compute() follows each variant's roots along the slopes (pipeline.squeal.rank_one); every
    point solved on its own with LAPACK gives the same labels and regimes, and the same numbers
    to 1e-9. With the iteration refused everywhere, compute() falls back to LAPACK."""
    vs, base = _variants(tree)
    slopes = regimes.slopes_with({}, np.arange(-9.0, 6.01, 0.5))
    rows = regimes.compute(vs, slopes, base, workers=1)
    with openblas_threads(1):  # as compute() runs LAPACK, so that the fallback is bitwise
        ref = [regimes.evaluate(v, float(s), base, regimes.reachable_part(v.rs))
               for v in vs for s in slopes]
    assert len(rows) == len(ref)
    for a, b in zip(rows, ref, strict=True):
        for k, x in b.items():
            if isinstance(x, str):
                assert a[k] == x, (k, b["slope"])
            else:
                assert a[k] == pytest.approx(x, rel=1e-9, abs=1e-9), (k, b["slope"])
    monkeypatch.setattr(rank_one, "MAX_STEPS", 0)
    assert regimes.compute(vs, slopes, base, workers=1) == ref
