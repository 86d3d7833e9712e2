"""Third-octave bands (IEC 61260-1) and A-weighting (IEC 61672-1) in pipeline.acoustic.bands."""

import numpy as np
import pytest

from pipeline.acoustic import bands
from pipeline.core.errors import ParameterError

# IEC 61672-1:2013 Table 3: A-weighting design goals (dB) at the nominal frequencies,
# computed by the standard at the exact base-10 frequencies and rounded to 0.1 dB.
IEC_A_TABLE = {
    10: -70.4,
    12.5: -63.4,
    16: -56.7,
    20: -50.5,
    25: -44.7,
    31.5: -39.4,
    40: -34.6,
    50: -30.2,
    63: -26.2,
    80: -22.5,
    100: -19.1,
    125: -16.1,
    160: -13.4,
    200: -10.9,
    250: -8.6,
    315: -6.6,
    400: -4.8,
    500: -3.2,
    630: -1.9,
    800: -0.8,
    1000: 0.0,
    1250: 0.6,
    1600: 1.0,
    2000: 1.2,
    2500: 1.3,
    3150: 1.2,
    4000: 1.0,
    5000: 0.5,
    6300: -0.1,
    8000: -1.1,
    10000: -2.5,
    12500: -4.3,
    16000: -6.6,
    20000: -9.3,
}


def test_midband_and_edges_are_base10_exact():
    x = np.arange(-20, 14)
    fm = bands.exact_midband_hz(x)
    np.testing.assert_allclose(fm, 1000 * 10 ** (x / 10), rtol=1e-13)
    f1, f2 = bands.band_edges_hz(x)
    np.testing.assert_allclose(f1, fm * 10 ** (-1 / 20), rtol=1e-13)
    np.testing.assert_allclose(f2, fm * bands.G ** (1 / 6), rtol=1e-13)
    np.testing.assert_allclose(f2[:-1], f1[1:], rtol=1e-13)  # contiguous bands
    np.testing.assert_allclose(f2 / f1, bands.G ** (1 / 3), rtol=1e-13)  # one third of an octave
    np.testing.assert_allclose(np.sqrt(f1 * f2), fm, rtol=1e-13)  # geometric centre


def test_nominal_frequencies_are_iso266_labels():
    nominal = [float(k) for k in IEC_A_TABLE]
    x = np.arange(-20, 14)
    np.testing.assert_array_equal(bands.nominal_hz(x), nominal)
    # nominal values are rounded exact values: within 1 % (ISO 266)
    assert np.max(np.abs(bands.nominal_hz(x) / bands.exact_midband_hz(x) - 1)) < 0.01


def test_band_index_assigns_frequencies_to_their_band():
    assert bands.band_index(363.0) == bands.band_index(400.0) == -4  # (2,0) in the 400 Hz band
    assert bands.band_index(972.0) == 0  # (3,0) in the 1000 Hz band
    f1, f2 = bands.band_edges_hz(-4)
    assert bands.band_index(f1 * 1.000001) == -4 and bands.band_index(f2 * 0.999999) == -4
    assert bands.band_index(f2 * 1.000001) == -3
    with pytest.raises(ParameterError):
        bands.band_index(0.0)


def test_a_weighting_matches_iec_table():
    x = np.arange(-20, 14)
    A = bands.a_weighting_db(bands.exact_midband_hz(x))
    table = np.array(list(IEC_A_TABLE.values()))
    np.testing.assert_allclose(A, table, atol=0.05 + 1e-9)  # table rounded to 0.1 dB
    assert bands.a_weighting_db(1000.0) == pytest.approx(0.0, abs=2e-3)


