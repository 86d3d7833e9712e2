r"""Analysis of a squeal transient: growth rates, limit cycle, spectrum, the flat summary.

Card
----
**Independent check**: the eigenvalues of the system linearised about the
steady state (pipeline.squeal.linear) against the transient's early growth.
Transient rates come from the modal filter η_j(t) = w_j · x(t) (w_j the left
eigenvector), fitted over the first quarter of the linear phase (|Δv2| < 1 % of
γ2 V); a band-passed envelope of the dominant wheel coordinate is kept as a
diagnostic only (``linear.json``): with growth times of milliseconds and mode
spacings of ~100 Hz the eigenvalues cannot be separated by filtering.

The limit cycle is the second half of the record: its r.m.s. velocities, the
drift of the r.m.s. between its quarters, the frequency of the largest peak of
the Hann amplitude spectrum (pipeline.core.signal, parabolic interpolation of
log |X|) and the largest peaks with their nearest wheel modes.

Inputs: the model, the :class:`pipeline.squeal.integrator.Response`, the
eigenvalues. Outputs: plain dicts (the summary is flat and SI).
"""

from __future__ import annotations

import math

import numpy as np

from pipeline.core.signal import amplitude_spectrum
from pipeline.squeal import contact as ct
from pipeline.squeal import operating_point as opmod
from pipeline.squeal.inputs import RADIUS_KEY, as_printed_contact, operating_point
from pipeline.squeal.integrator import Diag, Response, diagonalise, real_projection
from pipeline.squeal.model import Model, real_system
from pipeline.squeal.windows import limit_cycle_from


def peak_frequency(x: np.ndarray, fs: float) -> float:
    """Frequency of the largest spectral peak (Hann, parabolic interpolation of log |X|)."""
    f, A = amplitude_spectrum(x, fs)
    i = int(np.argmax(A[1:-1])) + 1
    a, b, c = np.log(A[i - 1 : i + 2] + 1e-300)
    p = 0.5 * (a - c) / (a - 2 * b + c)
    return float(f[i] + p * (f[1] - f[0]))


def spectral_peaks(x: np.ndarray, fs: float, model: Model, n: int = 5, sep_hz: float = 20.0):
    """Return the ``n`` largest local maxima of the Hann spectrum, ≥ ``sep_hz`` apart.

    Each as (f_hz, amplitude m/s, label of the nearest retained wheel mode).
    """
    f, A = amplitude_spectrum(x, fs)
    loc = np.flatnonzero((A[1:-1] > A[:-2]) & (A[1:-1] >= A[2:])) + 1
    out: list = []
    for i in loc[np.argsort(-A[loc])]:
        if all(abs(f[i] - g) >= sep_hz for g, _, _ in out):
            r = int(np.argmin(np.abs(model.wheel.f_hz - f[i])))
            out.append((float(f[i]), float(A[i]), model.wheel.labels[r]))
        if len(out) == n:
            break
    return out


def growth_rate(
    signal: np.ndarray,
    fs: float,
    f0: float,
    t_stop: float,
    bw_hz: float,
) -> tuple[float, float, float]:
    """Exponential growth rate (1/s) of ``signal`` near ``f0`` from its band-passed envelope.

    The record [0, t_stop] is tapered to zero over its last 4σ_t (so that its abrupt
    end does not leak into the band), zero-padded and filtered by a Gaussian band
    of standard deviation ``bw_hz`` (σ_t = 1/(2π bw)) on the analytic signal; the
    rate is the least-squares slope of log |envelope| over
    [max(3σ_t, 0.3 t_stop), t_stop − 7σ_t]. Exponentials are eigenfunctions of the
    convolution, so away from the edges the filter does not bias the rate.
    Returns (σ, t_a, t_b); σ is NaN when that window is shorter than 2σ_t or when
    log |envelope| departs from a straight line by more than 0.05 (r.m.s.).
    """
    n_stop = int(t_stop * fs)
    sig_t = 1 / (2 * np.pi * bw_hz)
    t = np.arange(n_stop) / fs
    taper = np.clip((t_stop - t) / (4 * sig_t), 0.0, 1.0)
    x = signal[:n_stop] * np.sin(0.5 * np.pi * taper) ** 2
    nfft = 1 << int(np.ceil(np.log2(2 * max(len(x), 2))))
    X = np.fft.fft(x, nfft)
    f = np.fft.fftfreq(nfft, 1 / fs)
    H = np.where(f > 0, 2 * np.exp(-0.5 * ((f - f0) / bw_hz) ** 2), 0.0)
    env = np.abs(np.fft.ifft(X * H)[: len(x)])
    ta, tb = max(3 * sig_t, 0.3 * t_stop), t_stop - 7 * sig_t
    sel = (t >= ta) & (t <= tb) & (env > 0)
    if sel.sum() < 10 or tb - ta < 2 * sig_t:
        return float("nan"), ta, tb
    coef = np.polyfit(t[sel], np.log(env[sel]), 1)
    resid = np.log(env[sel]) - np.polyval(coef, t[sel])
    if np.std(resid) > 0.05:  # not one clean exponential: another mode is in the band
        return float("nan"), ta, tb
    return float(coef[0]), ta, tb


