"""The sound field of the wheel: SPL spectrum at the 1 m point and SPL maps (paper eq 11-12).

Builds the wheel's radiator for the [discretisation] parameters and evaluates it
(pipeline.acoustic.rayleigh) where params/acoustic.toml says (pipeline.acoustic.settings):

* :func:`spectrum_at`: pressure record at one point over the spectrum window and
  its third-octave levels, unweighted and A-weighted (pipeline.acoustic.bands);
* :func:`level_maps`: the Fig 15 maps, SPL of the RMS pressure over a short
  window at two times on two planes (delay-and-sum evaluator);
* :func:`rms_map`: mean-square pressure over a long window at many points for
  several responses at once (FIR evaluator; Fig 20).

SPL by eq 12 from the RMS pressure over the stated window:
L = 20 log10(p_rms / p0), p0 = 20 µPa (pipeline.core.materials.air). The stored
mode partners are even in θ (u_y ∝ cos mθ), so the field is even in X1: on a grid
symmetric about X1 = 0 only X1 ≥ 0 is computed and mirrored.

Inputs: modes (modes.npz dictionary), :class:`Signals`, the parameter dict.
Outputs: arrays (dB, Pa, Pa²) and the spectrum dictionary written to spectrum_1m.npz.
"""

from __future__ import annotations

import numpy as np

from pipeline.acoustic import bands
from pipeline.acoustic.radiator import Radiator, wheel_radiator
from pipeline.acoustic.rayleigh import pressure_at, pressure_series, pressure_series_many
from pipeline.acoustic.signals import Signals, upsample_factor, window_samples
from pipeline.core.errors import ResultError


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


def mirror_half(x1: np.ndarray) -> np.ndarray | None:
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
    half = mirror_half(x1)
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
