"""The squeal stage (pipeline.squeal: model, integrator, analysis, actions) on synthetic data.

The fixtures follow pipeline/core/contracts.py exactly (modes.npz and statespace.npz
layouts), so the same code paths run as on the modal and track stages' results.
"""

import json
import math

import numpy as np
import pytest

from pipeline.__main__ import main as dispatch
from pipeline.core import io
from pipeline.core.errors import ParameterError
from pipeline.squeal import analysis as sq_analysis
from pipeline.squeal import bench as sq_bench
from pipeline.squeal import contact as ct
from pipeline.squeal import fig13_velocity, fig14a_spectrum
from pipeline.squeal import inputs as sq_inputs
from pipeline.squeal import integrator as sq_integ
from pipeline.squeal import linear as sq_linear
from pipeline.squeal import model as sq_model
from pipeline.squeal import run as sq_run
from pipeline.squeal import sensitivity as sq_sens

# --- fixtures ----------------------------------------------------------------------

#: (m, n, family, f_hz, phi2, phi3): a light synthetic wheel (mass-normalised, kg^-1/2)
ROWS = [
    (0, -1, "rigid", 0.0, 0.03, 0.03),
    (1, 0, "axial", 150.0, 0.02, 0.004),
    (2, 0, "axial", 363.0, 0.05, 0.008),
    (0, 0, "axial", 420.0, 0.04, 0.006),
    (3, 0, "axial", 972.0, 0.06, 0.012),
    (2, 1, "axial", 1650.0, 0.05, 0.01),
    (4, 0, "axial", 1750.0, 0.07, 0.015),
    (1, 0, "radial", 2100.0, 0.01, 0.08),
    (5, 0, "axial", 2650.0, 0.07, 0.02),
]


def modes_dict(rows=ROWS, zeta=None):
    n, s = len(rows), 3
    if zeta is None:
        zeta = [0.001 if r[1] == 0 else 0.01 if r[1] == 1 else 1e-4 for r in rows]  # eq 1
    return {
        "f_hz": np.array([r[3] for r in rows], float),
        "zeta": np.array(zeta, float),
        "m_nd": np.array([r[0] for r in rows]),
        "n_nc": np.array([r[1] for r in rows]),
        "family": np.array([r[2] for r in rows]),
        "phi_contact": np.array([[r[4], r[5]] for r in rows], float),
        "surf_r": np.ones(s),
        "surf_y": np.zeros(s),
        "surf_len": np.ones(s),
        "surf_normal": np.ones((s, 2)),
        "surf_face": np.array(["tread"] * s),
        "surf_u": np.zeros((n, s, 3)),
        "contact_ry": np.array([0.46, 0.0134]),  # the synthetic wheel's contact point r_c, x_c (m)
    }


def sdof(m, k, c):
    """Rail as mass m (kg) on spring k (N/m) and damper c (N s/m); state [y, v]."""
    return (np.array([[0.0, 1.0], [-k / m, -c / m]]), np.array([[0.0], [1.0 / m]]), np.eye(2))


TRACK = {"lat": (15.0, 5e7, 1.5e4), "vert": (30.0, 3.5e8, 8.75e4)}


def track_dict():
    out = {"f_hz": np.array([100.0]), "H_lat": np.array([0j]), "H_vert": np.array([0j])}
    for d, (m, k, c) in TRACK.items():
        A, B, C = sdof(m, k, c)
        out.update({f"A_{d}": A, f"B_{d}": B, f"C_{d}": C})
    return out


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    d = tmp_path_factory.mktemp("squeal")
    io.write_npz(d / "modes.npz", modes_dict(), io.provenance())
    io.write_npz(d / "statespace.npz", track_dict(), io.provenance())
    return d


def table1_params(case=None):
    """Table 1's parameters with the synthetic wheel's contact point."""
    return sq_inputs.with_contact_point(sq_inputs.load_params(sq_inputs.PARAMS, case), modes_dict())


def table1():
    return sq_inputs.contact_from_params(table1_params())


def one_mode_model(f_hz, zeta, phi2, phi3=0.0, track=None):
    w = sq_model.Wheel(
        f_hz=np.array([f_hz]),
        zeta=np.array([zeta]),
        phi=np.array([[phi2, phi3]]),
        labels=["2_0"],
        index=np.array([0]),
        n_file=1,
    )
    return sq_model.Model(w, track or sq_model.Track.rigid(), table1())


def closed_form_roots(model):
    """s² + (2ζω + a φ2²) s + (ω² + b φ2 φ3 + c φ3²) = 0 (module card, rigid rail)."""
    c = model.contact
    a, b, k = c.slope_0 * c.N / c.law.V, c.mu2_0 * model.k_h, model.k_h
    w, z = model.wheel.omega[0], model.wheel.zeta[0]
    p2, p3 = model.wheel.phi[0]
    return np.roots([1.0, 2 * z * w + a * p2 * p2, w * w + b * p2 * p3 + k * p3 * p3])


# --- wheel state space, eq 2-3 -------------------------------------------------------


