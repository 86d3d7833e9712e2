"""Pressure at field points by the Rayleigh integral (paper eq 11): the two evaluators.

Rayleigh integral (paper eq 11; Kinsler, Frey et al., *Fundamentals of
Acoustics*, 4th ed., §7.4; Pierce, *Acoustics*, §5.2), pressure at a field
point P in front of a plane baffled radiator:

    p(P, t) = (ρ0 / 2π) ∫_A a_n(Q, t − R/c0) / R dA,     R = |P − Q|

with a_n the normal acceleration (m/s²), ρ0 (kg/m³) and c0 (m/s) from
:func:`pipeline.core.materials.air`, summed over the panels of a
:class:`pipeline.acoustic.radiator.Radiator` with the delayed modal signals of
pipeline.acoustic.signals.

Two evaluators share that interpolation (and agree to round-off, tested):
* :func:`pressure_at` — direct delay-and-sum over panels for a few output
  times at many points (the Fig 15 maps; numba, parallel over points);
* :func:`pressure_series` — per field point, one FIR kernel per mode on the
  fine grid (the panel weights W_ij split linearly onto the two fine delay bins
  around τ_j, :func:`fir_kernels`, a sparse product), folded with the
  interpolation FIR and applied to q̈_i by FFT at the original rate: long records
  at few points (spectra, Fig 14b, Fig 20 RMS maps).

Field points on or behind the radiating surface are refused (eq 11 holds only in
front of it). Output: pressures in Pa.
"""

from __future__ import annotations

import math

import numpy as np
import scipy.sparse as sp
from scipy.fft import irfft, next_fast_len, rfft

from pipeline.acoustic.kernels import delay_sum, panel_signals
from pipeline.acoustic.radiator import Radiator
from pipeline.acoustic.signals import Signals, fine_filter, segment, upsample_segment
from pipeline.core.errors import ParameterError


def check_points(rad: Radiator, points: np.ndarray) -> np.ndarray:
    """Return points (N, 3); refuse any on or behind the radiating surface (eq 11 validity)."""
    pts = np.atleast_2d(np.asarray(points, dtype=float))
    if pts.ndim != 2 or pts.shape[1] != 3 or not np.all(np.isfinite(pts)):
        raise ParameterError("field points must be finite (N, 3) coordinates X1, X2, X3 in m")
    bad = pts[:, 1] <= rad.y_front + 1e-9
    if np.any(bad):
        k = int(np.argmax(bad))
        raise ParameterError(
            f"field point {k} at X2 = {pts[k, 1]:.4g} m is on or behind the radiating "
            f"surface (its front is at X2 = {rad.y_front:.4g} m); the Rayleigh "
            "integral (eq 11) holds only in front of it"
        )
    return pts


def _delay_bounds(rad: Radiator, pts: np.ndarray, c0: float) -> tuple[float, float]:
    """Bounds on min and max delay R/c0 over all point-panel pairs (bounding box, s)."""
    lo, hi = rad.xyz.min(axis=0), rad.xyz.max(axis=0)
    dmin = np.linalg.norm(np.maximum(np.maximum(lo - pts, pts - hi), 0.0), axis=1)
    dmax = np.linalg.norm(np.maximum(np.abs(pts - lo), np.abs(pts - hi)), axis=1)
    return float(dmin.min() / c0), float(dmax.max() / c0)


