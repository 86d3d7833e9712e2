"""Rayleigh radiation (pipeline.acoustic): baffled piston, symmetry, evaluators, stage, bad input.

Fixtures follow the contract of pipeline/core/contracts.py exactly (synthetic data;
the real modal and squeal files come from the modal and squeal stages).
"""

import json
import math
import subprocess
import sys

import numpy as np
import pytest
from reads import recording

from pipeline.__main__ import main as pipeline_main
from pipeline.acoustic import bands, field, piston, radiator, rayleigh, settings, signals
from pipeline.acoustic.compare import compare
from pipeline.acoustic.run import run
from pipeline.core.errors import ParameterError
from pipeline.core.io import provenance, read_npz, write_npz
from pipeline.core.materials import air

AIR = air()
RHO, C0, PREF = AIR.rho, AIR.c, AIR.p_ref
FS = 50000.0


# ----------------------------------------------------------------------------- fixtures


def synthetic_modes(
    seg_len=0.01, m_list=(0, 1, 2, 3, 4), f_list=(300.0, 330.0, 380.0, 975.0, 1700.0)
):
    """A wheel-like modal file: field-side hub, web, rim faces and a chamfer, plus tread
    and flange-side faces (which must not radiate). u_y ∝ (r/0.46)² on the field side."""
    pieces = []  # (r0, y0, r1, y1, outward normal, face)

    def line(r0, y0, r1, y1, nrm, name):
        L = math.hypot(r1 - r0, y1 - y0)
        k = max(1, round(L / seg_len))
        s = (np.arange(k) + 0.5) / k
        for si in s:
            pieces.append((r0 + (r1 - r0) * si, y0 + (y1 - y0) * si, L / k, nrm, name))

    line(0.10, 0.080, 0.15, 0.080, (0.0, 1.0), "hub_face_field")
    line(0.15, 0.010, 0.40, 0.010, (0.0, 1.0), "web_face_field")
    line(0.40, 0.065, 0.450, 0.065, (0.0, 1.0), "rim_face_field")
    line(0.450, 0.065, 0.460, 0.055, (math.sqrt(0.5), math.sqrt(0.5)), "chamfer_field")
    line(0.46, 0.055, 0.46, -0.07, (1.0, 0.0), "tread")
    line(0.40, -0.07, 0.15, -0.01, (0.0, -1.0), "rim_face_flange")
    r = np.array([p[0] for p in pieces])
    y = np.array([p[1] for p in pieces])
    ln = np.array([p[2] for p in pieces])
    nrm = np.array([p[3] for p in pieces])
    face = np.array([p[4] for p in pieces])
    n = len(m_list)
    u = np.zeros((n, r.size, 3))
    for i in range(n):
        u[i, :, 2] = 1e-2 * (r / 0.46) ** 2 * (1 + 0.1 * i)
        u[i, :, 0] = 3e-3 * (r / 0.46)
        u[i, :, 1] = 1e-3
    return {
        "f_hz": np.array(f_list, dtype=float),
        "zeta": np.full(n, 1e-3),
        "m_nd": np.array(m_list),
        "n_nc": np.zeros(n, dtype=int),
        "family": np.array(["axial"] * n),
        "phi_contact": np.ones((n, 2)),
        "surf_r": r,
        "surf_y": y,
        "surf_len": ln,
        "surf_normal": nrm,
        "surf_face": face,
        "surf_u": u,
    }


def tone_signals(f_list, amps, t_end=0.12, fs=FS, phases=None):
    t = np.arange(0.0, t_end, 1 / fs)
    phases = np.zeros(len(f_list)) if phases is None else phases
    q = np.stack(
        [a * np.sin(2 * np.pi * f * t + ph) for f, a, ph in zip(f_list, amps, phases, strict=True)],
        axis=1,
    )
    return t, q


def exact_tone_amplitude(rad, pt, f_hz, amps):
    """Frequency-domain reference with exact delays: |Σ_i A_i Σ_j W_ij e^{-ikR_j}/R_j| ρ0/2π."""
    R = np.linalg.norm(rad.xyz - pt, axis=1)
    W = rad.weights()  # (P, n)
    k = 2 * np.pi * np.asarray(f_hz) / C0
    ph = np.exp(-1j * np.outer(R, k)) / R[:, None]  # (P, n): mode i at its own frequency
    return RHO / (2 * np.pi) * np.abs(np.sum(W * ph, axis=0)) * np.asarray(amps)