def test_band_level_of_a_tone_and_parseval():
    fs, T = 20000.0, 0.5
    t = np.arange(0, T, 1 / fs)
    amp, f = 2.0, 1000.0  # 500 whole periods: no leakage
    p = amp * np.sin(2 * np.pi * f * t)
    r = bands.band_levels(p, fs, 100.0, 5000.0)
    k = int(np.argmax(r["L_db"]))
    assert r["fc_hz"][k] == 1000.0
    assert r["L_db"][k] == pytest.approx(20 * np.log10(amp / np.sqrt(2) / 20e-6), abs=1e-9)
    # noise: the band mean squares sum to the mean square inside the band range (Parseval)
    rng = np.random.default_rng(1)
    p = rng.standard_normal(t.size)
    fk, pw = bands.one_sided_power(p, fs)
    assert np.sum(pw) == pytest.approx(np.mean(p**2), rel=1e-12)
    r = bands.band_levels(p, fs, 25.0, 6300.0, window="rect")
    inside = (fk >= r["f1_hz"][0]) & (fk < r["f2_hz"][-1])
    assert np.sum(r["ms_pa2"]) == pytest.approx(np.sum(pw[inside]), rel=1e-12)
    # Hann, power-normalised: the mean square of white noise to its statistical accuracy
    fk, pw = bands.one_sided_power(p, fs, "hann")
    assert np.sum(pw) == pytest.approx(np.mean(p**2), rel=0.03)


def test_hann_window_stops_leakage_of_a_tone_between_bins():
    """A 972.3 Hz tone over 0.2 s (not a whole number of periods): with the Hann window its
    band holds A²/2 and the neighbouring bands are > 70 dB down; the rectangular window
    leaks to −23 dB there (why Hann is the default)."""
    fs = 25600.0
    t = np.arange(0, 0.2, 1 / fs)
    p = np.sin(2 * np.pi * 972.3 * t)
    h = bands.band_levels(p, fs, 100.0, 6300.0)
    r = bands.band_levels(p, fs, 100.0, 6300.0, window="rect")
    k = int(np.argmax(h["L_db"]))
    assert h["fc_hz"][k] == 1000.0
    assert h["L_db"][k] == pytest.approx(20 * np.log10(np.sqrt(0.5) / 20e-6), abs=1e-4)
    assert np.sort(h["L_db"] - h["L_db"][k])[-2] < -70
    assert np.sort(r["L_db"] - r["L_db"][k])[-2] > -30
    assert bands.spl_db(p) == pytest.approx(10 * np.log10(np.mean(p**2) / 4e-10))


def test_a_weighted_tone_levels():
    fs = 20000.0
    t = np.arange(0, 1.0, 1 / fs)
    for f, A in ((100.0, -19.1), (1000.0, 0.0), (2500.0, 1.3)):
        p = np.sin(2 * np.pi * f * t)
        z = bands.band_levels(p, fs, 50.0, 5000.0)
        a = bands.band_levels(p, fs, 50.0, 5000.0, weighting="A")
        k = int(np.argmax(z["L_db"]))
        assert a["L_db"][k] - z["L_db"][k] == pytest.approx(A, abs=0.06)


def test_bad_input_is_refused():
    fs = 10000.0
    p = np.sin(np.arange(1000) * 0.1)
    with pytest.raises(
        ParameterError, match=r"sampling rate 10000 Hz too low for the 5000 Hz band"
    ):
        bands.band_levels(p, fs, 100.0, 5000.0)
    with pytest.raises(ParameterError, match="empty time window"):
        bands.band_levels(np.array([]), fs)
    with pytest.raises(ParameterError, match="too short for the 100 Hz band"):
        bands.band_levels(
            p[:200], fs, 100.0, 1000.0
        )  # 20 ms: 50 Hz bins, 100 Hz band is 23 Hz wide
    with pytest.raises(ParameterError, match="no third-octave band"):
        bands.band_levels(p, fs, 1010.0, 1020.0)
    with pytest.raises(ParameterError, match="weighting"):
        bands.band_levels(p, fs, 100.0, 1000.0, weighting="C")
    with pytest.raises(ParameterError, match="empty time window"):
        bands.spl_db(np.array([]))