def test_wheel_state_space_eq2_3():
    m = sq_inputs.load_wheel(modes_dict(), 3000.0)
    assert "0_-1_rigid" not in m.labels and m.n == len(ROWS) - 1
    A, B, Cv, Cd = m.state_space()
    lam = np.sort_complex(np.linalg.eigvals(A))
    w, z = m.omega, m.zeta
    expect = np.sort_complex(
        np.concatenate([-z * w + 1j * w * np.sqrt(1 - z * z), -z * w - 1j * w * np.sqrt(1 - z * z)])
    )
    np.testing.assert_allclose(lam, expect, rtol=1e-10)
    # static response: x = −A⁻¹ B f gives displacement Σ φφᵀ/ω² f (modal flexibility)
    x = -np.linalg.solve(A, B @ np.array([1.0, 0.0]))
    assert Cd @ x == pytest.approx((m.phi.T * (1 / w**2)) @ m.phi[:, 0], rel=1e-10)
    assert np.allclose(Cv @ x, 0.0)


def test_diagonal_form_round_trip(files):
    model, _, _ = sq_inputs.build(files / "modes.npz", files / "statespace.npz", sq_inputs.PARAMS)
    dg = sq_integ.diagonalise(model)
    rs = sq_model.real_system(model)
    x = np.random.default_rng(1).normal(size=rs.A.shape[0])
    z = sq_integ.x_to_z(dg, x)
    np.testing.assert_allclose(sq_integ.z_to_x(dg, z, len(x)), x, atol=1e-12)
    np.testing.assert_allclose((dg.Cz @ z).real, rs.C @ x, rtol=1e-10, atol=1e-12)


def test_real_product_is_the_real_part_of_the_complex_product():
    """Re(Z W) from the interleaved real view (complex or real W, a column selection of Z
    as real_states takes it) equals numpy's complex product, to rounding."""
    rng = np.random.default_rng(3)
    Z = rng.normal(size=(50, 9)) + 1j * rng.normal(size=(50, 9))
    for W in (rng.normal(size=(5, 4)) + 1j * rng.normal(size=(5, 4)), rng.normal(size=(5, 4))):
        Zs = Z[:, [0, 2, 3, 7, 8]]  # not contiguous in memory
        ref = (Zs @ W).real
        got = sq_integ._real_product(Zs, W)
        np.testing.assert_allclose(got, ref, rtol=0, atol=1e-14 * np.abs(ref).max())


def test_real_projection_is_the_states_times_the_matrix(files):
    """x(t) W from the diagonal coordinates (what the modal filter reads) equals the paper-basis
    states of real_states times W, on a short multi-mode transient with wheel and track."""
    model, p, _ = sq_inputs.build(
        files / "modes.npz", files / "statespace.npz", sq_inputs.PARAMS, f_max_hz=1000.0
    )
    dt, every = sq_integ.choose_step(sq_integ.top_frequency(model), 25600.0, 40.0)
    dg = sq_integ.diagonalise(model)
    n_x = sq_model.real_system(model).A.shape[0]
    x0 = np.zeros(n_x)
    x0[: model.wheel.n] = model.wheel.phi[:, 0] * 0.05
    resp = sq_integ.simulate(model, 0.01, dt, every, z0=sq_integ.x_to_z(dg, x0), dg=dg)
    W = np.random.default_rng(4).normal(size=(n_x, 3))
    ref = sq_integ.real_states(dg, resp, n_x) @ W
    got = sq_integ.real_projection(dg, resp, W)
    np.testing.assert_allclose(got, ref, rtol=0, atol=1e-12 * np.abs(ref).max())


# --- one mode: linear stability in closed form ----------------------------------------


@pytest.mark.parametrize("phi3", [0.0, 0.006])
def test_one_mode_eigenvalue_closed_form(phi3):
    model = one_mode_model(400.0, 1e-3, 0.05, phi3)
    lam = [e["sigma_per_s"] + 2j * np.pi * e["f_hz"] for e in sq_linear.stability(model)]
    root = [r for r in closed_form_roots(model) if r.imag > 0][0]
    assert lam[0] == pytest.approx(root, rel=1e-9)


def _envelope_ratio(resp, t1, t2, t3, t4):
    v = resp.Y[:, 2]
    a = np.max(np.abs(v[(resp.t >= t1) & (resp.t < t2)]))
    b = np.max(np.abs(v[(resp.t >= t3) & (resp.t < t4)]))
    return b / a


def test_one_mode_grows_exactly_when_theory_says_and_saturates():
    """Negative friction slope vs modal damping: σ = −(2ζω + φ2² μ2' N/V)/2 (closed form)."""
    c = table1()
    w, phi2 = 2 * np.pi * 400.0, 0.05
    zeta_crit = -(phi2**2) * c.slope_0 * c.N / c.law.V / (2 * w)
    assert zeta_crit > 0  # falling friction: a critical damping exists
    dt, every = 1 / 25600, 1
    for zeta, grows in ((0.5 * zeta_crit, True), (1.5 * zeta_crit, False)):
        model = one_mode_model(400.0, zeta, phi2)
        sigma = -(2 * zeta * w + phi2**2 * c.slope_0 * c.N / c.law.V) / 2
        assert (sigma > 0) == grows
        resp = sq_integ.simulate(model, 1.2 if grows else 0.2, dt, every, impulse=1e-6)
        if grows:
            # early growth at the closed-form rate (linear phase, band-passed envelope)
            q = resp.Y[:, 2] / phi2
            t_lin = resp.t[np.argmax(np.abs(resp.Y[:, 0]) > 0.01 * c.gamma0 * c.law.V)]
            s_tr, _, _ = sq_analysis.growth_rate(q, 1 / dt, 400.0, t_lin, 20 / (2 * np.pi * t_lin))
            assert s_tr == pytest.approx(sigma, rel=0.03)
            # saturation: the last two 0.1 s windows have the same amplitude (limit cycle),
            # bounded by the steady sliding velocity scale γ2 V
            assert _envelope_ratio(resp, 1.0, 1.1, 1.1, 1.2) == pytest.approx(1.0, abs=0.02)
            assert np.max(np.abs(resp.Y[resp.t > 1.0, 0])) < 3 * c.gamma0 * c.law.V
        else:
            ratio = _envelope_ratio(resp, 0.0, 0.05, 0.15, 0.2)
            assert ratio == pytest.approx(math.exp(sigma * 0.15), rel=0.05)