def pressure_at(
    rad: Radiator,
    rho0: float,
    c0: float,
    sig: Signals,
    points: np.ndarray,
    times: np.ndarray,
    U: int,
    block: int = 1024,
) -> np.ndarray:
    """Pressure p (Pa), shape (N, T), at ``points`` (N, 3) and ``times`` (T,) by delay-and-sum.

    Direct Rayleigh sum (eq 11) over all panels; the panel accelerations are
    formed on the fine grid from the upsampled modal accelerations.
    """
    pts = check_points(rad, points)
    times = np.atleast_1d(np.asarray(times, dtype=float))
    if times.size == 0:
        raise ParameterError("pressure_at: empty time window (no output times)")
    dt_out = (times[-1] - times[0]) / (times.size - 1) if times.size > 1 else 1.0 / sig.fs
    if times.size > 1 and np.max(np.abs(np.diff(times) - dt_out)) > 1e-9 / sig.fs:
        raise ParameterError("pressure_at: output times must be uniformly spaced")
    tau_lo, tau_hi = _delay_bounds(rad, pts, c0)
    n_start = math.floor((times.min() - tau_hi - sig.t0) * sig.fs) - 2
    n_stop = math.ceil((times.max() - tau_lo - sig.t0) * sig.fs) + 3
    qf, n0 = upsample_segment(sig, n_start, n_stop, U)
    t_fine0 = sig.t0 + n0 / sig.fs
    fsf = sig.fs * U
    mu, inv, _ = rad.cos_table()
    # a[s, mu, k]: lateral acceleration amplitude of harmonic mu on segment s (m/s²)
    nf = qf.shape[0]
    a = np.zeros((rad.u_lat.shape[1], mu.size, nf))  # contiguous (M, nf) per segment
    for iu in range(mu.size):
        sel = inv == iu
        a[:, iu, :] = rad.u_lat[sel].T @ qf[:, sel].T
    # panels are ring-major (revolve): ring q holds panels ring_start[q] .. ring_start[q+1]
    start = rad.ring_start
    out = np.zeros((pts.shape[0], times.size))
    x_first = (times[0] - t_fine0) * fsf
    q0 = 0
    while q0 < start.size - 1:
        q1 = q0 + 1
        while q1 < start.size - 1 and start[q1 + 1] - start[q0] <= block:
            q1 += 1
        j0, j1 = start[q0], start[q1]
        panel = np.empty((j1 - j0, nf))
        panel_signals(a, rad.seg[j0:j1], rad.theta[j0:j1], mu.astype(float), panel)
        delay_sum(
            pts,
            rad.xyz[j0:j1],
            rad.area[j0:j1],
            panel,
            x_first,
            dt_out * fsf,
            c0,
            fsf,
            times.size,
            out,
            64,
        )
        q0 = q1
    return out * (rho0 / (2 * np.pi))


def fir_kernels(wt: np.ndarray, xyz: np.ndarray, point: np.ndarray, c0: float, tau0: float,
                fsf: float, L: int) -> np.ndarray:
    """Per-mode FIR kernels g[i, k] (modes, L) on the fine delay grid at one field point.

    Panel j's weight ``wt[j, i]`` (:meth:`Radiator.weights`) over R_j goes to the two
    fine bins around its delay x_j = (R_j/c0 − tau0)·fsf, split linearly,
    (1 − φ_j) to ⌊x_j⌋ and φ_j to ⌊x_j⌋ + 1: g = Sᵀ-weighted sums, with S the
    (L, panels) sparse matrix of those two entries per panel.
    """
    R = np.sqrt(((point - xyz) ** 2).sum(axis=1))
    x = (R / c0 - tau0) * fsf
    b = np.floor(x).astype(np.intp)
    phi = x - b
    P = R.size
    S = sp.csr_matrix((np.concatenate([(1.0 - phi) / R, phi / R]),
                       (np.concatenate([b, b + 1]), np.tile(np.arange(P), 2))), shape=(L, P))
    return (S @ wt).T


def pressure_series(
    rad: Radiator, rho0: float, c0: float, sig: Signals, point: np.ndarray, n0: int, n1: int, U: int
) -> np.ndarray:
    """Pressure p (Pa) at one point at the original samples n0 ≤ n < n1 (per-mode FIR kernels)."""
    return pressure_series_many(rad, rho0, c0, [sig], np.atleast_2d(point), n0, n1, U)[0, 0]


