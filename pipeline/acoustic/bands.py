"""Third-octave bands (IEC 61260-1:2014) and A-weighting (IEC 61672-1:2013).

Third-octave bands, base 10 (IEC 61260-1, §5.2-5.4)
---------------------------------------------------
Octave ratio ``G = 10^(3/10)``, bandwidth designator ``b = 3``, reference
frequency ``f_r = 1000 Hz``. The exact midband frequency of band index x is

    f_m = f_r G^(x/b) = 1000 · 10^(x/10) Hz                     (IEC 61260-1 eq 2)

and its exact edges are

    f_1 = f_m G^(-1/(2b)) = f_m 10^(-1/20),   f_2 = f_m G^(+1/(2b)) = f_m 10^(+1/20)

(eq 4-5; note G^(1/6) = 10^(1/20), so "f_c·10^(±1/20)"). The nominal midband
frequencies used as labels (25, 31.5, 40, ..., 20 000 Hz) are the rounded values
of IEC 61260-1 Annex E / ISO 266; all computation uses the exact f_m.

Band levels are formed from the FFT of a pressure record p(t) of N samples at
rate f_s, windowed by w: the one-sided power of each bin,
``P_k = c_k |X_k|² / (N² mean(w²))`` (X = FFT of w·p; c_k = 2 except for DC and
the Nyquist bin); the band mean square is the sum of P_k over the bins with
f_1 ≤ f_k < f_2 (an ideal brick-wall band filter, not the IEC filter's skirts).
With the rectangular window Σ P_k is the mean square of the record exactly
(Parseval), but a tone between bins leaks into every band at only −40 dB or so
(a 972 Hz tone over 0.2 s: −23 dB in the next band, and its own band 0.04 dB
low); the default Hann window (power-normalised by mean(w²); Harris, Proc. IEEE
66 (1978) 51) gives −79 dB in the next band, −105 dB in the one after, and a
tone's A²/2 exactly when its ±2-bin main lobe lies inside one band (bands must
hold ≥ 4 bins). Band level (paper eq 12, RMS
pressure):

    L = 10 log10(p²_band / p_0²)  dB,   p_0 = 20 µPa.

A-weighting (IEC 61672-1, Annex E, eq E.6)
------------------------------------------
    A(f) = 20 log10[ f_4² f⁴ / ((f² + f_1²) √(f² + f_2²) √(f² + f_3²) (f² + f_4²)) ] − A_1000

with f_1 = 20.60 Hz, f_2 = 107.7 Hz, f_3 = 737.9 Hz, f_4 = 12194 Hz and
A_1000 = −2.000 dB (the normalisation that gives 0 dB at 1 kHz). Applied here
per FFT bin to the power (|A|² as a linear factor), i.e. as an ideal A filter in
front of the band filter.
"""

from __future__ import annotations

import numpy as np

from pipeline.core.errors import ParameterError

G = 10.0 ** (3.0 / 10.0)  # IEC 61260-1 §5.2, base-10 octave ratio
B_THIRD = 3  # bandwidth designator of a one-third-octave band
F_REF_HZ = 1000.0  # IEC 61260-1 §5.3 reference frequency

# IEC 61672-1:2013 Annex E (E.6): A-weighting pole frequencies (Hz) and normalisation (dB)
A_F1_HZ = 20.60
A_F2_HZ = 107.7
A_F3_HZ = 737.9
A_F4_HZ = 12194.0
A_1000_DB = -2.000

# ISO 266 / IEC 61260-1 Annex E nominal mantissas of the third-octave series (one decade)
_NOMINAL_MANTISSA = (1.0, 1.25, 1.6, 2.0, 2.5, 3.15, 4.0, 5.0, 6.3, 8.0)


def exact_midband_hz(x: int | np.ndarray) -> np.ndarray:
    """Exact midband frequency f_m = 1000 G^(x/3) Hz of third-octave band index ``x``."""
    return F_REF_HZ * G ** (np.asarray(x, dtype=float) / B_THIRD)