def _fit(p, t, f):
    return piston._fit_amplitude(p, t, f)


# ----------------------------------------------------------------------------- piston


H_COARSE = 0.02  # m; 10 radial panels on a = 0.2 m, ~1/8.6 wavelength at 2 kHz
A_PISTON = 0.2


@pytest.fixture(scope="module")
def coarse_piston():
    return radiator.piston_radiator(A_PISTON, round(A_PISTON / H_COARSE), 64)


def test_piston_area_is_exact(coarse_piston):
    assert coarse_piston.area.sum() == pytest.approx(np.pi * A_PISTON**2, rel=1e-12)


@pytest.mark.parametrize("method", ["series", "at"])
def test_piston_on_axis_transient(coarse_piston, method):
    """Exact p(z,t) = ρ0c0[v(t−z/c0) − v(t−√(z²+a²)/c0)] for a 1 ms raised-cosine pulse.

    Tolerance: 0.1 dB on the RMS level and 3 % L2 waveform error; the midpoint
    rule on 2 cm rings displaces the edge wave by at most h/2·a/R/c0 ≈ 6 µs,
    ~2 % of the pulse's rise time."""
    Tp, V = 1e-3, 1e-3
    t = np.arange(0.0, 0.01, 1 / FS)
    acc = np.where((t > 0) & (t < Tp), V * np.pi / Tp * np.sin(2 * np.pi * t / Tp), 0.0)
    sig = signals.Signals(0.0, FS, acc[:, None])

    def v(tt):
        return np.where((tt > 0) & (tt < Tp), 0.5 * V * (1 - np.cos(2 * np.pi * tt / Tp)), 0.0)

    U = signals.upsample_factor(FS, 7080.0, 0.05)
    for z in (0.05, 0.3, 1.0):
        pt = np.array([0.0, z, 0.0])
        if method == "series":
            p = rayleigh.pressure_series(coarse_piston, RHO, C0, sig, pt, 0, t.size, U)
        else:
            p = rayleigh.pressure_at(coarse_piston, RHO, C0, sig, pt[None], t, U)[0]
        pe = piston.piston_exact_transient(v, z, A_PISTON, t, RHO, C0)
        assert abs(10 * np.log10(np.sum(p**2) / np.sum(pe**2))) < 0.1
        assert np.linalg.norm(p - pe) / np.linalg.norm(pe) < 0.03


@pytest.mark.parametrize("method", ["series", "at"])
def test_piston_on_axis_harmonic(coarse_piston, method):
    """Exact on-axis amplitude 2ρ0c0U|sin(k(√(z²+a²)−z)/2)| at 2 kHz (ka = 7.3), within 0.5 dB
    where it is within 20 dB of its maximum (the midpoint error is O((h/λ)²) ≈ 1-2 %)."""
    U = signals.upsample_factor(FS, 7080.0, 0.05)
    z = np.array([0.05, 0.1, 0.2, 0.4, 0.8, 1.5])
    num, ex = piston.piston_harmonic_on_axis(coarse_piston, A_PISTON, 2000.0, z, RHO, C0, FS, U,
                                             method)
    ok = ex > 0.1 * 2 * RHO * C0 * 1e-3
    assert ok.sum() >= 4
    assert np.max(np.abs(20 * np.log10(num[ok] / ex[ok]))) < 0.5


def test_piston_far_field_directivity():
    """|p(ϑ)|/|p(0)| against 2J1(ka sinϑ)/(ka sinϑ), ka = 3, r = 10 m (67 Rayleigh distances),
    a = 0.1 m on 1 cm rings and 32 angular panels; within 0.5 dB down to −20 dB."""
    a = 0.1
    rad = radiator.piston_radiator(a, 10, 32)
    f = 3.0 / a * C0 / (2 * np.pi)
    U = signals.upsample_factor(FS, 7080.0, 0.05)
    ang = np.deg2rad(np.arange(10.0, 81.0, 10.0))
    num, ex = piston.piston_directivity_far(rad, a, f, 10.0, ang, RHO, C0, FS, U)
    ok = ex > 0.1
    assert ok.sum() == 8
    assert np.max(np.abs(20 * np.log10(num[ok] / ex[ok]))) < 0.5
    # and it does fall off: the check is not trivially satisfied by a monopole
    assert num[-1] < 0.5


