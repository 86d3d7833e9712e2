"""Signal helpers shared by the stages that analyse a time history.

One home for the single-sided amplitude spectrum with a Hann window, used by
the squeal stage (peak frequency, Fig 14a) and the scenario comparison
(Figs 17, 19).
"""

from __future__ import annotations

import numpy as np


def amplitude_spectrum(x: np.ndarray, fs_hz: float) -> tuple[np.ndarray, np.ndarray]:
    """Return (f, A): the single-sided amplitude spectrum of x sampled at fs_hz.

    The mean is removed and a Hann window applied; the amplitude is corrected by
    the window's coherent gain (sum of the window), so a sinusoid A sin(2π f t)
    centred on a bin reads A at f (Harris, Proc. IEEE 66 (1978) 51-83).
    """
    x = np.asarray(x, dtype=float)
    n = len(x)
    w = np.hanning(n)
    X = np.fft.rfft((x - x.mean()) * w)
    return np.fft.rfftfreq(n, 1.0 / fs_hz), 2.0 * np.abs(X) / w.sum()