# --- energy bookkeeping ---------------------------------------------------------------


def _energy(model, dg, resp, rs):
    """Mechanical energy of wheel modes, SDOF rails and the contact spring (J)."""
    q, qd, _ = sq_integ.modal_histories(model, dg, resp)
    w = np.zeros(model.wheel.n_file)
    w[model.wheel.index] = model.wheel.omega
    zeta = np.zeros(model.wheel.n_file)
    zeta[model.wheel.index] = model.wheel.zeta
    E = 0.5 * np.sum(qd**2 + (w * q) ** 2, axis=1)
    D = np.sum(2 * zeta * w * qd**2, axis=1)
    # rail states: rebuild y, v from the outputs (rows 4, 5 velocity) and the Hertz spring
    return E, D, q, qd


@pytest.mark.parametrize("friction", [False, True])
def test_energy_bookkeeping_damped_run(friction):
    """E(T) − E(0) = −∫ dissipation − ∫ u2 Δv2 (friction power) for wheel + rails + contact.

    Without friction (μ_stat → 0: the damped, unforced run) the energy of wheel modes,
    rails and the Hertz spring only decays by the modal and rail damping; with the
    falling friction it may grow, by exactly the friction power −u2 Δv2.
    """
    rows = [r for r in ROWS if 0 < r[3] <= 1000.0]
    wheel = sq_inputs.load_wheel(modes_dict(rows), 1000.0)
    tr = track_dict()
    track = sq_model.Track(
        tr["A_lat"], tr["B_lat"], tr["C_lat"], tr["A_vert"], tr["B_vert"], tr["C_vert"]
    )
    c = table1()
    if not friction:
        import dataclasses

        c = dataclasses.replace(c, law=dataclasses.replace(c.law, mu_stat=1e-12))
    model = sq_model.Model(wheel, track, c)
    dt = 1 / 102400
    dg = sq_integ.diagonalise(model)
    n = wheel.n
    rs = sq_model.real_system(model)
    x0 = np.zeros(rs.A.shape[0])
    x0[:n] = 0.01 * wheel.phi[:, 0] / np.linalg.norm(wheel.phi[:, 0])  # wheel moving
    x0[2 * n] = 1e-6  # rail displaced
    resp = sq_integ.simulate(model, 0.05, dt, 1, z0=sq_integ.x_to_z(dg, x0), dg=dg)
    Ew, Dw, q, _ = _energy(model, dg, resp, rs)
    (ml, kl, cl), (mv, kv, cv) = TRACK["lat"], TRACK["vert"]
    # rail displacements: integrate the rail velocities is unnecessary, the real states are
    # recovered from the complex ones at each stored sample (track blocks have full states)
    X = np.array(
        [
            sq_integ.z_to_x(dg, np.concatenate([zw, zt]), rs.A.shape[0])
            for zw, zt in zip(resp.Zw, _track_states(model, dg, resp), strict=True)
        ]
    )
    yl, vl, yv, vv = X[:, 2 * n], X[:, 2 * n + 1], X[:, 2 * n + 2], X[:, 2 * n + 3]
    dy3 = resp.Y[:, 1]
    E = Ew + 0.5 * (ml * vl**2 + kl * yl**2 + mv * vv**2 + kv * yv**2) + 0.5 * model.k_h * dy3**2
    P = -Dw - cl * vl**2 - cv * vv**2 - resp.U[:, 0] * resp.Y[:, 0]
    from scipy.integrate import cumulative_trapezoid

    W = cumulative_trapezoid(P, resp.t, initial=0.0)
    drift = np.max(np.abs(E - E[0] - W)) / np.max(E)
    if not friction:
        assert E[-1] < 0.9 * E[0]  # it loses energy ...
    assert drift < 2e-3  # ... exactly as much as is dissipated


def _track_states(model, dg, resp):
    """Track part of the complex state at every stored sample."""
    return resp.Zt


# --- production vs the straightforward reference ----------------------------------------