def modal_filter_rate(eta: np.ndarray, t: np.ndarray, t_lin: float) -> float:
    """Growth rate (1/s) of a modal-filter output η(t) = w·x(t).

    Slope of log|η| on [0, 0.25 t_lin], early in the linear phase, before a
    faster-growing eigenvalue can leak into η through the O(h²) difference
    between the discrete and the continuous eigenvectors.
    """
    sel = (t <= 0.25 * t_lin) & (np.abs(eta) > 0)
    if sel.sum() < 10:
        return float("nan")
    return float(np.polyfit(t[sel], np.log(np.abs(eta[sel])), 1)[0])


def analyse(
    model: Model,
    resp: Response,
    q: np.ndarray,
    stab: list[dict],
    fs: float,
    dg: Diag | None = None,
    linear_fraction: float = 0.01,
) -> dict:
    """Growth rates from the transient, limit-cycle amplitude and dominant frequency.

    The linear phase ends when |Δv2| first reaches ``linear_fraction`` of the steady
    sliding velocity γ2 V (1 %: the slope of μ2 then still differs from its
    linearisation by well under 10 %). Two transient growth rates per unstable
    eigenvalue: ``sigma_transient_per_s`` from the modal filter η = w·x(t) (w the
    left eigenvector; separates every eigenvalue exactly, as long as the transient
    follows the linearised dynamics) and ``sigma_bandpass_per_s`` from the
    band-passed envelope of the dominant wheel mode's coordinate (what a
    measurement would give; NaN where the modes cannot be separated in time).
    """
    c = model.contact
    t = resp.t
    thresh = linear_fraction * c.gamma0 * c.law.V
    above = np.flatnonzero(np.abs(resp.Y[:, 0]) >= thresh)
    above = above[t[above] > 0.002] if above.size else above
    t_lin = float(t[above[0]]) if above.size else float(t[-1])
    out: dict = {"t_linear_end_s": t_lin}
    out["unstable"] = _transient_rates(model, stab, q, _filters(model, dg, resp, stab), t,
                                       t_lin, fs)
    out.update(_limit_cycle(model, resp, fs))
    out["F3_min_N"] = float(np.min(resp.U[:, 1] + c.N))
    return out


def _rate_and_peak_keys(ana: dict, unstable: list[dict]) -> dict:
    """Summary keys per unstable wheel mode (linear vs transient rate) and per spectral peak."""
    s: dict = {}
    best: dict[str, dict] = {}
    for e in ana["unstable"]:
        lab = e["mode"]
        if lab not in best or e["sigma_per_s"] > best[lab]["sigma_per_s"]:
            best[lab] = e
    worst = 0.0
    for lab, e in best.items():
        s[f"growth_rate_per_s_{lab}_linear"] = e["sigma_per_s"]
        s[f"growth_rate_per_s_{lab}_transient"] = e["sigma_transient_per_s"]
        s[f"unstable_freq_hz_{lab}"] = e["f_hz"]
        if np.isfinite(e["sigma_transient_per_s"]):
            worst = max(worst, abs(e["sigma_transient_per_s"] / e["sigma_per_s"] - 1))
    s["growth_rate_max_rel_difference"] = worst
    f_unst = np.array([e["f_hz"] for e in unstable]) if unstable else np.array([np.nan])

    def nearest(f):
        j = int(np.nanargmin(np.abs(f_unst - f))) if unstable else 0
        return float(f_unst[j]), float(abs(f / f_unst[j] - 1)) if unstable else float("nan")

    s["squeal_freq_nearest_unstable_hz"], s["squeal_freq_rel_difference_to_linear"] = nearest(
        ana["squeal_freq_hz"]
    )
    for k, (f, A, lab) in enumerate(ana["peaks"], start=1):
        s[f"spectral_peak_{k}_hz"] = f
        s[f"spectral_peak_{k}_m_per_s"] = A
        s[f"spectral_peak_{k}_nearest_mode"] = lab
        s[f"spectral_peak_{k}_nearest_unstable_hz"] = nearest(f)[0]
    return s


