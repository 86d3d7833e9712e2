"""Track dynamics (pipeline.track): closed forms, independent methods, the fitted state space."""

import dataclasses

import numpy as np
import pytest
import scipy.linalg as sla
from reads import recording

from pipeline.__main__ import main as pipe
from pipeline.core import io, materials
from pipeline.core.errors import ParameterError, PipelineError
from pipeline.core.parallel import openblas_threads
from pipeline.track import beam as tb
from pipeline.track import fit, outputs, schema, solve
from pipeline.track.finite import lateral_model, responses, vertical_model
from pipeline.track.periodic import make_cell, periodic_responses
from pipeline.track.rail_model import (
    lateral_contact_vector,
    lateral_parts,
    rail_beams,
    section_beam,
    single_beam_parts,
    support_stiffness,
)

# A UIC60-like Timoshenko beam (Thompson, Railway Noise and Vibration, 2009, Table 3.1 values)
E, G, RHO = 210e9, 210e9 / 2.6, 7850.0
BEAM = tb.Beam(EI=E * 3.038e-5, kGA=0.4 * G * 76.7e-4, rhoA=RHO * 76.7e-4, rhoI=RHO * 3.038e-5)


def test_element_is_exact_in_statics():
    L = 0.05
    K, M, _ = tb.timoshenko_element(BEAM, L)
    Phi = 12 * BEAM.EI / (BEAM.kGA * L**2)
    Kc = BEAM.EI / (L**3 * (1 + Phi)) * np.array([
        [12, 6 * L, -12, 6 * L], [6 * L, (4 + Phi) * L**2, -6 * L, (2 - Phi) * L**2],
        [-12, -6 * L, 12, -6 * L], [6 * L, (2 - Phi) * L**2, -6 * L, (4 + Phi) * L**2]])
    np.testing.assert_allclose(K, Kc, rtol=1e-12, atol=1e-9 * np.abs(Kc).max())
    # one element cantilever: tip deflection P L³/(3EI) + P L/(κGA), exact
    u = np.linalg.solve(K[2:, 2:], [1.0, 0.0])
    assert u[0] == pytest.approx(L**3 / (3 * BEAM.EI) + L / BEAM.kGA, rel=1e-12)
    # consistent mass: rigid translation carries ρA L
    t = np.array([1.0, 0.0, 1.0, 0.0])
    assert t @ M @ t == pytest.approx(BEAM.rhoA * L, rel=1e-12)


KF = (50e6 + 1j * 0.3 * 50e6) / 0.6   # a damped Winkler foundation, N/m per m
F_W = np.array([100.0, 500.0, 1000.0, 2000.0, 4000.0, 6000.0])