def test_production_agrees_with_solve_ivp(files):
    model, p, _ = sq_inputs.build(
        files / "modes.npz", files / "statespace.npz", sq_inputs.PARAMS, f_max_hz=1000.0
    )
    dt, every = sq_integ.choose_step(sq_integ.top_frequency(model), 25600.0, 40.0)
    dg = sq_integ.diagonalise(model)
    rs = sq_model.real_system(model)
    x0 = np.zeros(rs.A.shape[0])
    x0[: model.wheel.n] = model.wheel.phi[:, 0] * 0.05  # 50 mN s tap: nonlinear at once
    z0 = sq_integ.x_to_z(dg, x0)
    prod = sq_integ.simulate(model, 0.02, dt, every, z0=z0, dg=dg)
    ref, _ = sq_bench.simulate_reference(model, x0, 0.0, 0.02, prod.t)
    err = np.linalg.norm(prod.Y[:, 2] - ref[:, 2]) / np.linalg.norm(ref[:, 2])
    assert err < 0.01


# --- linear analysis vs transient on a multi-mode model -------------------------------------


def test_linear_growth_matches_transient(files):
    model, p, _ = sq_inputs.build(
        files / "modes.npz", files / "statespace.npz", sq_inputs.PARAMS, f_max_hz=3000.0
    )
    resp, dg, dt, every, fs = sq_integ.run_transient(model, p, t_end=0.6)
    stab = sq_linear.stability(model)
    unstable = [e for e in stab if e["sigma_per_s"] > 0]
    assert unstable, "the synthetic wheel must have unstable modes"
    assert all(e["mode"].endswith("_0") for e in unstable[:3])  # axial n = 0 modes
    q = sq_integ.modal_histories(model, dg, resp)[0]
    ana = sq_analysis.analyse(model, resp, q, stab, fs, dg)
    measured = [e for e in ana["unstable"] if np.isfinite(e["sigma_transient_per_s"])]
    assert measured
    assert len(measured) == len(ana["unstable"])
    for e in measured:
        assert e["sigma_transient_per_s"] == pytest.approx(e["sigma_per_s"], rel=0.10)
        if np.isfinite(e["sigma_bandpass_per_s"]):
            assert e["sigma_bandpass_per_s"] == pytest.approx(e["sigma_per_s"], rel=0.10)
    # the limit cycle oscillates near an unstable eigenfrequency (nonlinear shift < 15 %)
    f_unst = np.array([e["f_hz"] for e in unstable])
    assert np.min(np.abs(f_unst / ana["squeal_freq_hz"] - 1)) < 0.15


# --- stage, outputs and errors -----------------------------------------------------------


def test_stage_writes_contract_outputs(files, tmp_path):
    out = tmp_path / "squeal" / "baseline"
    damp = tmp_path / "damp.json"  # a JSON input is a result: it carries its provenance
    io.write_json(damp, {"zeta_added_2_0": 0.01, "scenario": "x"}, io.provenance())
    sq_run.run_scenario(
        files / "modes.npz",
        files / "statespace.npz",
        sq_inputs.PARAMS,
        out,
        added_damping=damp,
        f_max_hz=2000.0,
        t_end_s=0.05,
    )
    # the figures are their own actions, drawn from the run's files
    fig13_velocity.figure(out / "contact.npz", out / "linear.json",
                          tmp_path / "fig" / "fig13_velocity_time.png")
    fig14a_spectrum.figure(out / "contact.npz", out / "linear.json",
                           tmp_path / "fig" / "fig14a_velocity_spectrum.png")
    arr, prov = io.read_npz(out / "response.npz")
    con, prov_c = io.read_npz(out / "contact.npz")
    k = len(arr["t_s"])
    assert prov_c == prov and np.array_equal(con["t_s"], arr["t_s"])
    assert arr["q"].shape == arr["qdot"].shape == arr["qddot"].shape == (k, len(ROWS))
    assert con["v_wheel"].shape == con["v_rail"].shape == con["F"].shape == (k, 2)
    assert np.all(con["F"][:, 1] >= 0) and np.all(np.isfinite(arr["q"]))
    assert not arr["retained"][0] and np.all(arr["q"][:, 0] == 0)  # rigid mode dropped
    assert np.diff(arr["t_s"])[0] == pytest.approx(1 / 25600.0)
    assert prov["params"]["added_damping"] == {"2_0": 0.01}
    s = io.read_json(out / "summary.json")
    for key in (
        "squeal_freq_hz",
        "unstable_modes",
        "v_lat_wheel_rms_m_per_s",
        "hertz_a_m",
        "hertz_b_m",
        "k_hertz_n_per_m",
        "kalker_c22",
    ):
        assert key in s
    assert any(key.startswith("growth_rate_per_s_") for key in s)
    assert (tmp_path / "squeal" / "summary.json").exists()
    assert (tmp_path / "fig" / "fig13_velocity_time.png").exists()
    assert (tmp_path / "fig" / "fig14a_velocity_spectrum.png").exists()
    # qddot is the derivative of qdot (central differences at 25.6 kHz, low modes)
    j = 2
    dq = np.gradient(arr["qdot"][:, j], arr["t_s"])
    assert np.allclose(dq[5:-5], arr["qddot"][5:-5, j], rtol=0.05, atol=0.05 * np.abs(dq).max())


