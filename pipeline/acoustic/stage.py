"""Sound radiation of the squealing wheel: Rayleigh integral, SPL spectra and maps.

Physics card
------------
Rayleigh integral (paper eq 11; Kinsler, Frey et al., *Fundamentals of
Acoustics*, 4th ed., §7.4; Pierce, *Acoustics*, §5.2), pressure at a field
point P in front of a plane baffled radiator:

    p(P, t) = (ρ0 / 2π) ∫_A a_n(Q, t − R/c0) / R dA,     R = |P − Q|

with a_n the normal acceleration (m/s²), ρ0 (kg/m³) and c0 (m/s) from
:func:`pipeline.core.materials.air`. SPL by eq 12 from the RMS pressure over a
stated window: L = 20 log10(p_rms / p0), p0 = 20 µPa (DESIGN.md §4).

Which faces radiate. The paper integrates the lateral acceleration ÿ2 over "the
outside wheel surface". The Rayleigh integral assumes a plane radiator in a rigid
baffle, so we use the **field-side faces** (outward normal with n_y > 0: rim
face, chamfers, web and hub faces seen from the field side, the field-side tilt
of the tread) **projected on the plane normal to the axle**: each surface element
dA with outward normal (n_r, n_y) contributes the area |n_y| dA, it moves with
the lateral (direction 2) acceleration u_y q̈, and it stays at its own position
X = (r sin θ, y, r cos θ) (its own baffle plane y = const). Field points must lie
in front of every radiating element: X2 > y_front, the outermost y of the
radiating surface; "distance from the wheel" means X2 − y_front.
Limits: (i) the wheel is not baffled; at low frequency (k r_wheel ≲ 1, i.e.
below about 120 Hz, and for m = 0, 1) the real unbaffled disc radiates as a
dipole and much less than this estimate; (ii) the flange-side faces, the other
wheel and the axle, and the radial tread motion (radial modes) are ignored, as in
the paper; (iii) no scattering or shadowing by the wheel's own relief or by the
rail and ground.

Per-mode formulation. Mode i has lateral shape u_y,i(s) cos(m_i θ) on section
segment s (contract: pipeline/core/contracts.py). Each stored segment (subdivided to
length ≤ h) is revolved into N_θ angular panels j at θ_j = 2πj/N_θ, so that

    p(P, t) = Σ_i Σ_j  W_ij(P) q̈_i(t − τ_j),   W_ij = (ρ0/2π) u_y,i(s_j) cos(m_i θ_j) A_j / R_j,
    τ_j = R_j / c0,   A_j = |n_y| ℓ_s r_s (2π/N_θ)   (projected panel area, m²).

The panel geometry, delays and weights depend only on the field point and the
modal file; a scenario's modal accelerations q̈ (results/squeal/<s>/response.npz)
give p(t) anywhere by this sum of delayed modal signals. The same code path
serves a generic panel set: the baffled piston of the verification is built by
revolving radial segments of a disc with one m = 0 "mode" of unit lateral shape.

Delayed signals. q̈_i is sampled at f_s; it is first upsampled by an integer U
with a polyphase Kaiser FIR (scipy.signal.resample_poly; band-limited
interpolation: Kaiser β = 10, 64 taps per original sample, pass band to 0.4 f_s
with ripple ≈ 1e-5), then evaluated at t − τ_j by linear
interpolation on the fine grid Δ' = 1/(U f_s). Linear interpolation at a
fractional position has the amplitude response (1 − φ) + φ e^{−iωΔ'} relative to
the exact delay, worst at φ = 1/2: |cos(ω Δ'/2)|. U is chosen so that this worst
case stays below ``interp_err_db`` (0.05 dB) at f_max:
U = ⌈π f_max / (f_s arccos 10^(−err/20))⌉ (e.g. f_s = 50 kHz, f_max = 7.08 kHz:
U = 5, fine rate 250 kHz, worst 0.04 dB). f_s below f_max/0.4 is refused.

Two evaluators share that interpolation (and agree to round-off, tested):
* :func:`pressure_at` — direct delay-and-sum over panels for a few output
  times at many points (the Fig 15 maps; numba, parallel over points);
* :func:`pressure_series` — per field point, one FIR kernel per mode on the
  fine grid (the panel weights W_ij split linearly onto the two fine delay bins
  around τ_j), convolved with the upsampled q̈_i by FFT: long records at few
  points (spectra, Fig 14b, Fig 20 RMS maps).

Panel size. Panels are at most h = c0/(f_max · panels_per_wavelength) in both
directions (6 per wavelength at 7.08 kHz: 8 mm): each ring of radius r gets
the least multiple of 24 angular panels N_θ(r) ≥ max(2πr/h, 4 m_max + 4)
(≥ 8 panels per period of cos mθ; 24 | N_θ keeps 15° rotations exact
symmetries of the panel set).
Verification (tests/test_acoustic.py, :func:`verify_piston`): baffled circular
piston, exact on-axis transient and harmonic pressure and far-field
directivity 2 J1(ka sin ϑ)/(ka sin ϑ) (Kinsler et al. §7.4-7.5).

Where and over which windows (params/acoustic.toml; the paper does not say).
* Fig 14b, "X = 1 m": X = (0, y_front + 1 m, r0 = 0.46 m), facing the rim at
  the contact height. Not on the axle line: there every m ≥ 1 mode radiates
  nothing by symmetry (Σ cos mθ = 0), so (2,0) and (3,0), which the paper shows
  at 108 and 113 dB, would vanish; the plane X1 = 0 through the contact point
  holds the antinodes of the stored cos mθ partners. Spectrum over the limit
  cycle 0.6-0.8 s, Δf = 5 Hz, power-normalised Hann window (pipeline.acoustic.bands).
* Fig 15: planes X2 = y_front + 0.1 m and + 2.5 m, X1 ∈ [−0.25, 0.25] m,
  X3 ∈ [0, 0.5] m (from the axle to just past the contact point, so the rim and
  tread, where the paper sees the highest level, are in view); level of the
  RMS pressure over a short window of 0.2 ms centred on t = 0.75 s and
  0.7504 s: shorter than half a period of (3,0) (0.51 ms), so the two maps are
  the paper's "variation through time" of the instantaneous field.
* Fig 20 (``compare``): RMS over the limit cycle 0.7-0.8 s on the same planes.

Inputs: results/modal/modes.npz (contract), results/squeal/<s>/response.npz
(t_s (k,), qddot (k, n)), params/acoustic.toml, params/materials.toml [air].
Outputs: results/acoustic/<s>/spectrum_1m.npz, maps.npz, summary.json;
results/acoustic/summary.json (baseline); figures fig14b_spl_third_octave.png,
fig15_spl_maps.png; ``compare`` writes the Fig 20 reduction maps.
"""

from __future__ import annotations

import argparse
import functools
import math
import os
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from pipeline.core import paths
from pipeline.acoustic import bands
from pipeline.core.errors import ParameterError, ResultError
from pipeline.core.params import Spec, load
from pipeline.core.progress import Progress

PARAMS = paths.PARAMS / "acoustic.toml"

