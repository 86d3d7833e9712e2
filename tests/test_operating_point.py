"""The squeal operating point (pipeline.squeal.operating_point): slope, rail model, eq 1 reading.

Every choice is validated with a one-line error naming the key, reaches the
contact law and the models exactly as the module card says, and is recorded in
the provenance of what the squeal stage writes.
"""

import numpy as np
import pytest
from reads import recording
from test_squeal import files, modes_dict, table1_params, track_dict  # noqa: F401  (fixtures)

from pipeline.core import io
from pipeline.core.errors import ParameterError, ResultError
from pipeline.squeal import inputs as sq_inputs
from pipeline.squeal import operating_point as opmod
from pipeline.squeal import run as sq_run

CASE_HEAD = '[case]\nname = "t"\nwhy = "test"\n[operating_point]\n'


def case_file(tmp_path, body: str, name="case.toml"):
    p = tmp_path / name
    p.write_text(CASE_HEAD + body)
    return p


def test_default_is_eq7_9_as_printed():
    p = table1_params()
    op = sq_inputs.operating_point(p)
    assert (op.friction_slope, op.rail_model, op.wheel_damping) == ("eq7-9", "head_roll", "zeta")
    a, b = sq_inputs.contact_from_params(p), sq_inputs.as_printed_contact(p)
    assert a.law.K == b.law.K and a.slope_0 == b.slope_0


@pytest.mark.parametrize("slope", [-9.4, -8.3, -2.0, 0.0, 11.7, 20.0])
def test_prescribed_slope_is_reached_within_eq7_9(tmp_path, slope):
    body = f'friction_slope = "prescribed"\nprescribed_slope = {slope}\n'
    p = table1_params(case_file(tmp_path, body))
    c, base = sq_inputs.contact_from_params(p), sq_inputs.as_printed_contact(p)
    assert c.slope_0 == pytest.approx(slope, abs=1e-9)
    k = opmod.creep_factor(base, c)
    k_peak, k_sat = opmod.falling_branch(base)
    assert k_peak <= k <= k_sat + 1e-12
    # everything but K is the as-printed state: same Hertz, same mu_stat, same speed
    same = ("hertz", "N", "gamma0", "C22")
    assert all(getattr(c, a) == getattr(base, a) for a in same)
    assert (c.law.mu_stat, c.law.V) == (base.law.mu_stat, base.law.V)
    assert c.law.K == pytest.approx(k * base.law.K, rel=1e-15)


def test_slope_falls_monotonically_on_the_branch():
    base = sq_inputs.as_printed_contact(table1_params())
    k_peak, k_sat = opmod.falling_branch(base)
    ks = np.linspace(k_peak, k_sat, 200)
    s = [opmod.with_creep_factor(base, k).slope_0 for k in ks]
    assert np.all(np.diff(s) < 0)
    # saturated end: the slope of mu0 alone (eq 8), Gamma = 3
    c = opmod.with_creep_factor(base, k_sat)
    assert c.Gamma_0 == pytest.approx(3.0, rel=1e-12)


def test_creep_reduction_scales_kalkers_coefficient(tmp_path):
    p = table1_params(
        case_file(tmp_path, 'friction_slope = "creep_reduction"\ncreep_reduction_factor = 0.7\n')
    )
    c, base = sq_inputs.contact_from_params(p), sq_inputs.as_printed_contact(p)
    assert c.law.K == pytest.approx(0.7 * base.law.K, rel=1e-15)
    assert c.slope_0 > base.slope_0  # off saturation: the falling slope flattens


@pytest.mark.parametrize(
    "body, key",
    [
        ('friction_slope = "steep"\n', "operating_point.friction_slope"),
        ('rail_model = "soft"\n', "operating_point.rail_model"),
        ('wheel_damping = "eta"\n', "operating_point.wheel_damping"),
        ("creep_reduction_factor = 1.5\n", "operating_point.creep_reduction_factor"),
        ("creep_reduction_factor = 0.0\n", "operating_point.creep_reduction_factor"),
        ('prescribed_slope = "fast"\n', "operating_point.prescribed_slope"),
        ('friction_slope = "prescribed"\nprescribed_slope = -15.0\n',
         "operating_point.prescribed_slope"),
        ('friction_slope = "prescribed"\nprescribed_slope = 40.0\n',
         "operating_point.prescribed_slope"),
        ("slope = -2.0\n", "operating_point.slope"),
    ],
)
def test_bad_operating_point_one_line_error_naming_the_key(tmp_path, body, key):
    path = case_file(tmp_path, body)
    with pytest.raises(ParameterError) as e:
        table1_params(path)  # read, then checked against the law at the contact point
    msg = str(e.value)
    assert key in msg and "\n" not in msg


def test_bad_value_in_the_curving_file_itself(tmp_path):
    text = sq_inputs.PARAMS.read_text().replace('rail_model = "head_roll"', 'rail_model = "Head"')
    bad = tmp_path / "curving.toml"
    bad.write_text(text)
    with pytest.raises(ParameterError, match="operating_point.rail_model"):
        sq_inputs.load_params(bad)


def test_case_file_needs_its_reason(tmp_path):
    p = tmp_path / "c.toml"
    p.write_text('[case]\nname = "x"\n[operating_point]\nrail_model = "rigid"\n')
    with pytest.raises(ParameterError, match="case.why"):
        sq_inputs.load_params(sq_inputs.PARAMS, p)


