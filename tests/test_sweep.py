"""Parameter sweeps (pipeline.squeal.sweep): same numbers serially and on a Dask LocalCluster.

Tiny synthetic case: three wheel modes (made-up but physical values), one RL
circuit coupled to the (2,0) mode, a rigid rail, the project's curving file.
"""

import csv
import io
from pathlib import Path

import numpy as np
import pytest

from pipeline.core.errors import ParameterError
from pipeline.core.io import provenance, read_json, read_npz, write_json, write_npz
from pipeline.squeal import fig23_detuning, sweep
from pipeline.squeal.sweep_table import csv_text

ROOT = Path(__file__).resolve().parents[1]
CURVING = ROOT / "params" / "curving.toml"
pytest.importorskip("pipeline.squeal.integrator", reason="the squeal integrator is absent")

F = np.array([300.0, 363.0, 972.0])
CS = 5e-9                      # F: clamped capacitance of the circuit
K2 = 0.04                      # coupling of (2,0)


@pytest.fixture(scope="module")
def case(tmp_path_factory):
    d = tmp_path_factory.mktemp("sweep")
    n = 3
    modes = {"f_hz": F, "zeta": np.array([1e-3, 1e-3, 1e-3]), "m_nd": np.array([0, 2, 3]),
             "n_nc": np.zeros(n, int), "family": np.array(["axial"] * n),
             "phi_contact": np.array([[0.02, 0.004], [0.03, 0.006], [0.03, -0.005]]),
             "surf_r": np.ones(1), "surf_y": np.zeros(1), "surf_len": np.ones(1),
             "surf_normal": np.ones((1, 2)), "surf_face": np.array(["a"]),
             "surf_u": np.ones((n, 1, 3)), "contact_ry": np.array([0.46, 0.0134])}
    write_npz(d / "modes.npz", modes, provenance())
    wE = 2 * np.pi * F[1]
    theta = np.sqrt(K2 * CS) * wE                    # K² = Θ²/(C ω_E²)
    coupling = {"f_short_hz": F, "m_nd": modes["m_nd"], "n_nc": modes["n_nc"],
                "family": modes["family"], "phi_contact": modes["phi_contact"],
                "Theta": np.array([[0.0], [theta], [0.0]]), "CS_F": np.array([CS]),
                "f_open_hz": F * np.array([1, np.sqrt(1 + K2), 1])}
    write_npz(d / "coupling.npz", coupling, provenance())
    # Hagood & von Flotow tuning of the RL circuit (J. Sound Vib. 146 (1991) 243-268)
    delta, r = np.sqrt(1 + K2), np.sqrt(2 * K2) / (1 + K2)
    R, L = r / (CS * wE), 1 / (CS * (delta * wE) ** 2)
    write_json(d / "base.json", {"scenario": "base", "paper_case": 0, "patches": False,
                                 "R_ohm": [], "L_H": []}, provenance())
    write_json(d / "rl.json", {"scenario": "rl", "paper_case": 1, "patches": True,
                               "R_ohm": [R], "L_H": [L], "zeta_added_2_0": 0.02}, provenance())
    return d


def _ctx(d):
    return sweep.context(d / "modes.npz", None, CURVING, [d / "base.json", d / "rl.json"],
                         d / "coupling.npz")


def test_serial_and_local_cluster_give_identical_tables(case):
    ctx = _ctx(case)
    tasks = (sweep.grid("curving", ["base", "rl"], gamma2=[3e-3, 8e-3], speed_m_s=[8.0, 16.0])
             + sweep.grid("detuning", ["rl"], detune_L=[0.95, 1.0, 1.05]))
    for i, t in enumerate(tasks):
        t["index"] = i
    serial = sweep.run_serial(ctx, tasks)
    dask = sweep.run_dask(ctx, tasks, n_workers=1, processes=True)
    assert csv_text(serial) == csv_text(dask)     # bit for bit
    assert len(serial) == len(tasks)
    assert all(np.isfinite(r["sigma_max_per_s"]) for r in serial)