SCHEMA = {
    "point_1m.distance_m": Spec(
        "m", 0.01, 100.0, "lateral distance of the Fig 14b point from the wheel"
    ),
    "point_1m.x1_m": Spec("m", -10.0, 10.0, "X1 of the Fig 14b point"),
    "point_1m.x3_m": Spec("m", -10.0, 10.0, "X3 of the Fig 14b point (down from the axle)"),
    "spectrum.t_start_s": Spec("s", 0.0, 100.0, "start of the spectrum window"),
    "spectrum.t_end_s": Spec("s", 0.0, 100.0, "end of the spectrum window"),
    "spectrum.f_lo_hz": Spec("Hz", 10.0, 20000.0, "nominal midband of the lowest band"),
    "spectrum.f_hi_hz": Spec("Hz", 10.0, 20000.0, "nominal midband of the highest band"),
    "maps.near_distance_m": Spec("m", 0.001, 100.0, "near map plane distance from the wheel"),
    "maps.far_distance_m": Spec("m", 0.001, 100.0, "far map plane distance from the wheel"),
    "maps.t_a_s": Spec("s", 0.0, 100.0, "first map time"),
    "maps.t_b_s": Spec("s", 0.0, 100.0, "second map time"),
    "maps.window_s": Spec("s", 0.0, 1.0, "RMS window of the maps, centred on t"),
    "maps.x1_min_m": Spec("m", -10.0, 10.0, "map plane X1 range"),
    "maps.x1_max_m": Spec("m", -10.0, 10.0, "map plane X1 range"),
    "maps.x3_min_m": Spec("m", -10.0, 10.0, "map plane X3 range"),
    "maps.x3_max_m": Spec("m", -10.0, 10.0, "map plane X3 range"),
    "maps.n_grid": Spec("-", 2, 501, "map points per side", kind=int),
    "compare.t_start_s": Spec("s", 0.0, 100.0, "start of the Fig 20 RMS window"),
    "compare.t_end_s": Spec("s", 0.0, 100.0, "end of the Fig 20 RMS window"),
    "compare.n_grid": Spec("-", 2, 501, "Fig 20 map points per side", kind=int),
    "discretisation.f_max_hz": Spec(
        "Hz", 100.0, 50000.0, "highest frequency resolved by the panels"
    ),
    "discretisation.panels_per_wavelength": Spec("-", 2.0, 100.0, "panels per wavelength at f_max"),
    "discretisation.interp_err_db": Spec(
        "dB", 1e-6, 3.0, "worst-case interpolation error at f_max"
    ),
}

MIN_FS_RATIO = 2.5  # f_s ≥ 2.5 f_max: resample_poly's Kaiser passband reaches ≈ 0.4 f_s


def load_params(path: str | Path = PARAMS) -> dict:
    """Read and validate the acoustic parameters (params/acoustic.toml)."""
    p = load(path, SCHEMA)
    for a, b in (
        ("spectrum.t_start_s", "spectrum.t_end_s"),
        ("compare.t_start_s", "compare.t_end_s"),
        ("maps.x1_min_m", "maps.x1_max_m"),
        ("maps.x3_min_m", "maps.x3_max_m"),
        ("spectrum.f_lo_hz", "spectrum.f_hi_hz"),
    ):
        if p[a] >= p[b]:
            raise ParameterError(f"{path}: {a} = {p[a]} must be below {b} = {p[b]}")
    return p


# ----------------------------------------------------------------------------- radiator