def test_rail_models_pick_the_lateral_state_space():
    arr = track_dict()
    A, B, C = arr["A_lat"], arr["B_lat"], arr["C_lat"]
    arr.update({"A_lat_bending": 2 * A, "B_lat_bending": B, "C_lat_bending": C})
    hr = sq_inputs.load_track(arr, "head_roll")
    bo = sq_inputs.load_track(arr, "bending_only")
    rg = sq_inputs.load_track(arr, "rigid")
    np.testing.assert_array_equal(hr.A_lat, A)
    np.testing.assert_array_equal(bo.A_lat, 2 * A)
    assert rg.A_lat.shape == (0, 0) and rg.C_lat.shape == (2, 0)
    for t in (hr, bo, rg):  # the vertical rail is the same in all three
        np.testing.assert_array_equal(t.A_vert, arr["A_vert"])
    with pytest.raises(ResultError, match="A_lat_bending"):
        sq_inputs.load_track(track_dict(), "bending_only")


def test_loss_factor_reading_halves_eq1_damping(files, tmp_path):  # noqa: F811
    model = sq_inputs.build(files / "modes.npz", files / "statespace.npz", sq_inputs.PARAMS)[0]
    zeta = model.wheel.zeta
    case = case_file(tmp_path, 'wheel_damping = "loss_factor"\n')
    m, p, inputs = sq_inputs.build(files / "modes.npz", files / "statespace.npz", sq_inputs.PARAMS,
                                case_path=case)
    np.testing.assert_allclose(m.wheel.zeta, 0.5 * zeta, rtol=1e-15)
    assert case in inputs
    # a shunt's added damping is a damping ratio in both readings
    m2, _, _ = sq_inputs.build(files / "modes.npz", files / "statespace.npz", sq_inputs.PARAMS,
                            added={"3_0": 0.02}, case_path=case)
    j = m2.wheel.labels.index("3_0")
    assert m2.wheel.zeta[j] == pytest.approx(0.5 * zeta[j] + 0.02, rel=1e-14)


def test_loss_factor_reading_refused_for_a_coupled_state_space():
    md = modes_dict()
    n, N = len(md["f_hz"]), 2 * len(md["f_hz"])
    ss = {"A": -np.eye(N), "B": np.zeros((N, 2)), "C_disp": np.zeros((2, N)),
          "C_vel": np.zeros((2, N)), "A_qdd": np.zeros((n, N)), "B_qdd": np.zeros((n, 2))}
    with pytest.raises(ParameterError, match="wheel_damping"):
        sq_inputs.load_wheel(md, 1e4, ss=ss, eq1_factor=0.5)


def test_choice_recorded_and_nothing_written_on_bad_input(files, tmp_path):  # noqa: F811
    case = case_file(tmp_path, 'friction_slope = "prescribed"\nprescribed_slope = -2.0\n'
                                'rail_model = "rigid"\n')
    out = tmp_path / "run"
    sq_run.run_scenario(files / "modes.npz", files / "statespace.npz", sq_inputs.PARAMS, out,
                t_end_s=0.02, case_path=case)
    summ = io.read_json(out / "summary.json")
    prov = summ["_provenance"]
    assert prov["params"]["operating_point"] == {
        "friction_slope": "prescribed", "prescribed_slope": -2.0, "rail_model": "rigid",
        "wheel_damping": "zeta"}
    assert summ["dmu2_dgamma_steady"] == pytest.approx(-2.0, abs=1e-9)
    assert summ["operating_point_rail_model"] == "rigid"
    assert summ["v_lat_rail_rms_m_per_s"] == 0.0
    bad = case_file(tmp_path, 'rail_model = "flexible"\n', "bad.toml")
    out2 = tmp_path / "run2"
    with pytest.raises(ParameterError):
        sq_run.run_scenario(files / "modes.npz", files / "statespace.npz", sq_inputs.PARAMS, out2,
                    t_end_s=0.02, case_path=bad)
    assert not out2.exists()


def test_the_paper_case_is_a_declared_calibration_inside_polachs_range():
    """params/paper_case.toml: its slope is reachable within eq 7-9 by a creep reduction that
    lies in Polach's range, and the file says what was calibrated."""
    from pipeline.squeal import regimes

    case = sq_inputs.PARAMS.parent / "paper_case.toml"
    assert "CALIBRATED" in case.read_text()
    contact = {"contact_ry": [0.459665, 0.0134]}  # the production wheel's contact point
    p = sq_inputs.with_contact_point(sq_inputs.load_params(sq_inputs.PARAMS, case), contact)
    k = opmod.creep_factor(sq_inputs.as_printed_contact(p), sq_inputs.contact_from_params(p))
    lo, hi = regimes.POLACH_RANGE
    assert lo <= k <= hi



#: keys the squeal stage validates but only the report reads (Table 1 context, shown beside ours)
REPORT_ONLY = {"curving.curve_radius_m"}


def test_every_curving_key_the_schema_validates_is_read(files, tmp_path, monkeypatch):  # noqa: F811
    seen = set()
    monkeypatch.setattr(sq_inputs, "with_contact_point",
                        recording(sq_inputs.with_contact_point, seen))
    sq_run.run_scenario(files / "modes.npz", files / "statespace.npz", sq_inputs.PARAMS,
                        tmp_path / "run")
    unread = set(sq_inputs.SCHEMA) - seen - REPORT_ONLY
    assert not unread, sorted(unread)
    for k in REPORT_ONLY:  # and the report does show it
        shown = (sq_inputs.PARAMS.parent / "paper_values.toml").read_text()
        assert f"params/curving.toml:{k}" in shown