def band_edges_hz(x: int | np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Exact lower and upper edges f_m G^(∓1/6) (Hz) of band index ``x``."""
    fm = exact_midband_hz(x)
    return fm * G ** (-1.0 / (2 * B_THIRD)), fm * G ** (1.0 / (2 * B_THIRD))


def nominal_hz(x: int | np.ndarray) -> np.ndarray:
    """Nominal midband frequency (ISO 266 label) of band index ``x`` (Hz)."""
    x = np.atleast_1d(np.asarray(x, dtype=int))
    decade, k = np.divmod(x, 10)
    return np.array([_NOMINAL_MANTISSA[ki] for ki in k]) * 10.0 ** (3 + decade)


def band_index(f_hz: float | np.ndarray) -> np.ndarray:
    """Index x of the third-octave band that holds frequency ``f_hz`` (f_1 ≤ f < f_2)."""
    f = np.asarray(f_hz, dtype=float)
    if np.any(f <= 0):
        raise ParameterError(f"band_index: frequency must be positive, got {f.min()} Hz")
    # f_1(x) ≤ f < f_2(x)  ⇔  x − 1/2 ≤ 10 log10(f/1000) < x + 1/2
    return np.floor(10.0 * np.log10(f / F_REF_HZ) + 0.5).astype(int)


def bands_between(f_lo_hz: float, f_hi_hz: float) -> np.ndarray:
    """Band indices whose nominal midband lies in [f_lo_hz, f_hi_hz]."""
    x = np.arange(band_index(f_lo_hz) - 1, band_index(f_hi_hz) + 2)
    nom = nominal_hz(x)
    keep = (nom >= f_lo_hz * (1 - 1e-9)) & (nom <= f_hi_hz * (1 + 1e-9))
    if not np.any(keep):
        raise ParameterError(f"no third-octave band between {f_lo_hz} Hz and {f_hi_hz} Hz")
    return x[keep]


def a_weighting_db(f_hz: float | np.ndarray) -> np.ndarray:
    """A-weighting A(f) in dB per IEC 61672-1 Annex E eq E.6 (0 dB at 1 kHz)."""
    f2 = np.asarray(f_hz, dtype=float) ** 2
    with np.errstate(divide="ignore"):
        ra = (A_F4_HZ**2 * f2**2) / (
            (f2 + A_F1_HZ**2)
            * np.sqrt(f2 + A_F2_HZ**2)
            * np.sqrt(f2 + A_F3_HZ**2)
            * (f2 + A_F4_HZ**2)
        )
        return 20.0 * np.log10(ra) - A_1000_DB


def one_sided_power(
    p: np.ndarray, fs_hz: float, window: str = "rect"
) -> tuple[np.ndarray, np.ndarray]:
    """Frequencies (Hz) and one-sided power (Pa²) per FFT bin.

    ``window`` "rect": Σ power = mean(p²) exactly; "hann": periodic Hann window,
    power divided by mean(w²) (correct mean square for tones and stationary noise).
    """
    p = np.asarray(p, dtype=float)
    n = p.size
    if window == "hann":
        w = 0.5 - 0.5 * np.cos(2 * np.pi * np.arange(n) / n)
        X = np.fft.rfft(p * w)
        power = np.abs(X) ** 2 / (n**2 * np.mean(w**2))
    elif window == "rect":
        X = np.fft.rfft(p)
        power = np.abs(X) ** 2 / n**2
    else:
        raise ParameterError(f"window = {window!r}; use 'hann' or 'rect'")
    power[1 : (n + 1) // 2] *= 2.0  # bins with a negative-frequency twin
    return np.fft.rfftfreq(n, 1.0 / fs_hz), power


def _checked_record(p_pa: np.ndarray, weighting: str | None) -> np.ndarray:
    """Return the pressure record as a float array; refuse an empty or non-finite one."""
    p = np.asarray(p_pa, dtype=float)
    if p.ndim != 1 or p.size < 2:
        raise ParameterError(
            f"band_levels: empty time window ({p.size} samples); "
            "the analysis window holds no samples"
        )
    if not np.all(np.isfinite(p)):
        raise ParameterError("band_levels: the pressure record holds NaN or inf")
    if weighting not in (None, "A"):
        raise ParameterError(f"band_levels: weighting = {weighting!r}; use None or 'A'")
    return p


def _check_resolution(x, f1, f2, fs_hz: float, n: int, window: str) -> None:
    """Refuse bands above the Nyquist frequency or narrower than the window's bins allow."""
    if f2[-1] > fs_hz / 2:
        raise ParameterError(
            f"band_levels: sampling rate {fs_hz:g} Hz too low for the "
            f"{nominal_hz(x[-1])[0]:g} Hz band (upper edge {f2[-1]:.1f} Hz "
            f"> Nyquist {fs_hz / 2:g} Hz)"
        )
    df = fs_hz / n
    min_bins = 4 if window == "hann" else 1
    narrow = (f2 - f1) < min_bins * df
    if np.any(narrow):
        k = int(np.argmax(narrow))
        raise ParameterError(
            f"band_levels: window {n / fs_hz:.4g} s too short for the "
            f"{nominal_hz(x[k])[0]:g} Hz band (width {f2[k] - f1[k]:.1f} Hz "
            f"< {min_bins} bins of {df:.1f} Hz)"
        )


def band_levels(
    p_pa: np.ndarray,
    fs_hz: float,
    f_lo_hz: float = 25.0,
    f_hi_hz: float = 10000.0,
    p_ref_pa: float = 20e-6,
    weighting: str | None = None,
    window: str = "hann",
) -> dict[str, np.ndarray]:
    """Third-octave band levels of a pressure record (FFT energy in exact band edges).

    Parameters
    ----------
    p_pa
        Pressure samples (Pa) over the analysis window.
    fs_hz
        Sampling rate (Hz).
    f_lo_hz, f_hi_hz
        Nominal midband frequencies of the first and last band (Hz).
    p_ref_pa
        Reference pressure p_0 (Pa), eq 12.
    weighting
        ``None`` (Z, unweighted) or ``"A"`` (IEC 61672-1).
    window
        ``"hann"`` (default, low leakage) or ``"rect"`` (exact Parseval).

    Returns
    -------
    dict with ``x`` (band index), ``fc_hz`` (nominal), ``fm_hz`` (exact), ``f1_hz``,
    ``f2_hz`` (edges), ``ms_pa2`` (band mean-square pressure) and ``L_db``.

    Raises
    ------
    ParameterError
        empty record, sampling rate too low for the highest band (its upper edge
        above the Nyquist frequency), or a band narrower than the FFT bin width.
    """
    p = _checked_record(p_pa, weighting)
    x = bands_between(f_lo_hz, f_hi_hz)
    f1, f2 = band_edges_hz(x)
    _check_resolution(x, f1, f2, fs_hz, p.size, window)
    f, power = one_sided_power(p, fs_hz, window)
    if weighting == "A":
        w = np.zeros_like(f)
        w[1:] = 10.0 ** (a_weighting_db(f[1:]) / 10.0)
        power = power * w
    idx = np.searchsorted(f, np.stack([f1, f2]), side="left")  # bins with f1 ≤ f_k < f2
    csum = np.concatenate([[0.0], np.cumsum(power)])
    ms = csum[idx[1]] - csum[idx[0]]
    with np.errstate(divide="ignore"):
        L = 10.0 * np.log10(ms / p_ref_pa**2)
    return {
        "x": x,
        "fc_hz": nominal_hz(x),
        "fm_hz": exact_midband_hz(x),
        "f1_hz": f1,
        "f2_hz": f2,
        "ms_pa2": ms,
        "L_db": L,
    }


def spl_db(p_pa: np.ndarray, p_ref_pa: float = 20e-6) -> float:
    """Overall SPL (paper eq 12) of a record from its RMS pressure over the record (dB)."""
    p = np.asarray(p_pa, dtype=float)
    if p.size == 0:
        raise ParameterError("spl_db: empty time window (no samples)")
    return float(10.0 * np.log10(np.mean(p**2) / p_ref_pa**2))


def sum_levels_db(levels_db: np.ndarray) -> float:
    """Energetic sum 10 log10 Σ 10^(L/10) of band levels (dB)."""
    return float(10.0 * np.log10(np.sum(10.0 ** (np.asarray(levels_db) / 10.0))))