def test_added_damping_parsing():
    assert sq_inputs.parse_added_damping({"zeta_added_2_0": 0.02, "note": "x"}) == {"2_0": 0.02}
    assert sq_inputs.parse_added_damping(
        {"zeta_added_case4_3_0": 0.03, "zeta_added_case1_3_0": 4e-5, "K2_2_0": 0.1}, case=4
    ) == {"3_0": 0.03}
    with pytest.raises(ParameterError):
        sq_inputs.parse_added_damping({"2_0": 1.5})
    w = sq_inputs.load_wheel(modes_dict(), 3000.0, {"3_0": 0.02})
    assert w.zeta[w.labels.index("3_0")] == pytest.approx(0.021)
    with pytest.raises(ParameterError, match="9_0"):
        sq_inputs.load_wheel(modes_dict(), 3000.0, {"9_0": 0.02})


def _params_with(tmp_path, section, key, value):
    text = sq_inputs.PARAMS.read_text()
    import re

    text = re.sub(rf"(?m)^{key} = \S+", f"{key} = {value}", text)
    p = tmp_path / "bad.toml"
    p.write_text(text)
    return p


@pytest.mark.parametrize(
    "key,value",
    [
        ("normal_force_N", "-42e3"),
        ("normal_force_N", "0.0"),
        ("speed_m_s", "0.0"),
        ("speed_m_s", "-12.25"),
        ("lateral_creepage", "0.5"),
        ("lateral_creepage", "0.0"),
    ],
)
def test_bad_parameters_one_line(tmp_path, files, capsys, key, value):
    bad = _params_with(tmp_path, None, key, value)
    with pytest.raises(ParameterError) as exc:
        sq_inputs.load_params(bad)
    assert key in str(exc.value) and "\n" not in str(exc.value)
    out = tmp_path / "res" / "squeal" / "x"
    code = dispatch(
        ["squeal", "run", "--modes", str(files / "modes.npz"), "--params", str(bad),
         "--out", str(out)],
    )
    err = capsys.readouterr().err.strip()
    assert code == 2 and err.count("\n") == 0 and key in err
    assert not out.exists()


def test_bad_time_step():
    with pytest.raises(ParameterError, match="resolve"):
        sq_integ.check_step(1e-4, 10000.0, 25600.0)
    with pytest.raises(ParameterError, match="divide"):
        sq_integ.check_step(1 / 25600.0 / 7.5, 2000.0, 25600.0)
    with pytest.raises(ParameterError, match="positive"):
        sq_integ.check_step(-1e-6, 2000.0, 25600.0)
    assert sq_integ.check_step(1 / 204800, 10000.0, 25600.0) == 8
    h, s = sq_integ.choose_step(10000.0, 25600.0, 20.0)
    assert s == 8 and h <= 1 / (20 * 10000.0)


def test_diverging_run_stops_with_diagnostic(tmp_path, files, monkeypatch):
    """A vertical wheel mode with negative damping: the one-sided Hertz contact cannot
    limit it (friction only acts laterally), so the run must stop, writing nothing."""
    model = one_mode_model(400.0, -0.05, 0.002, 0.05)
    with pytest.raises(sq_integ.DivergenceError, match="diverged at t ="):
        sq_integ.simulate(model, 1.0, 1 / 25600, 1, impulse=1e-2)
    real = sq_inputs.load_wheel

    def negative(*a, **k):
        w = real(*a, **k)
        w.zeta[:] = -0.05
        w.phi[:, 0] *= 0.01
        w.phi[:, 1] = 0.05
        return w

    monkeypatch.setattr(sq_inputs, "load_wheel", negative)
    out = tmp_path / "squeal" / "runaway"
    with pytest.raises(sq_integ.DivergenceError):
        sq_run.run_scenario(
            files / "modes.npz",
            files / "statespace.npz",
            sq_inputs.PARAMS,
            out,
            f_max_hz=1000.0,
            t_end_s=1.0,
        )
    assert not (out / "response.npz").exists() and not (out / "summary.json").exists()
    assert not (out / "contact.npz").exists()


def test_table1_linearisation_makes_axial_modes_unstable():
    """Falling friction (μ2' < 0 at Table 1) destabilises a lightly damped n = 0 axial mode
    (ζ = 0.001, eq 1) but not a heavily damped one."""
    c = table1()
    assert c.slope_0 < 0
    light = one_mode_model(363.0, 0.001, 0.05, 0.008)
    heavy = one_mode_model(363.0, 0.2, 0.05, 0.008)
    assert sq_linear.stability(light)[0]["sigma_per_s"] > 0
    assert sq_linear.stability(heavy)[0]["sigma_per_s"] < 0
    assert ct.mu2_scalar(c.gamma0, c.law.V, c.law.mu_stat, c.law.K, c.law.c1, c.law.c2)[1] < 0


def test_nonlinear_hertz_option_same_linearisation():
    """F3 = N (1 + Δy3/δ0)^1.5 has slope k_h at Δy3 = 0: same eigenvalues, and it runs."""
    lin = one_mode_model(400.0, 1e-3, 0.05, 0.006)
    hz = sq_model.Model(lin.wheel, lin.track, lin.contact, "hertz")
    a, b = sq_linear.stability(lin)[0], sq_linear.stability(hz)[0]
    assert a["sigma_per_s"] == pytest.approx(b["sigma_per_s"], rel=1e-12)
    r1 = sq_integ.simulate(lin, 0.05, 1 / 25600, 1, impulse=1e-4)
    r2 = sq_integ.simulate(hz, 0.05, 1 / 25600, 1, impulse=1e-4)
    # tiny amplitudes: the two vertical laws agree to second order in Δy3/δ0
    np.testing.assert_allclose(r2.Y[:, 2], r1.Y[:, 2], rtol=0, atol=1e-3 * np.abs(r1.Y[:, 2]).max())