def test_curving_points_from_the_secular_equation_are_lapacks(case, monkeypatch):
    """A curving point's roots, labels and fastest eigenvector come from the rank-one solver
    (pipeline.squeal.rank_one), started at the params' own creepage and speed; every metric
    equals the LAPACK decomposition's (the same keys, numbers to 1e-9), whichever points
    were evaluated before."""
    ctx = _ctx(case)
    pts = sweep.grid("curving", ["base", "rl"], gamma2=[2e-3, 5e-3, 1e-2], speed_m_s=[5.0, 20.0])
    sweep._RANK_ONE.clear()
    with monkeypatch.context() as m:   # the fast path, not LAPACK's decomposition
        m.setattr(sweep, "stability", lambda *a, **k: pytest.fail("LAPACK path taken"))
        fast = [sweep.evaluate(ctx, t) for t in pts]
        backwards = [sweep.evaluate(ctx, t) for t in reversed(pts)][::-1]
    assert len(sweep._RANK_ONE) == 2   # one solver per system (scenario)
    assert backwards == fast
    for t, f in zip(pts, fast, strict=True):
        ref = sweep._stability_metrics(sweep._model(ctx, t["scenario"], t["gamma2"],
                                                    t["speed_m_s"]))
        assert set(ref) <= set(f) and ref["n_unstable"] == f["n_unstable"]
        for k, x in ref.items():
            assert f[k] == pytest.approx(x, rel=1e-9, abs=1e-9), (k, t)


def test_added_damping_shifts_the_mode_by_zeta_omega(case):
    """Paper's method: ζ + Δζ on (2,0) moves its eigenvalue by Δζ ω (an isolated mode's
    σ = −ζ ω); the contact couples the modes, so 10 % is allowed."""
    ctx = _ctx(case)
    for g, v in ((3e-3, 8.0), (8e-3, 16.0)):
        b = sweep.evaluate(ctx, {"index": 0, "study": "curving", "scenario": "base",
                                 "gamma2": g, "speed_m_s": v})
        s = sweep.evaluate(ctx, {"index": 0, "study": "curving", "scenario": "rl",
                                 "gamma2": g, "speed_m_s": v})
        shift = b["sigma_per_s_2_0"] - s["sigma_per_s_2_0"]
        assert shift == pytest.approx(0.02 * 2 * np.pi * F[1], rel=0.10)


def test_detuning_the_inductance_costs_damping(case):
    """Coupled model, single RL circuit on (2,0) with Hagood & von Flotow's tuning:
    ζ_eq = 1/(2 max|H/H_st|), what that tuning maximises, is largest at the design L
    and falls for ±5 %; and it is of the order of the tuned-RL value √K²/2 (Hagood &
    von Flotow 1991). The least eigenvalue damping is not maximal there (its optimum,
    where the two eigenvalues coalesce, lies below the H∞ tuning): the sweep shows both."""
    ctx = _ctx(case)
    r = {f: sweep.evaluate(ctx, {"index": 0, "study": "detuning", "scenario": "rl",
                                 "detune_L": f}) for f in (0.95, 1.0, 1.05)}
    z = {f: v["zeta_eq_2_0"] for f, v in r.items()}
    assert z[1.0] > z[0.95] and z[1.0] > z[1.05]
    assert 0.5 * np.sqrt(K2) / 2 < z[1.0] < 1.5 * np.sqrt(K2) / 2
    assert r[0.95]["zeta_least_2_0"] > r[1.05]["zeta_least_2_0"]


def test_a_detuning_wheel_is_measured_once_for_both_operating_cases_and_only_for_its_inputs(
        case, tmp_path):
    """The wheel + circuits of a detuning point, and its wheel-only metrics, do not depend on
    the operating case: a process that runs the study for both cases builds each wheel once.
    Another coupling file is another wheel, and what the cache returns is what a fresh
    process computes."""
    task = {"index": 0, "study": "detuning", "scenario": "rl", "detune_L": 1.0}
    wheel_only = ("zeta_least_2_0", "zeta_eq_2_0")
    sweep._WHEELS.clear()
    printed = sweep.evaluate(_ctx(case), task)
    ctx_paper = sweep.context(case / "modes.npz", None, CURVING,
                              [case / "base.json", case / "rl.json"], case / "coupling.npz",
                              case_path=ROOT / "params" / "paper_case.toml")
    paper = sweep.evaluate(ctx_paper, task)
    assert len(sweep._WHEELS) == 1
    assert all(paper[k] == printed[k] for k in wheel_only)
    assert paper["sigma_max_per_s"] != printed["sigma_max_per_s"]  # the case still matters
    arr, prov = read_npz(case / "coupling.npz")
    stronger = {k: np.asarray(arr[k]) for k in arr}
    stronger["Theta"] = 1.2 * stronger["Theta"]
    write_npz(tmp_path / "coupling.npz", stronger, prov)
    other = sweep.evaluate(sweep.context(case / "modes.npz", None, CURVING,
                                         [case / "base.json", case / "rl.json"],
                                         tmp_path / "coupling.npz"), task)
    assert len(sweep._WHEELS) == 2
    assert other["zeta_eq_2_0"] > printed["zeta_eq_2_0"]  # more coupling, more damping
    sweep._WHEELS.clear()
    assert sweep.evaluate(ctx_paper, task) == paper