@pytest.mark.slow
def test_piston_checks_at_the_production_panel_size():
    """The stage's own verification (h = 8 mm, 363 Hz-6 kHz, a = 0.46 m): all within 0.5 dB."""
    res = piston.verify_piston(RHO, C0, 7080.0, 6.0, 0.05)
    for key in ("piston_transient_err_db", "piston_on_axis_err_db", "piston_directivity_err_db"):
        assert res[key] < 0.5, key


def test_piston_convergence_is_second_order():
    """Midpoint rule on rings: on-axis error ∝ h² (observed order 2 ± 0.3)."""
    a, f, fs = 0.2, 2000.0, FS
    U = signals.upsample_factor(fs, f, 1e-4)
    errs = []
    for n_r in (4, 8, 16):
        rad = radiator.piston_radiator(a, n_r, 8)
        num, ex = piston.piston_harmonic_on_axis(rad, a, f, np.array([0.3]), RHO, C0, fs, U)
        errs.append(abs(num[0] / ex[0] - 1))
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all(np.abs(orders - 2) < 0.3), orders


# ----------------------------------------------------------------------------- wheel radiator


@pytest.fixture(scope="module")
def wheel():
    modes = synthetic_modes()
    rad = radiator.wheel_radiator(modes, C0, 3000.0, 4.0)
    return modes, rad


def test_only_field_side_faces_radiate(wheel):
    modes, rad = wheel
    assert set(rad.faces) == {"hub_face_field", "web_face_field", "rim_face_field", "chamfer_field"}
    assert rad.y_front == pytest.approx(0.080, abs=1e-3)
    # projected area = annuli of hub, web, rim + the chamfer's projection (ring 0.45-0.46 m)
    A = np.pi * (
        (0.15**2 - 0.10**2) + (0.40**2 - 0.15**2) + (0.45**2 - 0.40**2) + (0.46**2 - 0.45**2)
    )
    assert rad.area.sum() == pytest.approx(A, rel=1e-9)


def test_panel_size_rule(wheel):
    modes, rad = wheel
    h = radiator.panel_size_m(C0, 3000.0, 4.0)
    nth = np.diff(rad.ring_start)
    r_ring = np.hypot(rad.xyz[rad.ring_start[:-1], 0], rad.xyz[rad.ring_start[:-1], 2])
    assert np.all(2 * np.pi * r_ring / nth <= h)  # every panel arc <= h
    assert np.all(nth % 24 == 0) and np.all(nth >= 4 * 4 + 4)
    assert nth.min() < nth.max()  # adaptive: small rings get fewer panels
    assert np.all(np.diff(rad.seg[rad.ring_start[:-1]]) >= 0)


def test_evaluators_agree_and_match_exact_delays(wheel):
    """Delay-and-sum and per-mode FIR give the same p(t) (same interpolation) and both match a
    frequency-domain sum with exact delays e^{-ikR}/R for pure tones within 0.05 dB."""
    modes, rad = wheel
    f = modes["f_hz"]
    amps = np.array([1.0, 0.0, 2.0, 3.0, 0.0])
    t, q = tone_signals(f, amps, t_end=0.08)
    sig = signals.Signals.from_arrays(t, q)
    U = signals.upsample_factor(FS, 3000.0, 0.05)
    pt = np.array([0.12, rad.y_front + 0.3, 0.35])
    n0, n1 = signals.window_samples(sig, 0.03, 0.05)
    ps = rayleigh.pressure_series(rad, RHO, C0, sig, pt, n0, n1, U)
    pa = rayleigh.pressure_at(rad, RHO, C0, sig, pt[None], sig.t[n0:n1], U)[0]
    assert np.max(np.abs(ps - pa)) < 1e-9 * np.max(np.abs(ps))
    # several points at once (common whole-sample delay): the same records
    pts = np.stack([pt, pt + [0.2, 0.5, -0.1]])
    pm = rayleigh.pressure_series_many(rad, RHO, C0, [sig, sig], pts, n0, n1, U)
    p2 = rayleigh.pressure_series(rad, RHO, C0, sig, pts[1], n0, n1, U)
    assert np.max(np.abs(pm[1, 0] - ps)) < 1e-9 * np.max(np.abs(ps))
    assert np.max(np.abs(pm[0, 1] - p2)) < 1e-9 * np.max(np.abs(p2))
    # single-mode runs against the exact-delay reference
    for i in (2, 3):
        a1 = np.zeros_like(amps)
        a1[i] = amps[i]
        t, q = tone_signals(f, a1, t_end=0.08)
        sig = signals.Signals.from_arrays(t, q)
        p = rayleigh.pressure_series(rad, RHO, C0, sig, pt, n0, n1, U)
        ref = exact_tone_amplitude(rad, pt, f, a1)[i]
        assert abs(20 * np.log10(_fit(p, sig.t[n0:n1], f[i]) / ref)) < 0.05