# --- production mode filter and the sensitivity study --------------------------------

#: free-wheelset rows shaped like the modal stage's file: two (1,0) axle-bending modes
#: below 150 Hz, (0,0) at 221 Hz, an uncoupled sin twin (phi = 0) and a rigid mode
LOW_ROWS = [
    (0, -1, "rigid", 0.0, 0.03, 0.0),
    (1, 0, "axial", 78.0, 0.058, -0.007),
    (1, 0, "axial", 127.0, 0.064, 0.008),
    (0, 0, "axial", 221.0, 0.046, 0.0),
    (1, -1, "axle", 257.0, 0.035, 0.009),
    (0, 1, "axial", 335.0, 0.035, 0.0),
    (2, 0, "axial", 363.0, 0.103, -0.003),
    (2, 0, "axial", 363.0, 0.0, 0.0),
    (3, 0, "axial", 972.0, 0.104, 0.003),
]


def test_production_mode_filter_keeps_every_excitable_mode_above_cutoff():
    """params/curving.toml's f_min drops exactly the coupled elastic modes below it."""
    p = sq_inputs.load_params()
    f_min, f_max = p["simulation.f_min_hz"], p["simulation.f_max_hz"]
    md = modes_dict(LOW_ROWS)
    w = sq_inputs.load_wheel(md, f_max, f_min_hz=f_min)
    coupled = np.abs(md["phi_contact"]).max(axis=1) > 0
    elastic = md["family"] != "rigid"
    expect = np.flatnonzero(coupled & elastic & (md["f_hz"] >= f_min) & (md["f_hz"] <= f_max))
    np.testing.assert_array_equal(w.index, expect)
    assert {"0_0", "2_0", "3_0"} <= set(w.labels)  # the paper's squealing modes stay
    assert 100.0 <= f_min < 221.0  # between the axle-bending modes and (0,0)


def test_rail_friction_eigenvalues_closed_form():
    """Rail mass m on spring k and damper r under the friction's negative damper c:
    m s² + (r + c) s + k = 0; unstable exactly when |c| > r (Nyquist: |c| Re Y = |c|/r > 1)."""
    base = one_mode_model(400.0, 1e-3, 0.05)
    c = base.contact.slope_0 * base.N / base.contact.law.V
    assert c < 0
    mr, k = 15.0, 5e7
    for r, unstable in ((0.5 * abs(c), True), (2.0 * abs(c), False)):
        A, B, C = sdof(mr, k, r)
        tr = sq_model.Track(A, B, C, A, B, C)
        roots = sq_linear.rail_friction_eigenvalues(base, tr)
        assert bool(roots) == unstable
        if unstable:
            s = [x for x in np.roots([mr, r + c, k]) if x.imag >= 0][0]
            assert roots[0][1] == pytest.approx(s.real, rel=1e-9)
            assert roots[0][0] == pytest.approx(s.imag / (2 * np.pi), rel=1e-9)
        Y = sq_linear.rail_mobility(tr, np.array([np.sqrt(k / mr) / (2 * np.pi)]))
        assert Y[0].real == pytest.approx(1 / r, rel=1e-9)  # at resonance Y = 1/r


def test_sensitivity_writes_table(files, tmp_path):
    out = tmp_path / "sens.json"
    sq_sens.sensitivity(
        files / "modes.npz", files / "statespace.npz", sq_inputs.PARAMS, out, t_end_s=0.02
    )
    res = json.loads(out.read_text())
    names = [r["variant"] for r in res["variants"]]
    assert "all_modes" in names and "fmin150_rigid_rail" in names
    assert set(res["skipped"]) == {n for n in sq_sens.SENSITIVITY_VARIANTS if "eta" in n}
    rigid = next(r for r in res["variants"] if r["variant"] == "all_modes_rigid_rail")
    assert rigid["v_lat_rail_rms_m_per_s"] == 0.0 and rigid["wheel_to_rail_lateral_rms"] is None


def test_relaxed_stability_limits():
    """τ → 0 gives the instantaneous loop's roots; a long lag removes the friction's effect."""
    model = one_mode_model(400.0, 1e-3, 0.05, 0.006)
    inst = sq_linear.stability(model)[0]
    fast = sq_linear.relaxed_stability(model, 1e-9)
    assert fast[0][2] == pytest.approx(inst["sigma_per_s"], rel=1e-4)
    assert fast[0][1] == pytest.approx(inst["f_hz"], rel=1e-6)
    # ωτ ≫ 1: the lagged force is ~ δu2/(iωτ), a stiffness, not a negative damper
    assert sq_linear.relaxed_stability(model, 1.0) == []