@dataclass(frozen=True)
class Radiator:
    """A revolved panel set radiating by the Rayleigh integral (eq 11).

    Attributes
    ----------
    xyz
        (P, 3) panel centres in the global frame X = (r sin θ, y, r cos θ) (m).
    area
        (P,) projected panel areas |n_y| dA (m²).
    seg
        (P,) index of the section segment each panel belongs to.
    theta
        (P,) panel angle θ (rad), from the contact point toward +X1.
    u_lat
        (n, S) lateral modal amplitude u_y of each mode on each segment (m per
        unit modal coordinate).
    m
        (n,) nodal diameters: the panel weight is u_lat[i, s] cos(m_i θ).
    y_front
        Outermost X2 of the radiating surface (m); field points need X2 > y_front.
    """

    xyz: np.ndarray
    area: np.ndarray
    seg: np.ndarray
    theta: np.ndarray
    u_lat: np.ndarray
    m: np.ndarray
    y_front: float
    n_theta: int
    faces: tuple
    ring_start: np.ndarray  # (R+1,) first panel of each ring (panels are ring-major)
    ring_seg: np.ndarray  # (R,) segment of each ring

    @property
    def n_panels(self) -> int:
        """Number of panels P."""
        return int(self.xyz.shape[0])

    @property
    def n_modes(self) -> int:
        """Number of source channels (modes) n."""
        return int(self.u_lat.shape[0])

    def cos_table(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Return harmonics m_u (M,), ``inv`` (mode i uses row inv[i]), cos(m_u θ_j) (M, P)."""
        mu, inv = np.unique(self.m, return_inverse=True)
        return mu, inv, np.cos(np.outer(mu, self.theta))

    def weights(self) -> np.ndarray:
        """(P, n) panel weights u_y,i(s_j) cos(m_i θ_j) A_j (m³ per unit modal coordinate)."""
        _, inv, cm = self.cos_table()
        return (self.u_lat[:, self.seg] * cm[inv]).T * self.area[:, None]


def revolve(
    r: np.ndarray,
    y: np.ndarray,
    length: np.ndarray,
    normal: np.ndarray,
    u_lat: np.ndarray,
    m: np.ndarray,
    n_theta: int,
    h_max: float,
    faces: tuple = (),
    adaptive: bool = False,
) -> Radiator:
    """Revolve section segments into a panel set (the one code path for wheel and piston).

    Parameters
    ----------
    r, y, length
        (S,) segment midpoints (m) and lengths (m) in the meridional section.
    normal
        (S, 2) outward unit normals (n_r, n_y).
    u_lat
        (n, S) lateral modal amplitudes at the segment midpoints.
    m
        (n,) nodal diameters of the modes.
    n_theta
        Angular panels per revolution (``adaptive``: the least number per ring).
    h_max
        Longest sub-segment (m): a longer segment is split into equal parts
        that carry its midpoint amplitude (piecewise-constant field).
    adaptive
        If true, each ring of radius r gets the least multiple of 24 angular
        panels ≥ max(n_theta, 2πr/h_max), so that every panel arc is ≤ h_max
        (24 | N_θ keeps rotations by 15° exact symmetries of the panel set).
    """
    r, y, length = (np.asarray(a, dtype=float) for a in (r, y, length))
    normal = np.asarray(normal, dtype=float)
    if np.any(length <= 0) or np.any(r < 0):
        raise ParameterError("radiating surface: segment lengths must be > 0 and radii >= 0")
    if n_theta < 4:
        raise ParameterError(f"n_theta = {n_theta}: need at least 4 angular panels")
    nsub = np.maximum(1, np.ceil(length / h_max - 1e-9)).astype(int)
    s_idx = np.repeat(np.arange(r.size), nsub)
    k = np.concatenate([np.arange(n) for n in nsub])
    frac = (k + 0.5) / nsub[s_idx] - 0.5
    tang = np.stack([-normal[:, 1], normal[:, 0]], axis=1)  # unit tangent (t_r, t_y)
    rs = r[s_idx] + tang[s_idx, 0] * length[s_idx] * frac
    ys = y[s_idx] + tang[s_idx, 1] * length[s_idx] * frac
    if np.any(rs < 0):
        raise ParameterError("radiating surface: a segment crosses the axis (r < 0)")
    if adaptive:
        nth = 24 * np.ceil(np.maximum(n_theta, 2 * np.pi * rs / h_max) / 24 - 1e-9).astype(int)
    else:
        nth = np.full(rs.size, int(n_theta))
    start = np.concatenate([[0], np.cumsum(nth)])
    ring = np.repeat(np.arange(rs.size), nth)
    th = 2 * np.pi * (np.arange(start[-1]) - start[ring]) / nth[ring]
    a_ring = np.abs(normal[s_idx, 1]) * (length[s_idx] / nsub[s_idx]) * rs * (2 * np.pi / nth)
    xyz = np.stack([rs[ring] * np.sin(th), ys[ring], rs[ring] * np.cos(th)], axis=1)
    return Radiator(
        xyz=np.ascontiguousarray(xyz),
        area=a_ring[ring],
        seg=s_idx[ring],
        theta=th,
        u_lat=np.ascontiguousarray(np.asarray(u_lat, dtype=float)),
        m=np.asarray(m, dtype=int),
        y_front=float(ys.max()),
        n_theta=int(nth.max()),
        faces=tuple(faces),
        ring_start=start,
        ring_seg=s_idx,
    )


def panel_size_m(c0: float, f_max_hz: float, panels_per_wavelength: float) -> float:
    """Largest panel dimension h = c0 / (f_max · panels per wavelength) (m)."""
    return c0 / (f_max_hz * panels_per_wavelength)


def default_n_theta(r_max: float, h_max: float, m_max: int) -> int:
    """Angular panels: arc length at r_max ≤ h and N_θ ≥ 4 m_max + 4, a multiple of 4."""
    n = max(math.ceil(2 * np.pi * r_max / h_max), 4 * int(m_max) + 4, 8)
    return int(4 * math.ceil(n / 4))


def wheel_radiator(
    modes: dict,
    c0: float,
    f_max_hz: float,
    panels_per_wavelength: float = 6.0,
    n_theta: int | None = None,
    faces: tuple | None = None,
) -> Radiator:
    """Radiator of the field-side faces of the wheel from a modes.npz dictionary.

    Segments with outward normal n_y > 0 radiate (see the module card); ``faces``
    restricts them further to the named physical groups. Angular panels per
    ring: adaptive (arc ≤ h) unless ``n_theta`` fixes one number for all rings.
    """
    ny = np.asarray(modes["surf_normal"])[:, 1]
    names = np.asarray(modes["surf_face"]).astype(str)
    mask = ny > 1e-9
    if faces is not None:
        unknown = set(faces) - set(names)
        if unknown:
            raise ParameterError(
                f"radiating faces: no surface named {sorted(unknown)[0]!r} "
                f"(known: {', '.join(sorted(set(names)))})"
            )
        mask &= np.isin(names, list(faces))
    if not np.any(mask):
        raise ResultError("modes: no field-side surface segment (n_y > 0) to radiate")
    h = panel_size_m(c0, f_max_hz, panels_per_wavelength)
    r = np.asarray(modes["surf_r"])[mask]
    m = np.asarray(modes["m_nd"]).astype(int)
    n_min = n_theta or 4 * int(m.max()) + 4
    return revolve(
        r,
        np.asarray(modes["surf_y"])[mask],
        np.asarray(modes["surf_len"])[mask],
        np.asarray(modes["surf_normal"])[mask],
        np.asarray(modes["surf_u"])[:, mask, 2],
        m,
        n_min,
        h,
        faces=tuple(sorted(set(names[mask]))),
        adaptive=n_theta is None,
    )


def piston_modes(a_m: float, n_r: int) -> dict:
    """Return a baffled circular piston of radius ``a_m`` as a one-mode "modal file".

    The disc y = 0, 0 ≤ r ≤ a, is cut into ``n_r`` radial segments with outward
    normal +y and one m = 0 mode of unit lateral shape, so that the modal
    acceleration is the piston's acceleration (m/s²).
    """
    h = a_m / n_r
    r = (np.arange(n_r) + 0.5) * h
    u = np.zeros((1, n_r, 3))
    u[0, :, 2] = 1.0
    return {
        "surf_r": r,
        "surf_y": np.zeros(n_r),
        "surf_len": np.full(n_r, h),
        "surf_normal": np.tile([0.0, 1.0], (n_r, 1)),
        "surf_face": np.array(["piston"] * n_r),
        "surf_u": u,
        "m_nd": np.array([0]),
        "f_hz": np.array([0.0]),
    }


def piston_radiator(a_m: float, n_r: int, n_theta: int) -> Radiator:
    """Panel set of a baffled piston through the same revolve path as the wheel."""
    pm = piston_modes(a_m, n_r)
    return revolve(
        pm["surf_r"],
        pm["surf_y"],
        pm["surf_len"],
        pm["surf_normal"],
        pm["surf_u"][:, :, 2],
        pm["m_nd"],
        n_theta,
        h_max=a_m / n_r,
        faces=("piston",),
    )


# ----------------------------------------------------------------------------- signals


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
_PAD = _HALF + 8  # original samples of margin around a segment
_BETA = 10.0  # Kaiser β: stop-band ≈ 100 dB, pass-band ripple ≈ 1e-5 (Oppenheim & Schafer §7.5.3)


@functools.lru_cache(maxsize=16)
def _interp_fir(U: int) -> np.ndarray:
    """Low-pass FIR of the U-fold band-limited interpolation (cut-off at the original Nyquist).

    Kaiser window, β = 10, 2·32·U + 1 taps: transition band 0.4-0.6 f_s (original
    rate), pass-band ripple ≈ 1e-5 (1e-4 dB) below 0.4 f_s.
    """
    from scipy.signal import firwin

    return firwin(2 * _HALF * U + 1, 1.0 / U, window=("kaiser", _BETA))


def _fine(sig: Signals, n_start: int, n_stop: int, U: int, cols=None) -> tuple[np.ndarray, int]:
    """Upsample q̈ on original samples [n_start, n_stop) (zeros outside the record: at rest).

    Returns the fine signal (U (n_stop − n_start), n) whose fine index 0 is
    original sample ``n_start`` (only the modes ``cols`` if given).
    """
    from scipy.signal import resample_poly

    a, b = n_start - _PAD, n_stop + _PAD
    q = sig.qddot if cols is None else sig.qddot[:, cols]
    k, n = q.shape
    seg = np.zeros((b - a, n))
    lo, hi = max(a, 0), min(b, k)
    if hi > lo:
        seg[lo - a : hi - a] = q[lo:hi]
    if U == 1:
        fine = seg
    else:
        fine = resample_poly(seg, U, 1, axis=0, window=_interp_fir(U))
    return np.ascontiguousarray(fine[_PAD * U : (b - a - _PAD) * U]), n_start


# ----------------------------------------------------------------------------- numba kernels

try:  # numba is a pinned dependency; the fallback keeps the module importable anywhere
    from numba import njit, prange
except ImportError:  # pragma: no cover

    def njit(*a, **k):  # noqa: D103
        return (lambda f: f) if not (a and callable(a[0])) else a[0]

    prange = range


@njit(parallel=True, cache=True, fastmath=True)
def _delay_sum(points, xyz, wA, sig, x_first, stride, c0, fsf, nt, out, pblock):  # pragma: no cover
    """out[p, t] += Σ_j wA_j / R_pj · sig_j(x_first + t·stride − R_pj/c0 · fsf) (fine-grid units).

    Output times are uniform: the fine-grid position of time t is
    ``x_first + t·stride``; the signal is interpolated linearly between fine
    samples. One parallel region: each thread takes chunks of ``pblock`` points
    and sweeps all panels, so a panel's signal is read from cache by the whole
    chunk (measured 4.7x faster than one parallel region per panel block).
    """
    npts = points.shape[0]
    P = xyz.shape[0]
    nchunks = (npts + pblock - 1) // pblock
    for ic in prange(nchunks):
        i0 = ic * pblock
        i1 = min(i0 + pblock, npts)
        for j in range(P):
            xj, yj, zj, wj = xyz[j, 0], xyz[j, 1], xyz[j, 2], wA[j]
            for ip in range(i0, i1):
                dx = points[ip, 0] - xj
                dy = points[ip, 1] - yj
                dz = points[ip, 2] - zj
                R = math.sqrt(dx * dx + dy * dy + dz * dz)
                w = wj / R
                base = x_first - R * (fsf / c0)
                for it in range(nt):
                    xf = base + it * stride
                    b = int(xf)  # xf > 0: truncation is the floor
                    f = xf - b
                    out[ip, it] += w * ((1.0 - f) * sig[j, b] + f * sig[j, b + 1])


@njit(parallel=True, cache=True)
def _panel_signals(a, seg, theta, mu, out):  # pragma: no cover - numba
    """out[j, k] = Σ_m cos(mu_m θ_j) a[seg_j, m, k]: panel lateral accelerations (m/s²).

    In numba rather than BLAS: small GEMMs in OpenBLAS threads next to numba's
    thread pool were measured 100x slower on this shared machine.
    """
    P = seg.shape[0]
    M = mu.shape[0]
    nf = a.shape[2]
    for j in prange(P):
        s = seg[j]
        for k in range(nf):
            out[j, k] = 0.0
        for m in range(M):
            c = math.cos(mu[m] * theta[j])
            for k in range(nf):
                out[j, k] += c * a[s, m, k]


@njit(cache=True)
def _kernels(point, xyz, area, seg, cosm, inv, u_lat, c0, tau0, fsf, L):  # pragma: no cover - numba
    """Per-mode FIR kernels g[i, k] on the fine delay grid (delays relative to tau0)."""
    n = u_lat.shape[0]
    P = xyz.shape[0]
    g = np.zeros((n, L))
    for j in range(P):
        dx = point[0] - xyz[j, 0]
        dy = point[1] - xyz[j, 1]
        dz = point[2] - xyz[j, 2]
        R = math.sqrt(dx * dx + dy * dy + dz * dz)
        xf = (R / c0 - tau0) * fsf
        b = int(math.floor(xf))
        f = xf - b
        w = area[j] / R
        s = seg[j]
        for i in range(n):
            c = w * u_lat[i, s] * cosm[inv[i], j]
            g[i, b] += (1.0 - f) * c
            g[i, b + 1] += f * c
    return g


# ----------------------------------------------------------------------------- evaluators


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
    qf, n0 = _fine(sig, n_start, n_stop, U)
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
        _panel_signals(a, rad.seg[j0:j1], rad.theta[j0:j1], mu.astype(float), panel)
        _delay_sum(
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

    For each point the per-mode FIR kernels g_i[k] (panel weights split onto the
    fine delay grid, delays measured from a whole-sample delay D common to all
    points) are built once and applied to every response by FFT convolution with
    its upsampled q̈_i. Returns (len(sigs), N, n1 − n0) pressures (Pa), or
    ``reduce(p)`` per record (e.g. the mean square) with shape (len(sigs), N).
    """
    from scipy.fft import irfft, next_fast_len, rfft

    pts = check_points(rad, points)
    if n1 <= n0:
        raise ParameterError(f"pressure_series: empty time window (samples {n0}..{n1})")
    fs = sigs[0].fs
    tau_lo, tau_hi = _delay_bounds(rad, pts, c0)
    D = math.floor(tau_lo * fs)  # whole original samples of delay
    tau0 = D / fs
    fsf = fs * U
    L = math.floor((tau_hi - tau0) * fsf) + 2
    Lo = math.ceil(L / U) + 1
    s0 = n0 - D - Lo
    N = next_fast_len((n1 - D - s0) * U + L)
    # modes whose q̈ is identically zero over the segment (not retained by the
    # squeal model, or silent) contribute nothing: they are skipped (exact)
    lo, hi = max(s0 - _PAD, 0), max(min(n1 - D + _PAD, sigs[0].qddot.shape[0]), 0)
    active = np.zeros(rad.n_modes, bool)
    for sig in sigs:
        active |= np.any(sig.qddot[lo:hi] != 0.0, axis=0)
    if not np.any(active):
        active[0] = True
    act = np.nonzero(active)[0]
    Q = [rfft(_fine(sig, s0, n1 - D, U, act)[0], N, axis=0) for sig in sigs]
    mu, inv, cm = rad.cos_table()
    inv = np.ascontiguousarray(inv[act])
    u_act = np.ascontiguousarray(rad.u_lat[act])
    F = (np.arange(n0, n1) - D - s0) * U
    scale = rho0 / (2 * np.pi)
    shape = (len(sigs), pts.shape[0]) if reduce else (len(sigs), pts.shape[0], n1 - n0)
    out = np.zeros(shape)
    for ip, pt in enumerate(pts):
        g = _kernels(pt, rad.xyz, rad.area, rad.seg, cm, inv, u_act, c0, tau0, fsf, L)
        G = rfft(g, N, axis=1)
        for k, Qk in enumerate(Q):
            p = irfft(np.einsum("ki,ik->k", Qk, G), N)[F] * scale
            out[k, ip] = reduce(p) if reduce else p
    return out


#: the windows of params/acoustic.toml, each (start, end) key pair or one time key
WINDOWS = (("spectrum.t_start_s", "spectrum.t_end_s"), ("maps.t_a_s", None),
           ("maps.t_b_s", None), ("compare.t_start_s", "compare.t_end_s"))


def check_windows(p: dict, sig: Signals, source: str, keys=WINDOWS) -> None:
    """Every time window of ``p`` lies inside the response's record (one-line error).

    A window that starts before the record or ends after it would silently be cut
    (or be empty) while the summary and the figure titles still name it.
    """
    t_first, t_last = float(sig.t0), float(sig.t[-1]) + 0.5 / sig.fs
    for k0, k1 in keys:
        for k in (k0, k1):
            if k is not None and not t_first <= p[k] <= t_last:
                raise ParameterError(
                    f"{source}: {k} = {p[k]} s is outside the response record "
                    f"[{t_first:.6g}, {sig.t[-1]:.6g}] s"
                )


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


# ----------------------------------------------------------------------------- verification


def piston_exact_transient(v, z: np.ndarray, a: float, t: np.ndarray, rho0: float, c0: float):
    """Exact on-axis p(z, t) = ρ0 c0 [v(t − z/c0) − v(t − √(z² + a²)/c0)] (Kinsler §7.4)."""
    return rho0 * c0 * (v(t - z / c0) - v(t - np.sqrt(z**2 + a**2) / c0))


def piston_exact_amplitude(U0: float, k: float, z: np.ndarray, a: float, rho0: float, c0: float):
    """Exact on-axis harmonic amplitude 2 ρ0 c0 U |sin(k(√(z²+a²) − z)/2)| (Kinsler eq 7.4.5)."""
    return 2 * rho0 * c0 * U0 * np.abs(np.sin(0.5 * k * (np.sqrt(z**2 + a**2) - z)))


def piston_directivity(ka_sin: np.ndarray) -> np.ndarray:
    """Far-field directivity |2 J1(x)/x| of the baffled piston (Kinsler eq 7.5.11)."""
    from scipy.special import j1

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


# ----------------------------------------------------------------------------- the stage


#: the squeal inputs a response was computed with, carried into what is computed from it
UPSTREAM_KEYS = ("operating_point",)


def _modes_and_signals(modes_path, response_path) -> tuple[dict, Signals, dict]:
    """Modes, the response's signals, and the squeal inputs it carries (``UPSTREAM_KEYS``)."""
    from pipeline.core.contracts import check_modes
    from pipeline.core.io import read_npz

    modes, _ = read_npz(modes_path)
    check_modes(modes, str(modes_path))
    resp, rprov = read_npz(response_path)
    upstream = {k: v for k, v in rprov.get("params", {}).items() if k in UPSTREAM_KEYS}
    for key in ("t_s", "qddot"):
        if key not in resp:
            raise ResultError(f"{response_path}: missing array {key!r}")
    sig = Signals.from_arrays(resp["t_s"], resp["qddot"], str(response_path))
    if sig.qddot.shape[1] != modes["f_hz"].size:
        raise ResultError(
            f"{response_path}: qddot has {sig.qddot.shape[1]} modes, "
            f"{modes_path} has {modes['f_hz'].size}"
        )
    return modes, sig, upstream


def mode_frequency(modes: dict, m: int, n: int) -> float | None:
    """Frequency (Hz) of the axial mode (m, n), or None if the file has none."""
    sel = (
        (np.asarray(modes["m_nd"]) == m)
        & (np.asarray(modes["n_nc"]) == n)
        & (np.asarray(modes["family"]).astype(str) == "axial")
    )
    return float(np.asarray(modes["f_hz"])[sel][0]) if np.any(sel) else None


def map_axes(p: dict, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Return the X1 and X3 axes (n,) of the map planes (params/acoustic.toml [maps])."""
    x1 = np.linspace(p["maps.x1_min_m"], p["maps.x1_max_m"], n)
    x3 = np.linspace(p["maps.x3_min_m"], p["maps.x3_max_m"], n)
    return x1, x3


def wheel_setup(p: dict, modes: dict, fs_hz: float, c0: float) -> tuple[int, Radiator]:
    """Upsampling factor for the delays and the wheel's panel radiator for ``p``."""
    f_max = p["discretisation.f_max_hz"]
    U = upsample_factor(fs_hz, f_max, p["discretisation.interp_err_db"])
    rad = wheel_radiator(modes, c0, f_max, p["discretisation.panels_per_wavelength"])
    return U, rad


def plane_points(
    rad: Radiator, distance: float, p: dict, n: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Grid X1 (n,), X3 (n,) and points (n·n, 3) of a map plane at X2 = y_front + distance."""
    x1, x3 = map_axes(p, n)
    X1, X3 = np.meshgrid(x1, x3, indexing="ij")
    pts = np.stack([X1.ravel(), np.full(X1.size, rad.y_front + distance), X3.ravel()], axis=1)
    return x1, x3, pts


def _mirror_half(x1: np.ndarray) -> np.ndarray | None:
    """Return the columns with X1 ≥ 0 if x1 is symmetric about 0 (the field is even in X1)."""
    if np.allclose(x1, -x1[::-1], atol=1e-12):
        return np.nonzero(x1 >= -1e-12)[0]
    return None


def level_map(
    rad: Radiator,
    rho0: float,
    c0: float,
    p_ref: float,
    sig: Signals,
    x1: np.ndarray,
    x3: np.ndarray,
    x2: float,
    t_c: float,
    window_s: float,
    U: int,
) -> np.ndarray:
    """SPL map (dB), shape (len(x1), len(x3)), of the RMS pressure over [t_c ± window/2].

    The stored partners are even in θ (u_y ∝ cos mθ), so p(X1) = p(−X1): on a
    grid symmetric about X1 = 0 only X1 ≥ 0 is computed and mirrored.
    """
    n0, n1 = window_samples(sig, t_c - window_s / 2, t_c + window_s / 2)
    times = sig.t[n0:n1]
    half = _mirror_half(x1)
    cols = half if half is not None else np.arange(x1.size)
    X1, X3 = np.meshgrid(x1[cols], x3, indexing="ij")
    pts = np.stack([X1.ravel(), np.full(X1.size, x2), X3.ravel()], axis=1)
    pr = pressure_at(rad, rho0, c0, sig, pts, times, U)
    L = 10 * np.log10(np.maximum(np.mean(pr**2, axis=1), 1e-30) / p_ref**2).reshape(
        cols.size, x3.size
    )
    if half is None:
        return L
    full = np.empty((x1.size, x3.size))
    full[cols] = L
    full[x1.size - 1 - cols] = L
    return full


def level_maps(rad: Radiator, air_, sig: Signals, x1, x3, p: dict, U: int) -> np.ndarray:
    """Return the Fig 15 maps (dB), shape (2, 2, len(x1), len(x3)), of :func:`level_map`.

    ``air_`` is a :class:`pipeline.core.materials.Air` (ρ0 kg/m³, c0 m/s, p_ref Pa); x1, x3
    the grid (m). Index [i, j]: time [t_a, t_b][i], plane [near, far][j] distance from
    the front (params [maps]).
    """
    rho0, c0, p_ref = air_.rho, air_.c, air_.p_ref
    return np.array(
        [
            [
                level_map(
                    rad, rho0, c0, p_ref, sig, x1, x3, rad.y_front + d, t, p["maps.window_s"], U
                )
                for d in (p["maps.near_distance_m"], p["maps.far_distance_m"])
            ]
            for t in (p["maps.t_a_s"], p["maps.t_b_s"])
        ]
    )


def rms_map(
    rad: Radiator,
    rho0: float,
    c0: float,
    sigs: list[Signals],
    pts: np.ndarray,
    t_start: float,
    t_end: float,
    U: int,
) -> np.ndarray:
    """Mean-square pressure (Pa²), shape (len(sigs), N), over [t_start, t_end) for each response."""
    fs = {round(s.fs, 6) for s in sigs}
    if len(fs) != 1 or len({s.t0 for s in sigs}) != 1:
        raise ResultError("rms_map: the responses are not sampled alike (t0, fs)")
    n0, n1 = window_samples(sigs[0], t_start, t_end)
    for s in sigs[1:]:
        if window_samples(s, t_start, t_end) != (n0, n1):
            raise ResultError("rms_map: the responses do not cover the same window")
    return pressure_series_many(
        rad, rho0, c0, sigs, pts, n0, n1, U, reduce=lambda p: float(np.mean(p**2))
    )


def point_1m(rad: Radiator, p: dict) -> np.ndarray:
    """Return the Fig 14b point: X2 = y_front + distance, (X1, X3) from params [point_1m]."""
    return np.array(
        [p["point_1m.x1_m"], rad.y_front + p["point_1m.distance_m"], p["point_1m.x3_m"]]
    )


def spectrum_at(
    rad: Radiator,
    rho0: float,
    c0: float,
    p_ref: float,
    sig: Signals,
    pt: np.ndarray,
    p: dict,
    U: int,
) -> dict:
    """Pressure record over the spectrum window at ``pt`` and its third-octave levels (Z and A)."""
    n0, n1 = window_samples(sig, p["spectrum.t_start_s"], p["spectrum.t_end_s"])
    pr = pressure_series(rad, rho0, c0, sig, pt, n0, n1, U)
    z = bands.band_levels(pr, sig.fs, p["spectrum.f_lo_hz"], p["spectrum.f_hi_hz"], p_ref)
    a = bands.band_levels(pr, sig.fs, p["spectrum.f_lo_hz"], p["spectrum.f_hi_hz"], p_ref, "A")
    return {
        "t_s": sig.t[n0:n1],
        "p_Pa": pr,
        "band_fc_hz": z["fc_hz"],
        "band_fm_hz": z["fm_hz"],
        "band_f1_hz": z["f1_hz"],
        "band_f2_hz": z["f2_hz"],
        "L_db": z["L_db"],
        "LA_db": a["L_db"],
        "spl_db": bands.spl_db(pr, p_ref),
        "point_m": pt,
    }


def _band_key(fc: float) -> str:
    return f"{fc:g}".replace(".", "p")


def _label(modes: dict, i: int) -> str:
    return f"({int(modes['m_nd'][i])},{int(modes['n_nc'][i])})"


def fig14b(spec: dict, modes: dict, path: Path, title: str = "") -> None:
    """Fig 14b: SPL in third-octave bands at the 1 m point, with the axial (m,0) modes marked."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fc = spec["band_fc_hz"]
    fig, ax = plt.subplots(figsize=(7.0, 4.2), constrained_layout=True)
    xs = np.arange(fc.size)
    finite = np.isfinite(spec["L_db"])
    top = float(np.max(spec["L_db"][finite])) if np.any(finite) else 100.0
    floor = max(0.0, top - 80)

    def shown(L):  # bands without energy (−inf dB) drawn at the axis floor
        return np.where(np.isfinite(L), L, floor)

    ax.bar(xs - 0.2, shown(spec["L_db"]), width=0.4, color="0.3", label="Z (unweighted)")
    ax.bar(
        xs + 0.2,
        shown(spec["LA_db"]),
        width=0.4,
        color="tab:orange",
        label="A-weighted (IEC 61672-1)",
    )
    ax.set_xticks(xs)
    ax.set_xticklabels([f"{f:g}" for f in fc], rotation=90, fontsize=7)
    ax.set_xlabel("third-octave band, nominal midband frequency (Hz)")
    ax.set_ylabel("SPL (dB re 20 µPa)")
    ax.set_ylim(floor, top + 18)
    fam = np.asarray(modes["family"]).astype(str)
    labels: dict[int, list[str]] = {}
    band_of = bands.band_index(spec["band_fm_hz"])
    seen: set[str] = set()
    for i in np.nonzero((fam == "axial") & (np.asarray(modes["n_nc"]) == 0))[0]:
        if int(modes["m_nd"][i]) > 6 or _label(modes, i) in seen:
            continue  # the (m, 0) modes m <= 6, each once (the lowest of its label)
        seen.add(_label(modes, i))
        hit = np.nonzero(band_of == bands.band_index(float(modes["f_hz"][i])))[0]
        if hit.size:
            labels.setdefault(int(hit[0]), []).append(_label(modes, i))
    for k, labs in labels.items():
        ax.annotate(
            " ".join(labs),
            (k, top + 1.5),
            ha="center",
            va="bottom",
            fontsize=7,
            color="tab:blue",
            rotation=90,
        )
    pt = spec["point_m"]
    la = spec["LA_db"][np.isfinite(spec["LA_db"])]
    overall_a = f", {bands.sum_levels_db(la):.1f} dB(A)" if la.size else ""
    ax.set_title(
        title
        or f"Fig 14b: SPL in third-octave bands at X = ({pt[0]:.2f}, {pt[1]:.2f}, {pt[2]:.2f}) m, "
        f"{spec['t_s'][0]:.2f}-{spec['t_s'][-1]:.2f} s\noverall {spec['spl_db']:.1f} dB "
        f"unweighted{overall_a}",
        fontsize=9,
    )
    ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.24), ncol=2, frameon=False)
    ax.grid(axis="y", alpha=0.3)
    _save_png(fig, path)


def fig15(maps: dict, path: Path, r_rim: float | None = None) -> None:
    """Fig 15: SPL maps, rows = times, columns = near / far plane."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    L = maps["L_db"]  # (time, plane, x1, x3)
    fig, axes = plt.subplots(2, 2, figsize=(8.0, 7.0), constrained_layout=True)
    tags = "abcd"
    # one colour scale for all four maps, so that near and far field compare at a glance
    vmax = float(np.max(L[np.isfinite(L)]))
    vmin = max(float(np.min(L[np.isfinite(L)])), vmax - 50)
    for it in range(2):
        for ip in range(2):
            ax = axes[it, ip]
            Lm = L[it, ip]
            im = ax.pcolormesh(
                maps["x1_m"],
                maps["x3_m"],
                Lm.T,
                shading="auto",
                cmap="inferno",
                vmin=vmin,
                vmax=vmax,
            )
            if r_rim:
                th = np.linspace(-0.6, 0.6, 200)
                ax.plot(
                    r_rim * np.sin(th),
                    r_rim * np.cos(th),
                    "w--",
                    lw=0.8,
                    label=f"wheel outline r = {r_rim:.2f} m",
                )
                ax.legend(loc="upper right", fontsize=6, framealpha=0.5)
            ax.set_aspect("equal")
            ax.invert_yaxis()
            ax.set_xlabel("X1 (m), rolling direction")
            ax.set_ylabel("X3 (m), down from the axle")
            ax.set_title(
                f"({tags[2 * it + ip]}) X = {maps['distance_m'][ip]:g} m, "
                f"t = {maps['t_s'][it]:.4f} s",
                fontsize=9,
            )
    fig.colorbar(im, ax=axes, label="SPL (dB re 20 µPa), one scale for all four maps",
                 shrink=0.85)
    fig.suptitle(
        f"Fig 15: SPL over 0.5 m x 0.5 m planes, RMS over {1e3 * float(maps['window_s']):.2f} ms "
        "centred on t",
        fontsize=10,
    )
    _save_png(fig, path)


def _save_png(fig, path: Path, dpi: int = 200) -> None:
    """Write a figure atomically (pipeline.core.io.atomic_path) and close it."""
    import matplotlib.pyplot as plt

    from pipeline.core.io import atomic_path

    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=dpi, format="png")
    plt.close(fig)


def main(
    modes_path: str | Path,
    response_path: str | Path,
    output_dir: str | Path,
    params_path: str | Path = PARAMS,
    figures_dir: str | Path | None = None,
    summary_path: str | Path | None = None,
    materials: str | Path | None = None,
    fig_suffix: str = "",
) -> dict:
    """Run the acoustic stage for one scenario; return its summary.

    Writes ``output_dir``/spectrum_1m.npz, maps.npz and summary.json; the Fig 14b
    and Fig 15 figures when ``figures_dir`` is given; and ``summary_path``
    (results/acoustic/summary.json, baseline) with the piston verification errors.
    """
    from pipeline.core.io import provenance, write_json, write_npz
    from pipeline.core.materials import MATERIALS, air

    p = load_params(params_path)
    air_ = air(materials or MATERIALS)
    rho0, c0, p_ref = air_.rho, air_.c, air_.p_ref
    modes, sig, upstream = _modes_and_signals(modes_path, response_path)
    check_windows(p, sig, str(params_path), WINDOWS[:3])
    f_max = p["discretisation.f_max_hz"]
    U, rad = wheel_setup(p, modes, sig.fs, c0)
    output_dir = Path(output_dir)
    prov = provenance([modes_path, response_path, params_path, materials or MATERIALS],
                      {**p, **upstream})

    t0 = time.perf_counter()
    with Progress("acoustic spectrum at the 1 m point"):
        spec = spectrum_at(rad, rho0, c0, p_ref, sig, point_1m(rad, p), p, U)
    wall_spec = time.perf_counter() - t0
    t0 = time.perf_counter()
    n = p["maps.n_grid"]
    x1, x3 = map_axes(p, n)
    dists = (p["maps.near_distance_m"], p["maps.far_distance_m"])
    ts = (p["maps.t_a_s"], p["maps.t_b_s"])
    with Progress("acoustic maps (2 planes x 2 times)"):
        L = level_maps(rad, air_, sig, x1, x3, p, U)
    wall_map = time.perf_counter() - t0
    maps = {
        "x1_m": x1,
        "x3_m": x3,
        "x2_m": rad.y_front + np.array(dists),
        "distance_m": np.array(dists),
        "t_s": np.array(ts),
        "window_s": p["maps.window_s"],
        "L_db": L,
    }
    write_npz(output_dir / "spectrum_1m.npz", spec, prov)
    write_npz(output_dir / "maps.npz", maps, prov)

    # quantities of the run
    e_tot = np.sum(sig.qddot**2)
    spec_q = np.abs(np.fft.rfft(sig.qddot, axis=0)) ** 2
    fq = np.fft.rfftfreq(sig.qddot.shape[0], 1 / sig.fs)
    frac_hi = float(np.sum(spec_q[fq > f_max]) / max(np.sum(spec_q), 1e-300)) if e_tot > 0 else 0.0
    k = int(np.nanargmax(np.where(np.isfinite(spec["L_db"]), spec["L_db"], -np.inf)))
    summ = {
        "spl_max_db_1m": float(spec["L_db"][k]),
        "spl_max_band_hz_1m": float(spec["band_fc_hz"][k]),
        "spl_overall_db_1m": float(spec["spl_db"]),
        "spl_overall_dba_1m": bands.sum_levels_db(spec["LA_db"][np.isfinite(spec["LA_db"])]),
        "point_1m_X1_m": float(spec["point_m"][0]),
        "point_1m_X2_m": float(spec["point_m"][1]),
        "point_1m_X3_m": float(spec["point_m"][2]),
        "y_front_m": rad.y_front,
        "spectrum_t_start_s": p["spectrum.t_start_s"],
        "spectrum_t_end_s": p["spectrum.t_end_s"],
        "n_panels": rad.n_panels,
        "n_theta": rad.n_theta,
        "fs_hz": sig.fs,
        "upsample": U,
        "panel_size_m": panel_size_m(c0, f_max, p["discretisation.panels_per_wavelength"]),
        "interp_worst_err_db_at_fmax": interp_worst_err_db(sig.fs, U, f_max),
        "interp_worst_err_db_at_6khz": interp_worst_err_db(sig.fs, U, 6000.0),
        "qddot_energy_frac_above_fmax": frac_hi,
        "radiating_faces": " ".join(rad.faces),
        "map_window_s": p["maps.window_s"],
        "spectrum_wall_s": wall_spec,
        "map_wall_s": wall_map,
    }
    for ip, d in enumerate(dists):
        for it in range(len(ts)):
            summ[f"map_max_db_x{_band_key(d)}m_t{it}"] = float(np.max(L[it, ip]))
    for m_ in (2, 3):
        f = mode_frequency(modes, m_, 0)
        if f is None:
            continue
        x = int(bands.band_index(f))
        fc = float(bands.nominal_hz(x)[0])
        hit = np.nonzero(bands.band_index(spec["band_fm_hz"]) == x)[0]
        summ[f"band_hz_{m_}_0"] = fc
        if hit.size:
            summ[f"spl_db_1m_band_{_band_key(fc)}"] = float(spec["L_db"][hit[0]])
    write_json(output_dir / "summary.json", summ, prov)
    if figures_dir is not None:
        figures_dir = Path(figures_dir)
        fig14b(spec, modes, figures_dir / f"fig14b_spl_third_octave{fig_suffix}.png")
        fig15(maps, figures_dir / f"fig15_spl_maps{fig_suffix}.png",
              r_rim=float(np.max(modes["surf_r"])))
    if summary_path is not None:
        from pipeline.core.io import write_summary

        summ.update(
            verify_piston(
                rho0,
                c0,
                f_max,
                p["discretisation.panels_per_wavelength"],
                p["discretisation.interp_err_db"],
            )
        )
        sp = Path(summary_path)
        write_summary(sp.parent.name, summ, prov, results=sp.parent.parent)
    return summ


def compare(
    modes_path,
    base_path,
    other_path,
    output: str | Path,
    figure: str | Path | None = None,
    params_path: str | Path = PARAMS,
    label: str = "",
    materials: str | Path | None = None,
) -> dict:
    """Fig 20: SPL reduction maps (without shunts minus with) in the near and far planes.

    The level at each point is the RMS pressure over the [compare] window of
    params/acoustic.toml (the limit cycle), eq 12. Writes ``output`` (.npz) and,
    if given, the figure; returns the largest reductions.
    """
    from pipeline.core.io import provenance, write_npz
    from pipeline.core.materials import MATERIALS, air

    p = load_params(params_path)
    air_ = air(materials or MATERIALS)
    modes, s_base, _ = _modes_and_signals(modes_path, base_path)
    _, s_other, upstream = _modes_and_signals(modes_path, other_path)
    for sig in (s_base, s_other):
        check_windows(p, sig, str(params_path), WINDOWS[3:])
    if abs(s_base.fs - s_other.fs) > 1e-6 * s_base.fs:
        raise ResultError(f"{base_path} and {other_path} have different sampling rates")
    U, rad = wheel_setup(p, modes, s_base.fs, air_.c)
    n = p["compare.n_grid"]
    x1, x3 = map_axes(p, n)
    half = _mirror_half(x1)
    cols = half if half is not None else np.arange(n)
    dists = (p["maps.near_distance_m"], p["maps.far_distance_m"])
    dL = np.zeros((2, n, n))
    Lb = np.zeros((2, n, n))
    for ip, d in enumerate(dists):
        X1, X3 = np.meshgrid(x1[cols], x3, indexing="ij")
        pts = np.stack([X1.ravel(), np.full(X1.size, rad.y_front + d), X3.ravel()], axis=1)
        ms = rms_map(
            rad,
            air_.rho,
            air_.c,
            [s_base, s_other],
            pts,
            p["compare.t_start_s"],
            p["compare.t_end_s"],
            U,
        )
        Lk = 10 * np.log10(np.maximum(ms, 1e-30) / air_.p_ref**2).reshape(2, cols.size, n)
        for arr, val in ((Lb[ip], Lk[0]), (dL[ip], Lk[0] - Lk[1])):
            arr[cols] = val
            if half is not None:
                arr[n - 1 - cols] = val
    prov = provenance([modes_path, base_path, other_path, params_path],
                      {**p, **upstream})
    write_npz(
        output,
        {
            "x1_m": x1,
            "x3_m": x3,
            "distance_m": np.array(dists),
            "L_base_db": Lb,
            "reduction_db": dL,
        },
        prov,
    )
    if figure is not None:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, axes = plt.subplots(1, 2, figsize=(8.5, 3.9), constrained_layout=True)
        lim = float(np.max(np.abs(dL[np.isfinite(dL)]))) if np.isfinite(dL).any() else 1.0
        for ip, ax in enumerate(axes):  # one diverging scale for both planes, 0 dB in white
            im = ax.pcolormesh(x1, x3, dL[ip].T, shading="auto", cmap="RdBu_r", vmin=-lim,
                               vmax=lim)
            ax.set_aspect("equal")
            ax.invert_yaxis()
            ax.set_xlabel("X1 (m), rolling direction")
            ax.set_ylabel("X3 (m), down from the axle")
            ax.set_title(f"{'near' if ip == 0 else 'far'} field, X = {dists[ip]:g} m", fontsize=9)
        fig.colorbar(im, ax=axes, label="SPL reduction (dB); < 0: louder with the shunts",
                     shrink=0.85)
        fig.suptitle(
            f"Fig 20: SPL reduction {label}: RMS over {p['compare.t_start_s']:g}-"
            f"{p['compare.t_end_s']:g} s",
            fontsize=10,
        )
        _save_png(fig, Path(figure))
    return {
        "reduction_max_db_near": float(dL[0].max()),
        "reduction_max_db_far": float(dL[1].max()),
        "reduction_min_db_near": float(dL[0].min()),
        "reduction_min_db_far": float(dL[1].min()),
    }


def bench(modes_path, response_path, output, params_path: str | Path = PARAMS) -> dict:
    """Time the 51 × 51 maps (both planes, both times) and the 1 m spectrum; write ``output``."""
    import psutil

    from pipeline.core.io import provenance, write_json
    from pipeline.core.materials import air

    p = load_params(params_path)
    air_ = air()
    modes, sig, _ = _modes_and_signals(modes_path, response_path)
    U, rad = wheel_setup(p, modes, sig.fs, air_.c)
    n = p["maps.n_grid"]
    x1, x3 = map_axes(p, n)
    # warm-up: numba compilation (cached on disk) is not part of the measurement
    level_maps(rad, air_, sig, x1[:3], x3[:2], p, U)
    spectrum_at(rad, air_.rho, air_.c, air_.p_ref, sig, point_1m(rad, p), p, U)
    t0 = time.perf_counter()
    level_maps(rad, air_, sig, x1, x3, p, U)
    wall_map = time.perf_counter() - t0
    t0 = time.perf_counter()
    spectrum_at(rad, air_.rho, air_.c, air_.p_ref, sig, point_1m(rad, p), p, U)
    wall_spec = time.perf_counter() - t0
    res = {
        "load_avg_1min_at_end": os.getloadavg()[0],
        "map_wall_s": wall_map,
        "spectrum_wall_s": wall_spec,
        "map_points": 4 * n * n,
        "n_panels": rad.n_panels,
        "n_modes": rad.n_modes,
        "fs_hz": sig.fs,
        "upsample": U,
        "peak_rss_gb": psutil.Process().memory_info().rss / 1e9,
        "threads": int(__import__("numba").get_num_threads()),
    }
    write_json(output, res, provenance([modes_path, response_path, params_path], p))
    return res


def cli(argv: list[str] | None = None) -> None:
    """Command line: ``run`` (the stage), ``compare`` (Fig 20), ``bench``, ``verify``."""
    ap = argparse.ArgumentParser(
        prog="python -m pipeline.acoustic.stage", description=__doc__.splitlines()[0]
    )
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run", help="spectrum at 1 m, maps, figures, summary for one scenario")
    r.add_argument("--modes", required=True)
    r.add_argument("--response", required=True)
    r.add_argument("--out", required=True, help="output folder results/acoustic/<scenario>")
    r.add_argument("--params", default=str(PARAMS))
    r.add_argument("--figures", default=None, help="folder for fig14b/fig15 (baseline)")
    r.add_argument("--summary", default=None, help="results/acoustic/summary.json (baseline)")
    r.add_argument("--fig-suffix", default="", help="appended to the figure names")
    c = sub.add_parser("compare", help="Fig 20: SPL reduction maps of two responses")
    c.add_argument("--modes", required=True)
    c.add_argument("--base", required=True, help="response.npz without shunts")
    c.add_argument("--other", required=True, help="response.npz with shunts")
    c.add_argument("--out", required=True, help="output .npz")
    c.add_argument("--figure", default=None)
    c.add_argument("--label", default="")
    c.add_argument("--params", default=str(PARAMS))
    b = sub.add_parser("bench", help="time the maps and the spectrum")
    b.add_argument("--modes", required=True)
    b.add_argument("--response", required=True)
    b.add_argument("--out", required=True)
    b.add_argument("--params", default=str(PARAMS))
    v = sub.add_parser("convergence", help="piston error against panel size (observed order)")
    v.add_argument("--out", required=True)
    a = ap.parse_args(argv)
    if a.cmd == "run":
        s = main(a.modes, a.response, a.out, a.params, a.figures, a.summary,
                 fig_suffix=a.fig_suffix)
        print(f"SPL max at 1 m: {s['spl_max_db_1m']:.1f} dB, {s['spl_max_band_hz_1m']:g} Hz band")
    elif a.cmd == "compare":
        print(compare(a.modes, a.base, a.other, a.out, a.figure, a.params, a.label))
    elif a.cmd == "bench":
        print(bench(a.modes, a.response, a.out, a.params))
    elif a.cmd == "convergence":
        print(convergence(a.out))


def convergence(output: str | Path) -> dict:
    """On-axis harmonic piston error against radial panel size h = a/n_r (observed order).

    a = 0.2 m, f = 2 kHz (ka = 7.3), z = 0.3 m; the interpolation error is made
    negligible (1e-4 dB) so that only the surface discretisation is measured.
    """
    from pipeline.core.io import provenance, write_json
    from pipeline.core.materials import air

    air_ = air()
    a, f, z, fs = 0.2, 2000.0, np.array([0.3]), 50000.0
    U = upsample_factor(fs, f, 1e-4)
    hs, errs = [], []
    for n_r in (4, 8, 16, 32):
        rad = piston_radiator(a, n_r, 16)
        num, ex = piston_harmonic_on_axis(rad, a, f, z, air_.rho, air_.c, fs, U)
        hs.append(a / n_r)
        errs.append(float(abs(num[0] / ex[0] - 1)))
    orders = [
        math.log(errs[i] / errs[i + 1]) / math.log(hs[i] / hs[i + 1]) for i in range(len(hs) - 1)
    ]
    res = {
        "h_m": hs,
        "rel_err": errs,
        "observed_order": orders,
        "f_hz": f,
        "a_m": a,
        "z_m": float(z[0]),
    }
    write_json(output, res, provenance([], {"a_m": a, "f_hz": f}))
    return res


if __name__ == "__main__":  # pragma: no cover
    import sys

    from pipeline.core.cli import run

    sys.exit(run(cli))