def _ring(rad, rho_xy, x2, phis):
    return np.stack([rho_xy * np.sin(phis), np.full(phis.size, x2), rho_xy * np.cos(phis)], axis=1)


def test_symmetry_m0_axisymmetric_and_m2_cos2theta(wheel):
    modes, rad = wheel
    f = modes["f_hz"]
    U = signals.upsample_factor(FS, 3000.0, 0.05)
    N = 24  # every ring's N_θ is a multiple of 24: rotations by 2π/24 map the panel set onto itself
    phis = 2 * np.pi * np.array([0, N // 8, N // 4, N // 3, N // 2]) / N
    pts = _ring(rad, 0.3, rad.y_front + 0.2, phis)
    for i, m in ((0, 0), (2, 2)):
        a1 = np.zeros(f.size)
        a1[i] = 1.0
        t, q = tone_signals(f, a1, t_end=0.04)
        sig = signals.Signals.from_arrays(t, q)
        times = sig.t[1000:1040]
        p = rayleigh.pressure_at(rad, RHO, C0, sig, pts, times, U)
        scale = np.max(np.abs(p[0]))
        assert scale > 0
        for k, ph in enumerate(phis):
            np.testing.assert_allclose(p[k], np.cos(m * ph) * p[0], atol=1e-9 * scale)
        # on the axle line an m >= 1 mode radiates nothing; m = 0 does
        p_axis = rayleigh.pressure_at(
            rad, RHO, C0, sig, np.array([[0.0, rad.y_front + 0.2, 0.0]]), times, U
        )
        assert (np.max(np.abs(p_axis)) < 1e-9 * scale) == (m > 0)
    # a point off the panel grid: m = 0 still axisymmetric to quadrature accuracy
    a1 = np.zeros(f.size)
    a1[0] = 1.0
    t, q = tone_signals(f, a1, t_end=0.04)
    sig = signals.Signals.from_arrays(t, q)
    pts = _ring(rad, 0.3, rad.y_front + 0.2, np.array([0.0, 0.37 * 2 * np.pi / rad.n_theta]))
    p = rayleigh.pressure_at(rad, RHO, C0, sig, pts, sig.t[1000:1040], U)
    assert np.max(np.abs(p[1] - p[0])) < 1e-3 * np.max(np.abs(p[0]))


def test_mirror_symmetry_of_maps_matches_full_computation(wheel):
    modes, rad = wheel
    f = modes["f_hz"]
    t, q = tone_signals(f, np.ones(f.size), t_end=0.04, phases=np.arange(f.size))
    sig = signals.Signals.from_arrays(t, q)
    U = signals.upsample_factor(FS, 3000.0, 0.05)
    x1 = np.linspace(-0.2, 0.2, 5)
    x3 = np.linspace(0.0, 0.4, 3)
    L = field.level_map(rad, RHO, C0, PREF, sig, x1, x3, rad.y_front + 0.1, 0.02, 2e-4, U)
    L_full = field.level_map(
        rad, RHO, C0, PREF, sig, x1 + 1e-13 * np.arange(5), x3, rad.y_front + 0.1, 0.02, 2e-4, U
    )  # not symmetric: computed column by column
    np.testing.assert_allclose(L, L_full, atol=1e-6)


def test_modal_superposition(wheel):
    modes, rad = wheel
    f = modes["f_hz"]
    U = signals.upsample_factor(FS, 3000.0, 0.05)
    t, qa = tone_signals(f, [1, 0, 2, 0, 0], t_end=0.03)
    _, qb = tone_signals(f, [0, 1, 0, 1, 1], t_end=0.03)
    pt = np.array([0.0, rad.y_front + 1.0, 0.46])
    ps = [
        rayleigh.pressure_series(rad, RHO, C0, signals.Signals.from_arrays(t, q), pt, 500, 900, U)
        for q in (qa, qb, qa + qb)
    ]
    np.testing.assert_allclose(ps[2], ps[0] + ps[1], atol=1e-10 * np.max(np.abs(ps[2])))


# ----------------------------------------------------------------------------- bad input


def test_field_point_on_or_behind_surface_is_refused(wheel):
    modes, rad = wheel
    t, q = tone_signals(modes["f_hz"], np.ones(5), t_end=0.01)
    sig = signals.Signals.from_arrays(t, q)
    for x2 in (rad.y_front, rad.y_front - 0.05, 0.0):
        with pytest.raises(ParameterError, match="on or behind the radiating surface"):
            rayleigh.pressure_at(rad, RHO, C0, sig, np.array([[0.0, x2, 0.3]]), [0.005], 2)
        with pytest.raises(ParameterError, match="on or behind"):
            rayleigh.pressure_series(rad, RHO, C0, sig, np.array([0.0, x2, 0.3]), 10, 20, 2)


def test_sampling_rate_too_low_is_refused():
    with pytest.raises(ParameterError, match="sampling rate 12000 Hz too low for f_max = 7080 Hz"):
        signals.upsample_factor(12000.0, 7080.0, 0.05)


def test_empty_time_window_is_refused(wheel):
    modes, rad = wheel
    t, q = tone_signals(modes["f_hz"], np.ones(5), t_end=0.01)
    sig = signals.Signals.from_arrays(t, q)
    with pytest.raises(ParameterError, match="empty time window"):
        signals.window_samples(sig, 0.02, 0.03)  # after the record
    with pytest.raises(ParameterError, match="empty time window"):
        signals.window_samples(sig, 0.005005, 0.005015)  # between two samples
    with pytest.raises(ParameterError, match="empty time window"):
        rayleigh.pressure_at(rad, RHO, C0, sig, np.array([[0.0, 0.5, 0.3]]), [], 2)


@pytest.mark.parametrize("U", [2, 3, 5])
def test_interpolator_is_scipys_kaiser_fir_and_resample_poly(U):
    """The band-limited interpolation (its own polyphase loop, so that an acoustic run does
    not import scipy.signal) is the window-method FIR of scipy.signal.firwin applied by
    scipy.signal.resample_poly, to rounding (1e-13 relative: a different summation order)."""
    from scipy.signal import firwin, resample_poly

    h = firwin(2 * 32 * U + 1, 1.0 / U, window=("kaiser", 10.0))
    np.testing.assert_allclose(signals._interp_fir(U), h, rtol=0, atol=1e-14 * np.abs(h).max())
    x = np.random.default_rng(U).standard_normal((400, 3))
    want = resample_poly(x, U, 1, axis=0, window=h)
    np.testing.assert_allclose(signals._interpolate(x, U), want, rtol=0,
                               atol=1e-13 * np.abs(want).max())


def test_interpolation_error_at_6khz_is_as_stated():
    """A 6 kHz tone delayed by arbitrary fractions of a sample through the production
    interpolation (f_s = 50 kHz): amplitude within the worst case |cos(πf/(U f_s))|, phase exact."""
    U = signals.upsample_factor(FS, 7080.0, 0.05)
    f = 6000.0
    rad = radiator.revolve(
        np.array([0.01]),
        np.array([0.0]),
        np.array([0.02]),
        np.array([[0.0, 1.0]]),
        np.array([[1.0]]),
        np.array([0]),
        4,
        1.0,
    )
    t = np.arange(0, 0.02, 1 / FS)
    sig = signals.Signals(0.0, FS, np.sin(2 * np.pi * f * t)[:, None])
    worst = signals.interp_worst_err_db(FS, U, f)
    assert -0.05 < worst < 0
    for z in np.linspace(0.2, 0.2 + C0 / FS, 7):  # delays sweep one original sample
        pt = np.array([0.0, z, 0.0])
        n0, n1 = 400, 700
        p = rayleigh.pressure_series(rad, RHO, C0, sig, pt, n0, n1, U)
        ref = exact_tone_amplitude(rad, pt, [f], [1.0])[0]
        err = 20 * np.log10(_fit(p, t[n0:n1], f) / ref)
        assert worst - 0.01 <= err <= 0.01


# ----------------------------------------------------------------------------- the stage


def _params(tmp_path, **over):
    text = settings.PARAMS.read_text()
    rep = {
        "t_start_s = 0.6": "t_start_s = 0.02",
        "t_end_s = 0.8": "t_end_s = 0.1",
        "t_a_s = 0.75": "t_a_s = 0.05",
        "t_b_s = 0.7504": "t_b_s = 0.0504",
        "n_grid = 51": "n_grid = 7",
        "t_start_s = 0.7": "t_start_s = 0.05",
        "n_grid = 21": "n_grid = 5",
        "f_lo_hz = 100.0": "f_lo_hz = 250.0",
        "f_max_hz = 7080.0": "f_max_hz = 3000.0",
        "panels_per_wavelength = 6.0": "panels_per_wavelength = 4.0",
    }
    rep.update(over)
    for a, b in rep.items():
        assert a in text, a
        text = text.replace(a, b)
    path = tmp_path / "acoustic.toml"
    path.write_text(text)
    return path


def _write_inputs(tmp_path, amps=(0.0, 0.0, 3.0, 2.0, 0.0), scale=1.0, name="baseline"):
    modes = synthetic_modes()
    mp = tmp_path / "modal" / "modes.npz"
    write_npz(mp, modes, provenance())
    t, q = tone_signals(modes["f_hz"], np.array(amps) * scale, t_end=0.11)
    rp = tmp_path / "squeal" / name / "response.npz"
    write_npz(rp, {"t_s": t, "qddot": q, "q": q, "qdot": q}, provenance())
    return modes, mp, rp


def test_stage_writes_outputs_and_band_levels_match_exact_tones(tmp_path):
    modes, mp, rp = _write_inputs(tmp_path)
    pp = _params(tmp_path)
    out = tmp_path / "acoustic" / "baseline"
    summ = run(mp, rp, out, pp, summary_path=None)
    for f in ("spectrum_1m.npz", "maps.npz", "summary.json"):
        assert (out / f).exists()
    # the figures are their own actions, drawn from the files the run wrote
    fig14b, fig15 = tmp_path / "fig" / "fig14b_spl_third_octave.png", tmp_path / "fig" / "fig15.png"
    assert pipeline_main(["acoustic", "fig14b", "--spectrum", str(out / "spectrum_1m.npz"),
                          "--modes", str(mp), "--out", str(fig14b)]) == 0
    assert pipeline_main(["acoustic", "fig15", "--maps", str(out / "maps.npz"),
                          "--out", str(fig15)]) == 0
    assert fig14b.stat().st_size > 10_000 and fig15.stat().st_size > 10_000
    # bands holding (2,0) at 380 Hz and (3,0) at 975 Hz: 400 and 1000 Hz
    assert summ["band_hz_2_0"] == 400 and summ["band_hz_3_0"] == 1000
    rad = radiator.wheel_radiator(modes, C0, 3000.0, 4.0)
    pt = np.array([0.0, rad.y_front + 1.0, 0.46])
    amps = np.array([0.0, 0.0, 3.0, 2.0, 0.0])
    ref = exact_tone_amplitude(rad, pt, modes["f_hz"], amps)
    for i, key in ((2, "spl_db_1m_band_400"), (3, "spl_db_1m_band_1000")):
        # Hann window, 12.5 Hz bins: each tone's ±25 Hz main lobe lies inside its band
        assert summ[key] == pytest.approx(20 * np.log10(ref[i] / np.sqrt(2) / PREF), abs=0.1)
    assert summ["spl_max_db_1m"] == pytest.approx(
        max(summ["spl_db_1m_band_400"], summ["spl_db_1m_band_1000"]), abs=1e-9
    )
    maps, _ = read_npz(out / "maps.npz")
    assert maps["L_db"].shape == (2, 2, 7, 7)
    assert np.all(
        maps["L_db"][:, 0].max(axis=(1, 2)) > maps["L_db"][:, 1].max(axis=(1, 2))
    )  # near > far


def test_compare_gives_exact_reduction_for_scaled_response(tmp_path):
    """A response scaled by 1/2 everywhere is 6.02 dB quieter at every point (linearity)."""
    amps = (1.0, 0.0, 3.0, 2.0, 0.0)  # with an m = 0 mode: the field on the axle line is not zero
    modes, mp, rp = _write_inputs(tmp_path, amps)
    _, _, rp2 = _write_inputs(tmp_path, amps, scale=0.5, name="case")
    pp = _params(tmp_path)
    res = compare(mp, rp, rp2, tmp_path / "cmp.npz", pp)
    d, _ = read_npz(tmp_path / "cmp.npz")
    np.testing.assert_allclose(d["reduction_db"], 20 * np.log10(2), atol=1e-6)
    assert res["reduction_max_db_far"] == pytest.approx(6.0206, abs=1e-3)
    assert pipeline_main(["acoustic", "fig20", "--maps", str(tmp_path / "cmp.npz"),
                          "--label", "test", "--out", str(tmp_path / "fig20.png")]) == 0
    assert (tmp_path / "fig20.png").exists()


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        ({"distance_m = 1.0": "distance_m = -0.5"}, "point_1m.distance_m"),
        # a sampling rate too low for the bands asked for
        ({"f_max_hz = 7080.0": "f_max_hz = 30000.0"}, "too low"),
        # windows past the end of the (short, synthetic) record
        ({"t_end_s = 0.8": "t_end_s = 5.0"}, "spectrum.t_end_s = 5.0 s is outside the response"),
        ({"t_b_s = 0.7504": "t_b_s = 0.5"}, "maps.t_b_s = 0.5 s is outside the response"),
    ],
)
def test_cli_bad_input_is_one_line_and_writes_nothing(tmp_path, edit, message):
    modes, mp, rp = _write_inputs(tmp_path)
    pp = _params(tmp_path, **edit)
    out = tmp_path / "acoustic" / "baseline"
    cmd = ["-m", "pipeline", "acoustic", "run", "--modes", str(mp), "--response", str(rp)]
    cmd += ["--out", str(out), "--params", str(pp)]
    r = subprocess.run([sys.executable, *cmd], capture_output=True, text=True)
    assert r.returncode == 2
    assert r.stderr.strip().count("\n") == 0 and message in r.stderr
    assert not out.exists()