def test_coupled_wheel_truncated_like_bare_wheel_below_f_min():
    """A coupled state space (here: the bare wheel plus a decoupled circuit state) loses
    the same modes below f_min as the bare wheel: identical unstable eigenvalues."""
    rows = LOW_ROWS[1:]  # no rigid mode (a zero-frequency state has no placeholder here)
    md = modes_dict(rows)
    full = sq_model.Wheel(
        f_hz=md["f_hz"],
        zeta=md["zeta"],
        phi=md["phi_contact"],
        labels=[str(i) for i in range(len(rows))],
        index=np.arange(len(rows)),
        n_file=len(rows),
    )
    A, B, Cv, Cd = full.state_space()
    N = A.shape[0] + 1
    Ae = np.zeros((N, N))
    Ae[:-1, :-1], Ae[-1, -1] = A, -1e3
    pad = np.zeros((2, 1))
    ss = {
        "A": Ae,
        "B": np.vstack([B, [[0.0, 0.0]]]),
        "C_vel": np.hstack([Cv, pad]),
        "C_disp": np.hstack([Cd, pad]),
        "A_qdd": Ae[: len(rows)],
        "B_qdd": md["phi_contact"],
    }
    f_min = 150.0
    w_ss = sq_inputs.load_wheel(md, 1e4, ss=ss, f_min_hz=f_min)
    w_bare = sq_inputs.load_wheel(md, 1e4, f_min_hz=f_min)
    assert w_ss.ss["A"].shape[0] == 2 * int(np.sum(md["f_hz"] >= f_min)) + 1
    track = sq_inputs.load_track(track_dict())
    un = [
        sorted(
            (e["f_hz"], e["sigma_per_s"])
            for e in sq_linear.stability(sq_model.Model(w, track, table1()))
            if e["sigma_per_s"] > 0
        )
        for w in (w_ss, w_bare)
    ]
    assert un[1] and len(un[0]) == len(un[1])
    np.testing.assert_allclose(np.array(un[0]), np.array(un[1]), rtol=1e-8)


# --- creep relaxation (opt-in, module card "Creep relaxation") -----------------------


def _synthetic(files):
    return sq_inputs.build(
        files / "modes.npz", files / "statespace.npz", sq_inputs.PARAMS, f_max_hz=3000.0
    )


def test_relaxation_off_is_the_paper_kernel_unchanged(files):
    """Default and τ = 0 run the paper's kernel; values pinned from the code before the option."""
    model, p, _ = _synthetic(files)
    p = {**p, "simulation.impulse_lat_Ns": 1e-9}  # the tap of the pinned run
    resp, *_ = sq_integ.run_transient(model, p, t_end=0.08)
    again, *_ = sq_integ.run_transient(model, p, t_end=0.08, tau_s=0.0)
    assert np.array_equal(resp.Y, again.Y) and np.array_equal(resp.U, again.U)
    assert resp.u_end is None
    # printed by the pre-relaxation commit (24a95c9) on this synthetic case, dt = 1/76800 s
    assert resp.Y[100, 2] == pytest.approx(-6.243054902377526e-12, rel=1e-6)
    assert resp.U[100, 0] == pytest.approx(9.801275294012704e-09, rel=1e-6)
    assert resp.Y[2000, 2] == pytest.approx(0.0009666135001764874, rel=1e-6)
    assert resp.U[2000, 0] == pytest.approx(55.213516429206734, rel=1e-6)


def test_relaxation_length_to_zero_reproduces_instantaneous_law(files):
    """τ → 0: the relaxed transient converges to the paper's one, at first order in τ."""
    model, p, _ = _synthetic(files)
    dt, every = sq_integ.choose_step(sq_integ.top_frequency(model), 25600.0, 20)
    dg = sq_integ.diagonalise(model)
    imp = p["simulation.impulse_lat_Ns"]
    ref = sq_integ.simulate(model, 0.15, dt, every, impulse=imp, dg=dg)  # through saturation
    start = np.array([ref.U[0, 0], ref.U[0, 1], ref.U[0, 0]])  # same start as the paper's law
    err = []
    for tau in (1e-9, 1e-11):
        r = sq_integ.simulate(model, 0.15, dt, every, impulse=imp, dg=dg, tau_s=tau, u_start=start)
        err.append(np.max(np.abs(r.Y[:, 2] - ref.Y[:, 2])) / np.max(np.abs(ref.Y[:, 2])))
    assert err[1] < 1e-5
    # the discrete force is a lag of ~τ: error ∝ τ (ratio 100 for τ ratio 100)
    assert 30 < err[0] / err[1] < 300


