"""The scenario comparison's inputs and its signal quantities (paper §4.2).

Inputs per scenario s (params/scenarios/<s>.toml), under one operating case's
results root: the squeal transient's contact record ``squeal/<s>/contact.npz``
(contract pipeline/core/contracts.py: t_s, v_wheel (k, 2) contact velocity [2, 3] in m/s)
and, when the acoustic stage has run for it, the third-octave SPL at the 1 m
point ``acoustic/<s>/spectrum_1m.npz`` (``band_fc_hz`` nominal midband
frequencies, ``L_db`` band levels, eq 12 with the RMS pressure); the same for
the fully coupled variant ``squeal_coupled/<s>/``, ``acoustic_coupled/<s>/``;
and ``coupled/<s>/summary.json`` (pipeline.scenarios.coupled, shared by the cases).

Quantities, over the analysis window, the last ``WINDOW_S`` of the record (the
limit cycle of the baseline):

* RMS wheel velocity v_rms = √(mean v²) (m/s);
* spectrum of v_2: Hann window, amplitude-corrected
  (pipeline.core.signal.amplitude_spectrum), resolution 1/WINDOW_S (Figs 17, 19, 21);
* SPL reduction at mode (m, n): ΔL = L_baseline − L_s in the third-octave band
  holding f_(m,n) (IEC 61260-1 edges, pipeline.acoustic.bands), Figs 16a/18a.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from pipeline.acoustic.bands import band_edges_hz, band_index
from pipeline.core.errors import ResultError
from pipeline.core.io import read_json, read_npz
from pipeline.core.signal import amplitude_spectrum

WINDOW_S = 0.2  # analysis window at the end of each record (s)

LABELS = {
    "baseline": "no shunt", "case1_rl_2_0": "RL, all at (2,0)", "case2_rl_3_0": "RL, all at (3,0)",
    "case3_r_2_0": "R, all at (2,0)", "case4_rl_multi": "RL, 8 at (2,0) + 7 at (3,0)",
}

#: the scenarios of the paper's figure pairs (§4.2): Figs 16 and 17 the RL shunts tuned
#: to one mode, Figs 18 and 19 the R shunt and the multimode RL shunts
FIG16_17 = ("baseline", "case1_rl_2_0", "case2_rl_3_0")
FIG18_19 = ("baseline", "case3_r_2_0", "case4_rl_multi")

#: (store, sub-folder, file, loader) of each per-scenario input; "coupled" lies under the
#: root of the coupled models, the rest under the operating case's root
SOURCES = (
    ("responses", "squeal", "contact.npz", "contact"),
    ("bands", "acoustic", "spectrum_1m.npz", "bands"),
    ("coupled", "squeal_coupled", "contact.npz", "contact"),
    ("bands_c", "acoustic_coupled", "spectrum_1m.npz", "bands"),
    ("eig", "coupled", "summary.json", "json"),
)


def window(t: np.ndarray, t_a: float | None = None, length_s: float = 0.3) -> np.ndarray:
    """Boolean mask of the analysis window [t_a, t_end] (default: the last ``length_s``)."""
    t = np.asarray(t)
    if t.size < 2:
        raise ResultError("time history has fewer than 2 samples")
    t_a = t[-1] - length_s if t_a is None else t_a
    mask = t >= t_a
    if mask.sum() < 16:
        raise ResultError(f"analysis window from {t_a} s holds {mask.sum()} samples (< 16)")
    return mask


def rms(x: np.ndarray) -> float:
    """Root mean square."""
    return float(np.sqrt(np.mean(np.square(x))))


def velocity_spectrum(r: dict, length_s: float = WINDOW_S) -> tuple[np.ndarray, np.ndarray]:
    """Amplitude spectrum (Hz, m/s) of the wheel's lateral velocity over the last ``length_s``."""
    m = window(r["t_s"], length_s=length_s)
    t = r["t_s"][m]
    return amplitude_spectrum(r["v_wheel"][m, 0], 1.0 / float(np.mean(np.diff(t))))


def band_of(f_hz: float, fc_hz: np.ndarray) -> int:
    """Index into ``fc_hz`` (nominal third-octave centres) of the band holding ``f_hz``."""
    x = int(np.asarray(band_index(f_hz)).item())
    lo, hi = band_edges_hz(x)
    i = int(np.argmin(np.abs(np.log(np.asarray(fc_hz, float) / math.sqrt(float(lo) * float(hi))))))
    if abs(math.log(float(fc_hz[i]) / math.sqrt(float(lo) * float(hi)))) > 0.05:
        raise ResultError(f"no third-octave band holding {f_hz:.1f} Hz among the levels given")
    return i


def reductions(bands: dict[str, tuple[np.ndarray, np.ndarray]], f_modes: dict[str, float]
               ) -> dict[str, float]:
    """SPL reduction (dB) against the baseline in the band of each mode, per scenario."""
    if "baseline" not in bands:
        return {}
    fc0, L0 = bands["baseline"]
    out = {}
    for s, (fc, L) in bands.items():
        if s == "baseline":
            continue
        for lab, f in f_modes.items():
            i0, i = band_of(f, fc0), band_of(f, fc)
            out[f"spl_reduction_db_{s}_{lab}"] = float(L0[i0] - L[i])
    return out


def load_contact(path: str | Path) -> dict[str, np.ndarray]:
    """Read a squeal transient's contact record (contracts.py), verified by its checksum."""
    arrays, prov = read_npz(path)
    for k in ("t_s", "v_wheel"):
        if k not in arrays:
            raise ResultError(f"{path}: missing array {k!r} (contracts.py squeal contact record)")
    arrays["_operating_point"] = prov.get("params", {}).get("operating_point")
    return arrays


def load_bands(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """Read third-octave levels at the 1 m point (the acoustic stage's spectrum_1m.npz)."""
    arrays, _ = read_npz(path)
    for fc_key in ("band_fc_hz", "fc_hz"):
        if fc_key in arrays and "L_db" in arrays:
            return np.asarray(arrays[fc_key], float), np.asarray(arrays["L_db"], float)
    raise ResultError(f"{path}: needs arrays 'band_fc_hz' and 'L_db'")


LOADERS = {"contact": load_contact, "bands": load_bands, "json": read_json}


def collect(root: str | Path, scenarios, coupled_root: str | Path | None = None,
            stores: tuple[str, ...] | None = None) -> tuple[dict[str, dict], list[Path]]:
    """Every per-scenario input that exists: {store: {scenario: data}} and the files read.

    ``root``: one operating case's results root; ``coupled_root``: where
    ``coupled/<s>/summary.json`` lie (default ``root``: the wheel + circuit models do
    not depend on the operating case); ``stores``: read only these (default: all).
    """
    root = Path(root)
    croot = Path(coupled_root) if coupled_root is not None else root
    data: dict[str, dict] = {store: {} for store, *_ in SOURCES}
    inputs: list[Path] = []
    for s in scenarios:
        for store, sub, fname, loader in SOURCES:
            if stores is not None and store not in stores:
                continue
            p = (croot if sub == "coupled" else root) / sub / s / fname
            if p.exists():
                inputs.append(p)
                data[store][s] = LOADERS[loader](p)
    return data, inputs


def mode_frequencies(modal_summary: str | Path) -> dict[str, float]:
    """Frequencies (Hz) of (2,0) and (3,0) from results/modal/summary.json ({} if absent)."""
    mp = Path(modal_summary)
    modal = read_json(mp) if mp.exists() else {}
    return {lab: float(modal[f"f_hz_{lab}"]) for lab in ("2_0", "3_0") if f"f_hz_{lab}" in modal}