def test_summary_json_is_flat(tmp_path):
    modes, mp, rp = _write_inputs(tmp_path)
    pp = _params(tmp_path)
    run(mp, rp, tmp_path / "acoustic" / "baseline", pp)
    s = json.loads((tmp_path / "acoustic" / "baseline" / "summary.json").read_text())
    assert all(not isinstance(v, (list, dict)) for k, v in s.items() if k != "_provenance")
    assert bands.band_index(363.0) == bands.band_index(400.0)


def test_every_acoustic_key_the_schema_validates_is_read(tmp_path, monkeypatch):
    """The spectrum-and-maps run and the Fig 20 comparison read every validated key."""
    from pipeline.acoustic import compare as compare_mod
    from pipeline.acoustic import run as run_mod

    seen = set()
    for mod in (run_mod, compare_mod):
        monkeypatch.setattr(mod, "load_params", recording(settings.load_params, seen))
    amps = (1.0, 0.0, 3.0, 2.0, 0.0)
    modes, mp, rp = _write_inputs(tmp_path, amps)
    _, _, rp2 = _write_inputs(tmp_path, amps, scale=0.5, name="case")
    pp = _params(tmp_path)
    run(mp, rp, tmp_path / "acoustic" / "baseline", pp, summary_path=None)
    compare(mp, rp, rp2, tmp_path / "cmp.npz", pp)
    unread = set(settings.SCHEMA) - seen
    assert not unread, sorted(unread)