def pressure_series_many(
    rad: Radiator,
    rho0: float,
    c0: float,
    sigs: list[Signals],
    points: np.ndarray,
    n0: int,
    n1: int,
    U: int,
    reduce=None,
) -> np.ndarray:
    """Pressure records at several points for several responses sampled alike.

    For each point the per-mode FIR kernels g_i[k] on the fine grid (panel weights
    split onto the fine delay bins, delays measured from a whole-sample delay D
    common to all points) act on the upsampled q̈_i, and the record is read at
    every U-th fine sample (the original samples). Both steps are linear and
    time-invariant, so they are done at the original rate: with h the
    interpolation FIR on the zero-stuffed signal (centre C = 32 U,
    :func:`pipeline.acoustic.signals.fine_filter`),

        p[n] = (ρ0/2π) Σ_i Σ_l d_i[l] q̈_i[n − D + C/U − l],    d_i[l] = (g_i ∗ h)[l U],

    the same sums as convolving the upsampled signals on the fine grid, in 1/U of
    the transform length (tests compare with :func:`pressure_at`'s direct
    delay-and-sum). d_i comes from an FFT convolution on the fine grid (kernel
    length only), then one FFT convolution per point and response at the original
    rate. Returns (len(sigs), N, n1 − n0) pressures (Pa), or ``reduce(p)`` per
    record (e.g. the mean square) with shape (len(sigs), N).
    """
    pts = check_points(rad, points)
    if n1 <= n0:
        raise ParameterError(f"pressure_series: empty time window (samples {n0}..{n1})")
    fs = sigs[0].fs
    tau_lo, tau_hi = _delay_bounds(rad, pts, c0)
    D = math.floor(tau_lo * fs)  # whole original samples of delay
    tau0 = D / fs
    fsf = fs * U
    L = math.floor((tau_hi - tau0) * fsf) + 2  # fine kernel length
    h, centre = fine_filter(U)
    Ld = (L - 1 + h.size - 1) // U + 1  # taps of d_i at the original rate
    a = n0 - D + centre // U - (Ld - 1)  # first original sample the window reads
    b = n1 - D + centre // U  # one past the last
    M = n1 - n0
    Nc = next_fast_len(b - a + Ld - 1)  # linear convolution at the original rate
    Nf = next_fast_len(L + h.size - 1)  # kernel ∗ interpolation FIR on the fine grid
    H = rfft(h, Nf)
    segs = [segment(sig.qddot, a, b) for sig in sigs]
    # modes whose q̈ is identically zero over the segment (not retained by the
    # squeal model, or silent) contribute nothing: they are skipped (exact)
    active = np.zeros(rad.n_modes, bool)
    for seg in segs:
        active |= np.any(seg != 0.0, axis=0)
    if not np.any(active):
        active[0] = True
    act = np.nonzero(active)[0]
    # spectra as (mode, frequency), contiguous like each point's kernel spectra: the
    # sum over modes runs over rows in memory order
    Q = [np.ascontiguousarray(rfft(seg[:, act], Nc, axis=0).T) for seg in segs]
    wt = np.ascontiguousarray(rad.weights()[:, act])  # (P, modes): point-independent
    scale = rho0 / (2 * np.pi)
    shape = (len(sigs), pts.shape[0]) if reduce else (len(sigs), pts.shape[0], M)
    out = np.zeros(shape)
    for ip, pt in enumerate(pts):
        g = fir_kernels(wt, rad.xyz, pt, c0, tau0, fsf, L)
        d = irfft(rfft(g, Nf, axis=1) * H, Nf, axis=1)[:, : (Ld - 1) * U + 1 : U]
        G = rfft(d, Nc, axis=1)
        for k, Qk in enumerate(Q):
            p = irfft(np.einsum("ik,ik->k", Qk, G), Nc)[Ld - 1 : Ld - 1 + M] * scale
            out[k, ip] = reduce(p) if reduce else p
    return out