def _winkler(ne):
    p = schema.load()
    p["model.elements_per_bay"] = ne
    cell = make_cell(single_beam_parts(BEAM, KF), p, supported=False)
    H, _, _, least = periodic_responses(cell, p, 2 * np.pi * F_W, np.array([1.0, 0.0]), (),
                                          {"midspan": ne // 2, "sleeper": 0})
    return H, least


def test_beam_on_winkler_foundation_matches_closed_form():
    """Periodic solver on a continuous support vs the infinite-beam closed form (Thompson §3.2)."""
    Hc = tb.winkler_timoshenko_receptance(2 * np.pi * F_W, BEAM, KF)
    H24, _ = _winkler(24)
    H48, least = _winkler(48)
    e24 = np.abs(H24["midspan"] / Hc - 1)
    e48 = np.abs(H48["midspan"] / Hc - 1)
    # discretisation error only: < 0.3 % with 48 elements per 0.6 m up to 6 kHz,
    # halving the elements divides it by ~4 (observed order 2 of this element in dynamics)
    assert np.all(e48 < 3e-3)
    order = np.log2(e24[2:] / e48[2:])
    assert np.all((order > 1.7) & (order < 2.3))
    # a continuous support is translation invariant
    np.testing.assert_allclose(H48["sleeper"], H48["midspan"], rtol=1e-9)
    # decay of the least attenuated wave: 20 log10(e) |Re λ| of the closed-form roots
    for f, d in zip(F_W, least, strict=True):
        lam = tb.winkler_timoshenko_wavenumbers(2 * np.pi * f, BEAM, KF)
        assert d == pytest.approx(20 * np.log10(np.e) * np.abs(lam.real).min(), rel=5e-3)


def test_finite_absorbing_track_matches_closed_form():
    """The independent construction: a finite rail with absorbing ends, banded direct solve."""
    p = schema.load()
    p.update({"model.core_bays": 20, "model.absorbing_bays": 20,
              "model.absorbing_loss_factor": 1.0})
    chain = vertical_model(BEAM, p, kf=KF, supported=False)
    f = np.array([300.0, 1000.0, 3000.0])
    H, _ = responses(chain, p, 2 * np.pi * f, np.array([1.0, 0.0]), ())
    Hc = tb.winkler_timoshenko_receptance(2 * np.pi * f, BEAM, KF)
    assert np.all(np.abs(H["midspan"] / Hc - 1) < 3e-3)


def _span_frequencies(beam, L, ne, n):
    K = np.zeros((2 * ne + 2,) * 2)
    M = np.zeros_like(K)
    Ke, Me, _ = tb.timoshenko_element(beam, L / ne)
    for e in range(ne):
        i = slice(2 * e, 2 * e + 4)
        K[i, i] += Ke
        M[i, i] += Me
    keep = [i for i in range(2 * ne + 2) if i not in (0, 2 * ne)]  # pinned: w = 0 at both ends
    lam = sla.eigh(K[np.ix_(keep, keep)], M[np.ix_(keep, keep)], eigvals_only=True)
    return np.sqrt(lam[:n]) / (2 * np.pi)


def test_pinned_pinned_frequency_closed_form():
    f_fe = _span_frequencies(BEAM, 0.6, 24, 2)
    assert f_fe[0] == pytest.approx(tb.pinned_pinned_frequency(0.6, BEAM, 1), rel=1e-3)
    assert f_fe[1] == pytest.approx(tb.pinned_pinned_frequency(0.6, BEAM, 2), rel=3e-3)
    # Euler-Bernoulli limit of the formula: (π/L)² √(EI/ρA) / 2π
    stiff = tb.Beam(EI=BEAM.EI, kGA=BEAM.kGA * 1e8, rhoA=BEAM.rhoA, rhoI=BEAM.rhoI * 1e-8)
    euler = (np.pi / 0.6) ** 2 * np.sqrt(BEAM.EI / BEAM.rhoA) / (2 * np.pi)
    assert tb.pinned_pinned_frequency(0.6, stiff) == pytest.approx(euler, rel=1e-6)
    # shear and rotary inertia lower it by about a quarter for a 0.6 m UIC60 span
    assert 0.65 < tb.pinned_pinned_frequency(0.6, BEAM) / euler < 0.85


def test_vector_fit_recovers_a_known_rational_function():
    f = np.geomspace(50, 6000, 400)
    s = 2j * np.pi * f
    poles = np.array([-60 + 2j * np.pi * 300, -400 + 2j * np.pi * 1500, -900 + 2j * np.pi * 4000])
    res = np.array([1.0 + 2j, -3.0 + 1j, 2.0 - 0.5j]) * 1e-6   # Σ 2 Re r = 0: relative degree 2
    H = sum(r / (s - a) + np.conj(r) / (s - np.conj(a)) for r, a in zip(res, poles, strict=True))
    A, B, C = fit.vector_fit(s, H, 6, 10, 1 / np.abs(H))
    np.testing.assert_allclose(fit.ss_response(A, B, C, s)[:, 0], H, rtol=1e-7)
    ev = np.linalg.eigvals(A)
    np.testing.assert_allclose(np.sort(ev.imag[ev.imag > 0]), np.sort(poles.imag), rtol=1e-7)
    assert abs(C @ B) < 1e-12 * np.abs(C).max()


@pytest.fixture(scope="module")
def stage(tmp_path_factory):
    out = tmp_path_factory.mktemp("track")
    # the production parameters with 250 instead of 500 frequencies (test time)
    track = out / "track.toml"
    track.write_text(schema.TRACK.read_text().replace("count = 500", "count = 250"))
    assert pipe(["track", "run", "--track", str(track), "--out", str(out / "track")]) == 0
    assert not (out / "figures").exists()          # the solve draws no figure
    summ = io.read_json(out / "track" / "summary.json")
    arrays, prov = io.read_npz(out / "track" / "statespace.npz")
    rec, _ = io.read_npz(out / "track" / "receptance.npz")
    return out, summ, arrays, rec


def test_statespace_contract_stable_passive_and_accurate(stage):
    out, summ, z, rec = stage
    f = z["f_hz"]
    s = 2j * np.pi * f
    band = (f >= 100) & (f <= 5000)
    # the bending-only lateral rail's fitted receptance is in receptance.npz
    data = {"lat": z["H_lat"], "vert": z["H_vert"], "lat_bending": rec["H_lat_bending_contact"]}
    np.testing.assert_array_equal(rec["H_lat_contact"], z["H_lat"])
    for d, H in data.items():
        A, B, C = z[f"A_{d}"], z[f"B_{d}"], z[f"C_{d}"]
        k = A.shape[0]
        assert A.shape == (k, k) and B.shape == (k, 1) and C.shape == (2, k)
        assert H.shape == f.shape and np.iscomplexobj(H)
        assert np.linalg.eigvals(A).real.max() < 0                     # every pole stable
        assert abs((C[0] @ B).item()) < 1e-9 * np.abs(H).max()        # strictly proper velocity
        np.testing.assert_allclose(C[1], C[0] @ A)                      # v = C A x
        Hss = fit.ss_response(A, B[:, 0], C, s)
        np.testing.assert_allclose(Hss[:, 1], s * Hss[:, 0], rtol=1e-8)
        err = Hss[band, 0] / H[band]
        assert np.abs(20 * np.log10(np.abs(err))).max() <= 1.0          # ≤ 1 dB
        assert np.abs(np.degrees(np.angle(err))).max() <= 10.0           # ≤ 10°
        om = 2 * np.pi * np.geomspace(0.01, 1e6, 40000)                  # passive: Re Y ≥ 0
        Y = 1j * om * fit.ss_response(A, B[:, 0], C[0], 1j * om)[:, 0]
        assert Y.real.min() >= -1e-12 * np.abs(Y).max()
        # the direct computation itself is passive (Im H ≤ 0) at every position
        for name in ("midspan", "sleeper", "contact"):
            assert rec[f"H_{d}_{name}"].imag.max() <= 0
    for key in ("rail_area_m2", "rail_I_vertical_bending_m4", "rail_I_lateral_bending_m4",
                "rail_J_torsion_m4", "rail_mass_kg_per_m", "f_pinned_pinned_vertical_hz",
                "f_pinned_pinned_lateral_hz", "receptance_vertical_1khz_m_per_n",
                "receptance_lateral_1khz_m_per_n", "fit_max_err_db", "rail_area_m2_published",
                "fit_order_lateral_bending", "fit_max_err_db_lateral_bending",
                "receptance_lateral_200hz_m_per_n", "receptance_lateral_bending_200hz_m_per_n",
                "receptance_lateral_bending_1khz_m_per_n",
                "receptance_lateral_head_roll_over_bending_200hz"):
        assert key in summ and np.isfinite(summ[key])
    assert summ["fit_order_lateral_bending"] == z["A_lat_bending"].shape[0]
    assert summ["fit_max_err_db_lateral_bending"] <= 1.0
    np.testing.assert_allclose(rec["H_fit_lat_bending"],
                               fit.ss_response(z["A_lat_bending"], z["B_lat_bending"][:, 0],
                                             z["C_lat_bending"][0], s)[:, 0], rtol=1e-8)
    t, fig = out / "track", out / "figures"
    assert pipe(["track", "fig01", "--section", str(t / "section.npz"), "--summary",
                 str(t / "summary.json"), "--out", str(fig / "fig01_rail_section.png")]) == 0
    assert pipe(["track", "fig11", "--receptance", str(t / "receptance.npz"), "--summary",
                 str(t / "summary.json"), "--out", str(fig / "fig11_track_mobility.png")]) == 0
    assert (fig / "fig01_rail_section.png").stat().st_size > 10_000
    assert (fig / "fig11_track_mobility.png").stat().st_size > 10_000
    assert summ["track_total_wall_s"] > 0


def test_track_physics(stage):
    out, summ, z, rec = stage
    # the supported track's mid-span/sleeper ratio peaks at the span's pinned-pinned frequency
    assert summ["f_pinned_pinned_vertical_track_model_hz"] == pytest.approx(
        summ["f_pinned_pinned_vertical_hz"], rel=0.03)
    # the contact point is at mid-span: its receptance is the mid-span one
    np.testing.assert_allclose(rec["H_vert_contact"], rec["H_vert_midspan"])
    # low-frequency vertical receptance: close to the static stiffness of the supports, the
    # rail spreading the load over a few seats (between 1 and 10 rail seats in series)
    k_seat = 1 / (1 / 350e6 + 1 / 50e6)
    h50 = abs(rec["H_vert_midspan"][0])
    assert 1 / (10 * k_seat) < h50 < 1 / k_seat
    # the infinite track is reached: a 1025-bay finite track differs by < 0.01 dB vertically
    assert summ["length_change_vertical_1025_bays_db"] < 0.01
    # the bending-only lateral rail is the whole section as one beam: its mid-span/sleeper
    # ratio peaks at the closed-form pinned-pinned frequency of that beam (grid step 1.9 %)
    assert summ["f_pinned_pinned_lateral_bending_track_model_hz"] == pytest.approx(
        summ["f_pinned_pinned_lateral_hz"], rel=0.03)


@pytest.fixture(scope="module")
def beams():
    """Vertical beam, multiple-beam lateral rail, bending-only lateral beam (coarse FE section)."""
    solid = materials.solid("rail_steel")
    from geometry import rail
    prm, mesh, whole, regions = solve.section_properties(solid, rail.PROFILE, size_m=0.004)
    vert, lat, _ = rail_beams(whole, regions, mesh[3], solid, prm["height_m"])
    return vert, lat, section_beam(whole, solid, "lateral")


def test_periodic_matches_long_finite_track(beams):
    """Infinite periodic track (cell + cyclic doubling) vs a long finite one with absorbing ends."""
    vert, lat, _ = beams
    p = schema.load()
    p.update({"model.core_bays": 30, "model.absorbing_bays": 20})
    f = np.array([150.0, 400.0])   # decay rates above 3 dB/m: 18 m of core is effectively infinite
    om = 2 * np.pi * f
    ne = p["model.elements_per_bay"]
    pos = {"midspan": ne // 2, "sleeper": 0}
    for parts, model, g, kinds in (
            (single_beam_parts(vert), vertical_model(vert, p), np.array([1.0, 0.0]),
             ("vert",)),
            (lateral_parts(lat), lateral_model(lat, p), lateral_contact_vector(lat),
             ("lat", "rot"))):
        Hp = periodic_responses(make_cell(parts, p), p, om, g, kinds, pos, decay_cells=0)[0]
        Hf, _ = responses(model, p, om, g, kinds)
        for name in pos:
            assert np.abs(20 * np.log10(np.abs(Hp[name] / Hf[name]))).max() < 0.02


def _bending_only(beam, p, f, n_split=1, ne=None):
    """Bending-only lateral receptances at mid-span and above a seat, each rail seat of ``p``
    split into ``n_split`` seats of 1/n_split its pad, sleeper and ballast at L_s/n_split."""
    q = dict(p)
    q["sleeper_spacing_m"] = p["sleeper_spacing_m"] / n_split
    for k in ("pad_stiffness_N_m", "pad_damping_N_s_m", "sleeper_mass_kg",
              "ballast_stiffness_N_m", "ballast_damping_N_s_m"):
        q[f"lateral.{k}"] = p[f"lateral.{k}"] / n_split
    q["model.elements_per_bay"] = ne or p["model.elements_per_bay"]
    ne = q["model.elements_per_bay"]
    cell = make_cell(single_beam_parts(beam, seat="lat"), q)
    H = periodic_responses(cell, q, 2 * np.pi * f, np.array([1.0, 0.0]), ("lat",),
                             {"midspan": ne // 2, "sleeper": 0}, decay_cells=0)[0]
    return H["midspan"], H["sleeper"]


def test_bending_only_lateral_rail_tends_to_the_winkler_closed_form(beams):
    """Bending-only lateral rail on the lateral seats vs the infinite Timoshenko beam on a
    Winkler foundation k_f = k_s(ω)/L_s (closed form, Thompson 2009 §3.2): the smeared seat.

    Same code path as production (single-beam parts on the "lat" seat of support_stiffness,
    periodic solver); the seats are made continuous by splitting each one into n seats of
    1/n its pad, sleeper mass and ballast at L_s/n, which keeps k_s(ω)/L_s unchanged.
    """
    _, _, beam = beams
    p = schema.load()
    f = np.array([50.0, 70.0, 100.0, 200.0, 300.0, 500.0, 1000.0, 2000.0])
    om = 2 * np.pi * f
    Ls = p["sleeper_spacing_m"]
    Hc = np.array([tb.winkler_timoshenko_receptance(w, beam, support_stiffness(p, w)["lat"]
                                                   / Ls)[0] for w in om])   # the seat smeared
    # n = 8 (L_s/8 = 75 mm, 4 elements of 19 mm): close to the smeared seat up to 2 kHz (mid-span
    # and above a seat); the rest is the element discretisation, which grows with frequency
    with openblas_threads(1):   # small batched solves (as in production)
        m8, s8 = _bending_only(beam, p, f, 8, ne=4)
        m4, _ = _bending_only(beam, p, f, 4, ne=8)
        m1, s1 = _bending_only(beam, p, f[f <= 100])
    e8 = np.maximum(np.abs(m8 / Hc - 1), np.abs(s8 / Hc - 1))
    assert np.all(e8 < 2e-3)
    # the difference is the discreteness of the seats: it falls with the seat spacing at a
    # fixed element length (18.75 mm), from n = 4 to n = 8 below 1 kHz
    e4m, e8m = np.abs(m4 / Hc - 1), np.abs(m8 / Hc - 1)
    assert np.all(e4m[f <= 1000] > 2.5 * e8m[f <= 1000])
    # production seats (n = 1) below the sleeper's own resonance on the ballast (112 Hz),
    # well below the pinned-pinned frequency (555 Hz): the static decay length
    # (4 EI/k_f)^(1/4) = 0.55 m at 50 Hz is close to L_s, so the seats are felt: more compliant
    # at mid-span, stiffer above a seat; the smeared seat lies between
    low = f <= 100
    assert np.all(np.abs(s1) < np.abs(Hc[low])) and np.all(np.abs(Hc[low]) < np.abs(m1))
    assert np.all(np.abs(m1 / Hc[low] - 1) < 0.05)


def test_head_roll_makes_the_lateral_contact_more_compliant(stage, beams):
    """The multiple-beam rail (head roll on the flexible web) against the bending-only one."""
    out, summ, z, rec = stage
    f = rec["f_hz"]
    ratio = np.abs(rec["H_lat_contact"] / rec["H_lat_bending_contact"])
    # at 200 Hz the head-roll model is clearly more compliant at the contact point (more than
    # 1.5x, 3.5 dB), and more than 1.2x everywhere from 50 to 500 Hz
    assert summ["receptance_lateral_head_roll_over_bending_200hz"] > 1.5
    assert summ["receptance_lateral_head_roll_over_bending_200hz"] == pytest.approx(
        outputs.interp_abs(f, rec["H_lat_contact"], 200.0)
        / outputs.interp_abs(f, rec["H_lat_bending_contact"], 200.0))
    assert np.all(ratio[(f >= 50) & (f <= 500)] > 1.2)
    # and the difference is the section's deformation: with the web, the torsion and the
    # rotational pad 1000x stiffer the multiple-beam rail becomes the bending-only beam
    # (what remains is the shear stiffness of two flanges, whose Σ κGA exceeds the whole
    # section's, and the web)
    _, lat, beam = beams
    p = schema.load()
    fs = np.array([50.0, 100.0, 200.0, 300.0, 400.0, 700.0, 1000.0])
    web = dataclasses.replace(lat.web, EI=lat.web.EI * 1e3, kGA=lat.web.kGA * 1e3)
    rigid = dataclasses.replace(lat, web=web, GJ_head=lat.GJ_head * 1e3,
                                GJ_foot=lat.GJ_foot * 1e3)
    q = dict(p)
    q["lateral.pad_rot_stiffness_N_m_rad"] = p["lateral.pad_rot_stiffness_N_m_rad"] * 1e3
    ne = p["model.elements_per_bay"]
    pos = {"midspan": ne // 2, "sleeper": 0}
    with openblas_threads(1):   # small batched solves (as in production)
        Hr = periodic_responses(make_cell(lateral_parts(rigid), q), q, 2 * np.pi * fs,
                                  lateral_contact_vector(rigid), ("lat", "rot"), pos,
                                  decay_cells=0)[0]["midspan"]
        Hb, _ = _bending_only(beam, p, fs)
    assert np.all(np.abs(Hr / Hb - 1) < 1e-2)


@pytest.mark.parametrize("key, value", [
    ("sleeper_spacing_m", 0.0),
    ("vertical.pad_stiffness_N_m", -350e6),
    ("lateral.sleeper_mass_kg", 0.0),
    ("lateral.ballast_stiffness_N_m", 0.0),
])
def test_bad_track_parameters_are_refused_and_nothing_written(tmp_path, capsys, key, value):
    text = schema.TRACK.read_text()
    table, name = key.split(".") if "." in key else (None, key)
    lines, now = [], None
    for line in text.splitlines():
        st = line.strip()
        if st.startswith("["):
            now = st[1:st.index("]")]
        if st.startswith(name + " ") and now == table:
            line = f"{name} = {value}"
        lines.append(line)
    bad = tmp_path / "track.toml"
    bad.write_text("\n".join(lines) + "\n")
    with pytest.raises(ParameterError, match=key.replace(".", r"\.")):
        schema.load(bad)
    out = tmp_path / "results"
    code = pipe(["track", "run", "--track", str(bad), "--out", str(out / "track")])
    err = capsys.readouterr().err.strip()
    assert code == 2 and key in err and len(err.splitlines()) == 1
    assert not out.exists()


def test_malformed_profile_is_refused_before_any_output(tmp_path, capsys):
    from geometry import rail
    bad = tmp_path / "rail.toml"
    bad.write_text(rail.PROFILE.read_text().replace("width_m = 0.072", "width_m = 0.160"))
    out = tmp_path / "results"
    code = pipe(["track", "run", "--profile", str(bad), "--out", str(out / "track")])
    err = capsys.readouterr().err.strip()
    assert code == 2 and "head.width_m" in err and len(err.splitlines()) == 1
    assert not out.exists()


def test_multibeam_idealisation_matches_the_fe_section():
    """Head and foot as two flanges (Vlasov) reproduce the FE shear centre and warping constant,
    and the torsion shares add up to the FE whole-section J (independent FE quantities)."""
    from geometry import rail
    solid = materials.solid("rail_steel")
    prm, mesh, whole, regions = solve.section_properties(solid, rail.PROFILE)
    vert, lat, extra = rail_beams(whole, regions, mesh[3], solid, prm["height_m"])
    assert extra["multibeam_shear_centre_height_m"] == pytest.approx(whole["shear_centre_z_m"],
                                                                     abs=1e-3)
    assert extra["multibeam_warping_constant_m6"] == pytest.approx(whole["warping_constant_m6"],
                                                                   rel=0.03)
    assert (lat.GJ_head + lat.GJ_foot) / solid.mu == pytest.approx(whole["J_torsion_m4"],
                                                                   rel=1e-12)
    # lateral bending: the three regions' second moments add to the whole section's
    assert (lat.head.EI + lat.foot.EI) / solid.E == pytest.approx(
        whole["I_lateral_bending_m4"], rel=1e-9)
    assert vert.EI / solid.E == pytest.approx(whole["I_vertical_bending_m4"])


def test_passive_fit_falls_back_to_the_nearest_passive_order(monkeypatch):
    """A non-passive fit at the configured order is not used: the next order is (reported)."""
    m, c, k = 10.0, 200.0, 4e6  # one mass on a spring: H = 1/(k - m w^2 + i w c), passive
    f = np.geomspace(20.0, 2000.0, 200)
    s = 2j * np.pi * f
    H = 1.0 / (m * s**2 + c * s + k)
    band = np.ones(f.size, bool)
    orig = fit.vector_fit
    calls = []

    def spoiled(s_, H_, npol, it, w):
        A, B, C = orig(s_, H_, npol, it, w)
        calls.append(npol)
        return (A, B, -C) if npol == 6 else (A, B, C)  # -H: Re Y < 0, an active "rail"

    monkeypatch.setattr(fit, "vector_fit", spoiled)
    got = fit.passive_fit(s, H, 6, 10, band, f[-1], "lat", "fit.n_poles_lateral")
    assert calls[:2] == [6, 4] and got["n_poles_used"] == 4 and got["min_re_mobility"] >= 0
    assert got["max_err_db"] < 0.1
    monkeypatch.setattr(fit, "vector_fit", lambda s_, H_, npol, it, w: spoiled(s_, H_, 6, it, w))
    with pytest.raises(PipelineError, match="no passive lat state-space fit"):
        fit.passive_fit(s, H, 6, 10, band, f[-1], "lat", "fit.n_poles_lateral")



def test_every_track_key_the_schema_validates_is_read(monkeypatch):
    """The solve (and the finite-model check of the bench) read every validated key."""
    from pipeline.track import bench

    seen = set()
    monkeypatch.setattr(solve, "load", recording(solve.load, seen))
    r = solve.compute(schema.TRACK)
    bench.bench_finite(r, n_freq=2)
    unread = set(schema.SCHEMA) - seen
    assert not unread, sorted(unread)