def test_no_maps_writes_the_same_spectrum_and_summary_without_the_maps(tmp_path):
    """``--no-maps`` (the shunt scenarios): the spectrum and every non-map entry as with maps."""
    _, mp, rp = _write_inputs(tmp_path)
    pp = _params(tmp_path)
    full = run(mp, rp, tmp_path / "full", pp)
    out = tmp_path / "spec"
    (out).mkdir()
    (out / "maps.npz").write_bytes(b"an earlier run's maps")
    lean = run(mp, rp, out, pp, maps=False)
    assert not (out / "maps.npz").exists()  # an earlier run's maps would not belong here
    a, _ = read_npz(tmp_path / "full" / "spectrum_1m.npz")
    b, _ = read_npz(out / "spectrum_1m.npz")
    assert set(a) == set(b) and all(np.array_equal(a[k], b[k]) for k in a)
    drop = {k for k in full if k.startswith("map_")} | {"spectrum_wall_s"}
    assert drop - {"spectrum_wall_s"} and not any(k.startswith("map_") for k in lean)
    assert {k: v for k, v in full.items() if k not in drop} == {
        k: v for k, v in lean.items() if k not in drop}
    with pytest.raises(ParameterError, match="needs the maps"):
        run(mp, rp, tmp_path / "x", pp, summary_path=tmp_path / "s.json", maps=False)