def _filters(model: Model, dg: Diag | None, resp: Response, stab: list[dict]) -> dict:
    """Return the modal filter η(t) = w·x(t) of each unstable eigenvalue, by index in ``stab``.

    w is its left eigenvector; x = [x, u2] for the relaxed contact.
    """
    idx = [i for i, e in enumerate(stab) if e["sigma_per_s"] > 0]
    if not idx:
        return {}
    n_x = real_system(model).A.shape[0]
    w = np.array([stab[i]["_left"] for i in idx]).T  # (n_x or n_x + 1, m)
    m = len(idx)
    P = real_projection(dg or diagonalise(model), resp, np.hstack([w[:n_x].real,
                                                                   w[:n_x].imag]))
    eta = P[:, :m] + 1j * P[:, m:]
    if w.shape[0] == n_x + 1:  # relaxed: the last state is u2
        eta += resp.U[:, :1] * w[n_x][None, :]
    return {i: eta[:, j] for j, i in enumerate(idx)}


def _transient_rates(model: Model, stab: list[dict], q, eta: dict, t, t_lin: float,
                     fs: float) -> list[dict]:
    """Return, per unstable eigenvalue, its modal-filter rate and band-passed envelope rate.

    ``eta``: the modal filters (:func:`_filters`).
    """
    f_modes = model.wheel.f_hz
    rates = []
    for i, e in enumerate(stab):
        if e["sigma_per_s"] <= 0 or e["f_hz"] <= 0 or e["f_hz"] > fs / 2:
            continue
        r = e["mode_index"]
        # band: narrow enough to separate the neighbouring modes, wide enough that the
        # filter's time scale σ_t = 1/(2π bw) fits 20 times into the linear phase
        others = np.abs(np.delete(f_modes, r) - e["f_hz"]) if model.wheel.n > 1 else np.array([1e9])
        bw = float(max(20.0 / (2 * np.pi * t_lin), min(0.3 * others.min(), 0.05 * e["f_hz"])))
        col = model.wheel.index[r]
        s_bp, ta, tb = growth_rate(q[:, col], fs, e["f_hz"], t_lin, bw)
        # a faster-growing eigenvalue that the band does not suppress by 100 x over the
        # linear phase swamps the envelope: then this mode is not separable by filtering
        for o in stab:
            if o is not e and o["sigma_per_s"] > e["sigma_per_s"] and o["f_hz"] > 0:
                att = -0.5 * ((o["f_hz"] - e["f_hz"]) / bw) ** 2
                if att + (o["sigma_per_s"] - e["sigma_per_s"]) * t_lin > math.log(0.01):
                    s_bp = float("nan")
                    break
        s_mf = modal_filter_rate(eta[i], t, t_lin)
        rates.append(
            {
                **{k: v for k, v in e.items() if not k.startswith("_")},
                "sigma_transient_per_s": s_mf,
                "sigma_bandpass_per_s": s_bp,
                "fit_from_s": ta,
                "fit_to_s": tb,
                "bandwidth_hz": bw,
            }
        )
    return rates


def _limit_cycle(model: Model, resp: Response, fs: float) -> dict:
    """Limit-cycle metrics of the second half of the record (module card)."""
    out: dict = {}
    t, v2w = resp.t, resp.Y[:, 2]
    t_lc = limit_cycle_from(t)
    lc = t >= t_lc
    out["lc_from_s"] = float(t_lc)
    out["v_lat_wheel_rms_m_per_s"] = float(np.sqrt(np.mean((v2w[lc] - v2w[lc].mean()) ** 2)))
    half = t >= 0.75 * t[-1]
    first = lc & ~half
    r1 = np.sqrt(np.mean(v2w[first] ** 2)) if first.any() else 0.0
    r2 = np.sqrt(np.mean(v2w[half] ** 2)) if half.any() else 0.0
    out["lc_rms_drift"] = float(abs(r2 - r1) / max(r2, 1e-300))
    out["squeal_freq_hz"] = peak_frequency(v2w[lc], fs) if lc.sum() > 8 else float("nan")
    out["peaks"] = spectral_peaks(v2w[lc], fs, model) if lc.sum() > 8 else []
    out["v_lat_rail_rms_m_per_s"] = float(np.std(resp.Y[lc, 4]))
    out["v_vert_wheel_rms_m_per_s"] = float(np.std(resp.Y[lc, 3]))
    return out