def test_relaxed_one_mode_closed_form():
    """One mode, rigid rail, φ3 = 0: (s² + 2ζωs + ω²)(τs + 1) − κ s = 0, κ = −φ2² N μ2'/V.

    Routh-Hurwitz: unstable iff 2ζω < x_c = [−B + √(B² + 4τκ)]/(2τ), B = 1 + ω²τ² − κτ
    (x_c → κ as τ → 0: the instantaneous criterion).
    """
    c = table1()
    f, phi2 = 400.0, 0.05
    w = 2 * np.pi * f
    kappa = -(phi2**2) * c.slope_0 * c.N / c.law.V
    tau = c.hertz.a / c.law.V  # L = a
    B = 1 + (w * tau) ** 2 - kappa * tau
    zeta_c = (-B + math.sqrt(B * B + 4 * tau * kappa)) / (2 * tau) / (2 * w)
    assert zeta_c < 0.5 * kappa / (2 * w)  # the lag more than halves the critical damping
    for zeta, grows in ((0.9 * zeta_c, True), (1.1 * zeta_c, False)):
        model = one_mode_model(f, zeta, phi2)
        roots = np.roots([tau, 1 + 2 * zeta * w * tau, 2 * zeta * w + w * w * tau - kappa, w * w])
        osc = roots[np.argmax(roots.imag)]
        e = next(e for e in sq_linear.stability(model, tau) if e["f_hz"] > 0)
        assert e["sigma_per_s"] == pytest.approx(osc.real, rel=1e-6, abs=1e-6)
        assert e["f_hz"] == pytest.approx(osc.imag / (2 * np.pi), rel=1e-9)
        assert (e["sigma_per_s"] > 0) == grows
    # the transient grows at the closed-form rate (modal filter on [x, u2])
    model = one_mode_model(f, 0.2 * zeta_c, phi2)
    zeta = 0.2 * zeta_c
    roots = np.roots([tau, 1 + 2 * zeta * w * tau, 2 * zeta * w + w * w * tau - kappa, w * w])
    sigma = roots[np.argmax(roots.imag)].real
    stab = sq_linear.stability(model, tau)
    dt = 1 / 25600
    resp = sq_integ.simulate(model, 0.3, dt, 1, impulse=1e-6, tau_s=tau)
    dg = sq_integ.diagonalise(model)
    q = sq_integ.modal_histories(model, dg, resp)[0]
    ana = sq_analysis.analyse(model, resp, q, stab, 1 / dt, dg)
    assert ana["unstable"][0]["sigma_transient_per_s"] == pytest.approx(sigma, rel=0.02)
    # and decays at 1.5 ζ_c
    model = one_mode_model(f, 1.5 * zeta_c, phi2)
    resp = sq_integ.simulate(model, 0.2, dt, 1, impulse=1e-6, tau_s=tau)
    assert _envelope_ratio(resp, 0.0, 0.05, 0.15, 0.2) < 1.0


def test_relaxed_linear_growth_matches_relaxed_transient(files):
    """With creep relaxation (L = a): eigenvalues of [x, u2] against the early transient growth."""
    model, p, _ = _synthetic(files)
    tau = sq_model.relaxation_time(model, 1.0)
    stab = sq_linear.stability(model, tau)
    inst = [e for e in sq_linear.stability(model) if e["sigma_per_s"] > 0]
    unstable = [e for e in stab if e["sigma_per_s"] > 0]
    assert unstable and unstable[0]["sigma_per_s"] < 0.8 * inst[0]["sigma_per_s"]
    resp, dg, dt, every, fs = sq_integ.run_transient(model, p, t_end=0.6, tau_s=tau)
    q = sq_integ.modal_histories(model, dg, resp)[0]
    ana = sq_analysis.analyse(model, resp, q, stab, fs, dg)
    assert len(ana["unstable"]) == len(unstable)
    for e in ana["unstable"]:
        assert e["sigma_transient_per_s"] == pytest.approx(e["sigma_per_s"], rel=0.10)
    f_unst = np.array([e["f_hz"] for e in unstable])
    assert np.min(np.abs(f_unst / ana["squeal_freq_hz"] - 1)) < 0.15
    assert ana["lc_rms_drift"] < 0.05  # saturates to a limit cycle


def test_relaxed_rail_alone_nyquist():
    """Rail (mass-spring-damper) under the relaxed friction: root of (1 + iωτ) + c Y(iω) = 0."""
    model = one_mode_model(400.0, 1e-3, 0.05)
    A, B, C = sdof(*TRACK["lat"])
    track = sq_model.Track(A, B, C, *sdof(*TRACK["vert"]))
    c = model.contact.slope_0 * model.N / model.contact.law.V
    m, k, d = TRACK["lat"]
    for tau in (0.0, 1e-4):
        # (τs + 1)(m s² + d s + k) + c s = 0 with Δv2 = −v_rail (wheel held still)
        r = np.roots([tau * m, m + tau * d, d + tau * k + c, k]) if tau else np.roots([m, d + c, k])
        want = sorted((float(x.imag / (2 * np.pi)), float(x.real)) for x in r if x.real > 0)
        got = sq_linear.rail_friction_eigenvalues(model, track, tau_s=tau)
        want = [x for x in want if x[0] >= 0]
        assert want  # |c| exceeds the rail's damping d: unstable
        assert len(got) == len(want)
        for g, wv in zip(sorted(got), want, strict=True):
            assert g == pytest.approx(wv, rel=1e-8)


def test_relaxation_option_stage_and_bad_input(files, tmp_path):
    out = tmp_path / "squeal" / "relaxed"
    sq_run.run_scenario(
        files / "modes.npz",
        files / "statespace.npz",
        sq_inputs.PARAMS,
        out,
        f_max_hz=3000.0,
        t_end_s=0.05,
        relaxation_length_a=2.0,
    )
    s = json.loads((out / "summary.json").read_text())
    c = table1()
    assert s["creep_relaxation_length_m"] == pytest.approx(2 * c.hertz.a)
    assert s["creep_relaxation_time_s"] == pytest.approx(2 * c.hertz.a / c.law.V)
    model, _, _ = _synthetic(files)
    with pytest.raises(ParameterError, match="relaxation length"):
        sq_model.relaxation_time(model, -1.0)
    with pytest.raises(ParameterError, match="relaxation time"):
        sq_integ.simulate(model, 0.01, 1e-5, 1, impulse=1e-6, tau_s=float("nan"))
