"""Verification of the Rayleigh evaluators on the baffled circular piston (exact solutions).

Baffled piston of radius a (Kinsler, Frey et al., *Fundamentals of Acoustics*,
4th ed., §7.4-7.5), built through the same revolve path as the wheel
(:func:`pipeline.acoustic.radiator.piston_radiator`):

* exact on-axis transient p(z, t) = ρ0 c0 [v(t − z/c0) − v(t − √(z² + a²)/c0)];
* exact on-axis harmonic amplitude 2 ρ0 c0 U |sin(k(√(z²+a²) − z)/2)| (eq 7.4.5);
* far-field directivity |2 J1(ka sin ϑ)/(ka sin ϑ)| (eq 7.5.11).

:func:`verify_piston` runs the three checks at the production panel size; its
errors (dB) go into the acoustic stage summary. Inputs: air properties and the
[discretisation] parameters. Output: a dict of errors.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.special import j1

from pipeline.acoustic.radiator import (
    Radiator,
    default_n_theta,
    panel_size_m,
    piston_radiator,
)
from pipeline.acoustic.rayleigh import pressure_at, pressure_series
from pipeline.acoustic.signals import Signals, upsample_factor, window_samples


def piston_exact_transient(v, z: np.ndarray, a: float, t: np.ndarray, rho0: float, c0: float):
    """Exact on-axis p(z, t) = ρ0 c0 [v(t − z/c0) − v(t − √(z² + a²)/c0)] (Kinsler §7.4)."""
    return rho0 * c0 * (v(t - z / c0) - v(t - np.sqrt(z**2 + a**2) / c0))


def piston_exact_amplitude(U0: float, k: float, z: np.ndarray, a: float, rho0: float, c0: float):
    """Exact on-axis harmonic amplitude 2 ρ0 c0 U |sin(k(√(z²+a²) − z)/2)| (Kinsler eq 7.4.5)."""
    return 2 * rho0 * c0 * U0 * np.abs(np.sin(0.5 * k * (np.sqrt(z**2 + a**2) - z)))


def piston_directivity(ka_sin: np.ndarray) -> np.ndarray:
    """Far-field directivity |2 J1(x)/x| of the baffled piston (Kinsler eq 7.5.11)."""
    x = np.asarray(ka_sin, dtype=float)
    out = np.ones_like(x)
    nz = np.abs(x) > 1e-12
    out[nz] = np.abs(2 * j1(x[nz]) / x[nz])
    return out


def _harmonic_signals(
    U0: float, f_hz: float, fs: float, t_end: float, n_ramp: float = 4.0
) -> Signals:
    """Return the piston acceleration for v = U0 w(t) sin ωt, w a C² onset over n_ramp periods."""
    t = np.arange(0.0, t_end, 1.0 / fs)
    w = 2 * np.pi * f_hz
    Tr = n_ramp / f_hz
    s = np.clip(t / Tr, 0, 1)
    ramp = s**3 * (10 - 15 * s + 6 * s**2)  # smoothstep, C² at both ends
    dramp = 30 * s**2 * (1 - s) ** 2 / Tr
    acc = U0 * (dramp * np.sin(w * t) + ramp * w * np.cos(w * t))
    return Signals(0.0, fs, acc[:, None])


def _fit_amplitude(p: np.ndarray, t: np.ndarray, f_hz: float) -> float:
    """Amplitude of the f_hz component of p(t) by least squares on sin, cos."""
    w = 2 * np.pi * f_hz
    A = np.stack([np.sin(w * t), np.cos(w * t)], axis=1)
    c, *_ = np.linalg.lstsq(A, p, rcond=None)
    return float(np.hypot(*c))


def piston_harmonic_on_axis(
    rad: Radiator,
    a: float,
    f_hz: float,
    z: np.ndarray,
    rho0: float,
    c0: float,
    fs: float,
    U: int,
    method: str = "series",
) -> tuple[np.ndarray, np.ndarray]:
    """Numerical and exact on-axis harmonic amplitudes (Pa) of a piston (U0 = 1 mm/s)."""
    U0 = 1e-3
    z = np.asarray(z, dtype=float)
    t_delay = np.sqrt(z.max() ** 2 + a**2) / c0
    t_on = 4.0 / f_hz + t_delay + 30 / fs
    t_end = t_on + 10.0 / f_hz
    sig = _harmonic_signals(U0, f_hz, fs, t_end + 0.002)
    n0, n1 = window_samples(sig, t_on, t_end)
    t = sig.t[n0:n1]
    pts = np.stack([np.zeros_like(z), z, np.zeros_like(z)], axis=1)
    if method == "series":
        num = np.array(
            [
                _fit_amplitude(pressure_series(rad, rho0, c0, sig, pt, n0, n1, U), t, f_hz)
                for pt in pts
            ]
        )
    else:
        p = pressure_at(rad, rho0, c0, sig, pts, t, U)
        num = np.array([_fit_amplitude(pi, t, f_hz) for pi in p])
    return num, piston_exact_amplitude(U0, 2 * np.pi * f_hz / c0, z, a, rho0, c0)


def piston_directivity_far(
    rad: Radiator,
    a: float,
    f_hz: float,
    r_far: float,
    angles_rad: np.ndarray,
    rho0: float,
    c0: float,
    fs: float,
    U: int,
    method: str = "at",
):
    """Numerical |p(ϑ)|/|p(0)| on an arc of radius r_far in the X1-X2 plane, and the exact D(ϑ)."""
    U0 = 1e-3
    ang = np.concatenate([[0.0], np.asarray(angles_rad, dtype=float)])
    pts = np.stack([r_far * np.sin(ang), r_far * np.cos(ang), np.zeros_like(ang)], axis=1)
    t_on = 4.0 / f_hz + (r_far + a) / c0 + 30 / fs
    t_end = t_on + 10.0 / f_hz
    sig = _harmonic_signals(U0, f_hz, fs, t_end + 0.002)
    n0, n1 = window_samples(sig, t_on, t_end)
    t = sig.t[n0:n1]
    if method == "series":
        amp = np.array(
            [
                _fit_amplitude(pressure_series(rad, rho0, c0, sig, pt, n0, n1, U), t, f_hz)
                for pt in pts
            ]
        )
    else:
        amp = np.array(
            [_fit_amplitude(pi, t, f_hz) for pi in pressure_at(rad, rho0, c0, sig, pts, t, U)]
        )
    k = 2 * np.pi * f_hz / c0
    return amp[1:] / amp[0], piston_directivity(k * a * np.sin(ang[1:]))


def verify_piston(
    rho0: float,
    c0: float,
    f_max_hz: float,
    ppw: float,
    err_db: float,
    fs: float = 50000.0,
    method: str = "series",
) -> dict:
    """Run the three piston checks at the production panel size h = c0/(f_max · ppw).

    * on-axis transient: a = 0.2 m, raised-cosine velocity pulse of 0.5 ms,
      z = 0.1 … 2.5 m; error of the RMS level over the record (dB);
    * on-axis harmonic: a = 0.46 m (the wheel radius), f = 363, 972, 3000, 6000 Hz,
      z = 0.1 … 2.5 m, at points within 20 dB of the maximum 2ρ0c0U;
    * far-field directivity: a = 0.1 m, ka = 4, r = 10 m, ϑ = 0 … 80°, at
      points within 20 dB of the axis.
    """
    h = panel_size_m(c0, f_max_hz, ppw)
    U = upsample_factor(fs, f_max_hz, err_db)
    out = {"piston_panel_size_m": h, "piston_fs_hz": fs, "piston_upsample": U}
    # transient
    a = 0.2
    rad = piston_radiator(a, math.ceil(a / h), default_n_theta(a, h, 0))
    Tp = 0.5e-3

    def v(t):
        return np.where((t > 0) & (t < Tp), 0.5e-3 * (1 - np.cos(2 * np.pi * t / Tp)), 0.0)

    t = np.arange(0.0, 0.012, 1 / fs)
    acc = np.where((t > 0) & (t < Tp), 0.5e-3 * 2 * np.pi / Tp * np.sin(2 * np.pi * t / Tp), 0.0)
    sig = Signals(0.0, fs, acc[:, None])
    errs = []
    for z in (0.1, 0.5, 1.0, 2.5):
        p = pressure_series(rad, rho0, c0, sig, np.array([0.0, z, 0.0]), 0, t.size, U)
        pe = piston_exact_transient(v, z, a, t, rho0, c0)
        errs.append(abs(10 * np.log10(np.sum(p**2) / np.sum(pe**2))))
    out["piston_transient_err_db"] = max(errs)
    # harmonic on-axis
    a = 0.46
    rad = piston_radiator(a, math.ceil(a / h), default_n_theta(a, h, 0))
    z = np.array([0.1, 0.25, 0.5, 1.0, 1.7, 2.5])
    errs = []
    for f in (363.0, 972.0, 3000.0, 6000.0):
        num, ex = piston_harmonic_on_axis(rad, a, f, z, rho0, c0, fs, U, method)
        ok = ex >= 0.1 * 2 * rho0 * c0 * 1e-3
        errs.append(np.max(np.abs(20 * np.log10(num[ok] / ex[ok]))))
    out["piston_on_axis_err_db"] = float(max(errs))
    # directivity
    a = 0.1
    k = 4.0 / a
    f = k * c0 / (2 * np.pi)
    rad = piston_radiator(a, math.ceil(a / h), default_n_theta(a, h, 0))
    ang = np.deg2rad(np.arange(5.0, 81.0, 5.0))
    num, ex = piston_directivity_far(rad, a, f, 10.0, ang, rho0, c0, fs, U, method="at")
    ok = ex >= 0.1
    out["piston_directivity_err_db"] = float(np.max(np.abs(20 * np.log10(num[ok] / ex[ok]))))
    return out