def modal_participation(model: Model, q: np.ndarray, qd: np.ndarray, sel, n: int = 3):
    """Wheel modes with the largest mean modal energy (ω² q² + q̇²)/2 over ``sel`` (share)."""
    cols = model.wheel.index
    e = 0.5 * np.mean(model.wheel.omega**2 * q[sel][:, cols] ** 2 + qd[sel][:, cols] ** 2, axis=0)
    order = np.argsort(-e)[:n]
    tot = e.sum() if e.sum() > 0 else 1.0
    return [(model.wheel.labels[r], float(model.wheel.f_hz[r]), float(e[r] / tot)) for r in order]


def summary_values(
    model: Model, p: dict, ana: dict, stab: list[dict], resp: Response, dt: float
) -> dict:
    """Flat SI summary of a transient (``summary.json``)."""
    c = model.contact
    unstable = [e for e in stab if e["sigma_per_s"] > 0]
    labels = []
    for e in unstable:
        if e["mode"] not in labels:
            labels.append(e["mode"])
    s = {
        "squeal_freq_hz": ana["squeal_freq_hz"],
        "unstable_modes": ",".join(labels),
        "n_unstable_eigenvalues": len(unstable),
        "v_lat_wheel_rms_m_per_s": ana["v_lat_wheel_rms_m_per_s"],
        "v_lat_rail_rms_m_per_s": ana["v_lat_rail_rms_m_per_s"],
        "v_vert_wheel_rms_m_per_s": ana["v_vert_wheel_rms_m_per_s"],
        "limit_cycle_from_s": ana["lc_from_s"],
        "limit_cycle_rms_drift": ana["lc_rms_drift"],
        "linear_regime_end_s": ana["t_linear_end_s"],
        "F3_min_N": ana["F3_min_N"],
        "hertz_a_m": c.hertz.a,
        "hertz_b_m": c.hertz.b,
        "hertz_delta_m": c.hertz.delta,
        "hertz_p0_Pa": c.hertz.p0,
        "k_hertz_n_per_m": c.hertz.k_h,
        "kalker_c22": c.C22,
        "shear_modulus_Pa": c.G,
        "creep_coefficient_K": c.law.K,
        "mu0_steady": c.mu0_0,
        "mu2_steady": c.mu2_0,
        "Gamma2_steady": c.Gamma_0,
        "dmu2_dgamma_steady": c.slope_0,
        "dmu0_dgamma_steady": ct.mu0_scalar(c.gamma0, c.law.V, c.law.mu_stat, c.law.c1, c.law.c2)[
            1
        ],
        "friction_slope_table1": p["curving.friction_slope_table1"],
        "negative_damping_N_s_per_m": -c.slope_0 * c.N / c.law.V,
        "creep_reduction_factor": opmod.creep_factor(as_printed_contact(p), c),
        "contact_rolling_radius_m": p[RADIUS_KEY],
        **{f"operating_point_{k}": v for k, v in operating_point(p).as_dict().items()},
        "v_lat_rail_over_wheel_rms": ana["v_lat_rail_rms_m_per_s"]
        / ana["v_lat_wheel_rms_m_per_s"],
        "dt_s": dt,
        "n_modes_retained": model.wheel.n,
        "f_max_retained_hz": float(model.wheel.f_hz.max()),
        "wall_s": resp.wall_s,
        "sim_s_per_wall_s": float(resp.t[-1] - resp.t[0]) / resp.wall_s,
    }
    s.update(_rate_and_peak_keys(ana, unstable))
    if unstable:
        top = unstable[0]
        s["fastest_unstable_mode"] = top["mode"]
        s["fastest_unstable_freq_hz"] = top["f_hz"]
        s["fastest_growth_rate_per_s"] = top["sigma_per_s"]
    return s