def test_outputs_csv_json_and_figure(case, tmp_path):
    out = sweep.run_study("detuning", case / "modes.npz", None, CURVING,
                          [case / "base.json", case / "rl.json"], tmp_path / "d.csv",
                          coupling=case / "coupling.npz", serial=True,
                          detune_L=np.array([0.95, 1.0, 1.05]))
    fig23_detuning.figure(out, tmp_path / "d.png")  # Fig 23 is drawn from the CSV alone
    rows = list(csv.DictReader(io.StringIO(out.read_text())))
    assert {r["metric"] for r in rows} >= {"sigma_max_per_s", "zeta_least_2_0", "squeal"}
    assert {r["scenario"] for r in rows} == {"rl"}          # the unshunted one is skipped
    rec = read_json(tmp_path / "d.json")
    assert rec["n_points"] == 3 and rec["_provenance"]["params"]["executor"] == "serial"
    assert (tmp_path / "d.png").stat().st_size > 5000


def test_one_command_draws_the_figure_of_both_cases(case, tmp_path):
    """``<options> --then <options>`` (how Make draws a figure of both operating cases in one
    process) runs the action once per option set; a bad second set is refused by the
    parser before the first runs, so nothing is drawn."""
    from pipeline.__main__ import main

    csv_ = sweep.run_study("detuning", case / "modes.npz", None, CURVING, [case / "rl.json"],
                           tmp_path / "d.csv", coupling=case / "coupling.npz", serial=True,
                           detune_L=np.array([0.95, 1.05]))
    a, b = tmp_path / "a.png", tmp_path / "b.png"
    with pytest.raises(SystemExit):
        main(["squeal", "fig23", "--sweep", str(csv_), "--out", str(a), "--then", "--bogus"])
    assert not a.exists()
    assert main(["squeal", "fig23", "--sweep", str(csv_), "--out", str(a),
                 "--then", "--sweep", str(csv_), "--out", str(b)]) == 0
    assert a.read_bytes() == b.read_bytes()


def test_bad_axes_and_studies():
    with pytest.raises(ParameterError, match="expected lo:hi:n"):
        sweep._axis("1:2")
    with pytest.raises(ParameterError, match="unknown study"):
        sweep.grid("nonsense", ["a"])


def test_an_existing_cluster_by_its_address_gives_the_same_table(case):
    """--scheduler tcp://host:port: the client connects to a cluster it did not start."""
    from distributed import LocalCluster

    ctx = _ctx(case)
    tasks = sweep.grid("detuning", ["rl"], detune_L=[0.97, 1.03])
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                      dashboard_address=":0", silence_logs=40) as cluster:
        remote = sweep.run_dask(ctx, tasks, scheduler=cluster.scheduler_address)
    assert csv_text(remote) == csv_text(sweep.run_serial(ctx, tasks))


def test_per_scenario_parts_merge_to_the_table_of_all_scenarios_at_once(case, tmp_path):
    """The Makefile runs a study one scenario per part: the merged table is the same, bitwise."""
    from pipeline.core.errors import ResultError
    from pipeline.squeal import sweep_merge

    axes = {"gamma2": np.array([3e-3, 8e-3]), "speed_m_s": np.array([5.0, 15.0])}
    both = sweep.run_study("curving", case / "modes.npz", None, CURVING,
                           [case / "base.json", case / "rl.json"], tmp_path / "all.csv",
                           serial=True, **axes)
    parts = [sweep.run_study("curving", case / "modes.npz", None, CURVING, [case / f"{s}.json"],
                             tmp_path / "parts" / f"{s}.csv", serial=True, **axes)
             for s in ("base", "rl")]
    merged = sweep_merge.merge(parts, tmp_path / "merged.csv")
    assert merged.read_text() == both.read_text()
    assert read_json(tmp_path / "merged.json")["n_points"] == 8
    # a part of other settings, or one altered after it was written, is refused
    other = sweep.run_study("curving", case / "modes.npz", None, CURVING, [case / "rl.json"],
                            tmp_path / "other" / "rl.csv", serial=True,
                            gamma2=np.array([3e-3]), speed_m_s=np.array([5.0]))
    with pytest.raises(ResultError, match="other study settings"):
        sweep_merge.merge([parts[0], other], tmp_path / "bad.csv")
    parts[1].write_text(parts[1].read_text().replace("rl", "rl2"))
    with pytest.raises(ResultError, match="checksum"):
        sweep_merge.merge(parts, tmp_path / "bad.csv")
