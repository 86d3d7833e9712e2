"""Sampled modal accelerations and their band-limited delay (the signals the Rayleigh sum delays).

Delayed signals. q̈_i is sampled at f_s; it is first upsampled by an integer U
with a polyphase Kaiser FIR (band-limited interpolation: Kaiser β = 10, 64 taps
per original sample, pass band to 0.4 f_s with ripple ≈ 1e-5), then evaluated at t − τ_j by linear
interpolation on the fine grid Δ' = 1/(U f_s). Linear interpolation at a
fractional position has the amplitude response (1 − φ) + φ e^{−iωΔ'} relative to
the exact delay, worst at φ = 1/2: |cos(ω Δ'/2)|. U is chosen so that this worst
case stays below ``interp_err_db`` (0.05 dB) at f_max:
U = ⌈π f_max / (f_s arccos 10^(−err/20))⌉ (e.g. f_s = 50 kHz, f_max = 7.08 kHz:
U = 5, fine rate 250 kHz, worst 0.04 dB). f_s below f_max/0.4 is refused.

Inputs: t_s (k,) and qddot (k, n) of a squeal response. Outputs: :class:`Signals`,
the upsampled segments the evaluators of pipeline.acoustic.rayleigh delay, and
the sample ranges of time windows.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from pipeline.core.errors import ParameterError, ResultError

MIN_FS_RATIO = 2.5  # f_s ≥ 2.5 f_max: the interpolator's Kaiser passband reaches ≈ 0.4 f_s


@dataclass(frozen=True)
class Signals:
    """Uniformly sampled modal accelerations q̈ (k, n) from t0 (s) at rate fs (Hz)."""

    t0: float
    fs: float
    qddot: np.ndarray

    @property
    def t(self) -> np.ndarray:
        """Sample times (s)."""
        return self.t0 + np.arange(self.qddot.shape[0]) / self.fs

    @classmethod
    def from_arrays(cls, t_s: np.ndarray, qddot: np.ndarray, source: str = "response") -> Signals:
        """Check uniform sampling and finite values; return the signals."""
        t_s = np.asarray(t_s, dtype=float)
        q = np.asarray(qddot, dtype=float)
        if t_s.ndim != 1 or t_s.size < 2 or q.ndim != 2 or q.shape[0] != t_s.size:
            raise ResultError(f"{source}: t_s (k,) and qddot (k, n) do not match")
        dt = np.diff(t_s)
        if np.any(np.abs(dt - dt.mean()) > 1e-6 * dt.mean()):
            raise ResultError(f"{source}: t_s is not uniformly sampled")
        if not np.all(np.isfinite(q)):
            raise ResultError(f"{source}: qddot holds NaN or inf")
        return cls(float(t_s[0]), float(1.0 / dt.mean()), q)


def upsample_factor(fs_hz: float, f_max_hz: float, err_db: float) -> int:
    """Integer U so that linear interpolation on the 1/(U fs) grid errs ≤ err_db at f_max.

    Worst case (half-sample position): |cos(π f_max / (U fs))| ≥ 10^(−err_db/20).
    """
    if fs_hz < MIN_FS_RATIO * f_max_hz:
        raise ParameterError(
            f"sampling rate {fs_hz:g} Hz too low for f_max = {f_max_hz:g} Hz "
            f"(need >= {MIN_FS_RATIO * f_max_hz:g} Hz for the band-limited interpolation)"
        )
    return max(1, math.ceil(np.pi * f_max_hz / (fs_hz * math.acos(10 ** (-err_db / 20)))))


def interp_worst_err_db(fs_hz: float, U: int, f_hz: float) -> float:
    """Worst-case amplitude error (dB, ≤ 0) of linear interpolation on the fine grid at f."""
    return float(20 * np.log10(abs(math.cos(np.pi * f_hz / (U * fs_hz)))))


_HALF = 32  # half-length of the interpolation FIR in original samples
PAD = _HALF + 8  # original samples of margin around a segment
_BETA = 10.0  # Kaiser β: stop-band ≈ 100 dB, pass-band ripple ≈ 1e-5 (Oppenheim & Schafer §7.5.3)


@functools.lru_cache(maxsize=16)
def _interp_fir(U: int) -> np.ndarray:
    """Low-pass FIR of the U-fold band-limited interpolation (cut-off at the original Nyquist).

    Kaiser window, β = 10, 2·32·U + 1 taps: transition band 0.4-0.6 f_s (original
    rate), pass-band ripple ≈ 1e-5 (1e-4 dB) below 0.4 f_s. The window method
    (Oppenheim & Schafer, Discrete-Time Signal Processing, 3rd ed., §7.5-7.6): the
    ideal low-pass h_d[m] = (1/U) sinc(m/U) about the centre, times the Kaiser
    window, scaled to unit gain at DC (what scipy.signal.firwin designs;
    tests/test_acoustic.py compares them).
    """
    n = 2 * _HALF * U + 1
    m = np.arange(n) - (n - 1) / 2
    h = np.sinc(m / U) / U * np.kaiser(n, _BETA)
    return h / h.sum()


def fine_filter(U: int) -> tuple[np.ndarray, int]:
    """Return the U-fold interpolation as one FIR on the zero-stuffed signal: (taps, centre).

    Fine sample x (fine index 0 at original sample 0) of :func:`upsample_segment` is
    Σ_j taps[x − jU + centre] q[j]: the taps are U times :func:`_interp_fir` about
    its centre 32 U; for U = 1 the signal itself (one unit tap).
    """
    if U == 1:
        return np.ones(1), 0
    return U * _interp_fir(U), _HALF * U


def _interpolate(seg: np.ndarray, U: int) -> np.ndarray:
    """U-fold band-limited interpolation of ``seg`` (k, n) along axis 0: (U k, n).

    Zero-stuffing and the FIR of :func:`_interp_fir` (gain U), centred, in polyphase
    form: fine sample iU + p = U Σ_r h[p + rU] seg[i + 32 − r] (zeros outside the
    segment), the output of scipy.signal.resample_poly(seg, U, 1, window=h); this
    loop over the 64 taps of each phase does without importing scipy.signal,
    a large share of an acoustic run's start-up (tests/test_acoustic.py compares them).
    """
    h = fine_filter(U)[0]
    k, n = seg.shape
    pad = np.zeros((k + 2 * _HALF, n))
    pad[_HALF : _HALF + k] = seg
    fine = np.empty((U * k, n))
    acc, term = np.empty((k, n)), np.empty((k, n))
    for p in range(U):
        acc[:] = 0.0
        for r, g in enumerate(h[p::U]):  # seg[i + 32 − r] = pad[i + 64 − r]
            start = 2 * _HALF - r
            np.multiply(pad[start : start + k], g, out=term)
            acc += term
        fine[p::U] = acc
    return fine


def segment(q: np.ndarray, a: int, b: int) -> np.ndarray:
    """Rows a ≤ j < b of q (k, n), zeros outside the record (at rest before and after)."""
    seg = np.zeros((b - a, q.shape[1]))
    lo, hi = max(a, 0), min(b, q.shape[0])
    if hi > lo:
        seg[lo - a : hi - a] = q[lo:hi]
    return seg


def upsample_segment(
    sig: Signals, n_start: int, n_stop: int, U: int, cols=None
) -> tuple[np.ndarray, int]:
    """Upsample q̈ on original samples [n_start, n_stop) (zeros outside the record: at rest).

    Returns the fine signal (U (n_stop − n_start), n) whose fine index 0 is
    original sample ``n_start`` (only the modes ``cols`` if given).
    """
    a, b = n_start - PAD, n_stop + PAD
    seg = segment(sig.qddot if cols is None else sig.qddot[:, cols], a, b)
    if U == 1:
        fine = seg
    else:
        fine = _interpolate(seg, U)
    return np.ascontiguousarray(fine[PAD * U : (b - a - PAD) * U]), n_start


def window_samples(sig: Signals, t_start: float, t_end: float) -> tuple[int, int]:
    """Original sample range [n0, n1) with t_start ≤ t < t_end; refuses an empty window."""
    n0 = max(0, math.ceil((t_start - sig.t0) * sig.fs - 1e-9))
    n1 = min(sig.qddot.shape[0], math.ceil((t_end - sig.t0) * sig.fs - 1e-9))
    if n1 - n0 < 1:
        raise ParameterError(
            f"empty time window [{t_start}, {t_end}) s: the record covers "
            f"[{sig.t0:.6g}, {sig.t[-1]:.6g}] s at {sig.fs:g} Hz"
        )
    return n0, n1

