"""Parameters, time windows and inputs of the acoustic stage (params/acoustic.toml).

Where and over which windows (the paper does not say; params/acoustic.toml):
* Fig 14b, "X = 1 m": X = (0, y_front + 1 m, r0 = 0.46 m), facing the rim at
  the contact height. Not on the axle line: there every m ≥ 1 mode radiates
  nothing by symmetry (Σ cos mθ = 0), so (2,0) and (3,0), which the paper shows
  as the loudest bands, would vanish; the plane X1 = 0 through the contact point
  holds the antinodes of the stored cos mθ partners. Spectrum over the limit
  cycle 0.6-0.8 s, Δf = 5 Hz, power-normalised Hann window (pipeline.acoustic.bands).
* Fig 15: planes X2 = y_front + 0.1 m and + 2.5 m, X1 ∈ [−0.25, 0.25] m,
  X3 ∈ [0, 0.5] m (from the axle to just past the contact point, so the rim and
  tread, where the paper sees the highest level, are in view); level of the
  RMS pressure over a short window of 0.2 ms centred on t = 0.75 s and
  0.7504 s: shorter than half a period of (3,0) (0.51 ms), so the two maps are
  the paper's "variation through time" of the instantaneous field.
* Fig 20 (``compare``): RMS over the limit cycle 0.7-0.8 s on the same planes.

Every window must lie inside the response's record (:func:`check_windows`): a
window cut by the record's end would be silently shorter than the one the
summary and the figure titles name.

Inputs: results/modal/modes.npz (contract pipeline/core/contracts.py),
results/squeal/<s>/response.npz (t_s (k,), qddot (k, n)), params/acoustic.toml.
Outputs: the validated parameter dict, the modes, the :class:`Signals`.
"""

from __future__ import annotations

from pathlib import Path

from pipeline.acoustic.signals import Signals
from pipeline.core import paths
from pipeline.core.contracts import check_modes
from pipeline.core.errors import ParameterError, ResultError
from pipeline.core.io import read_npz
from pipeline.core.params import Spec, load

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


#: the squeal inputs a response was computed with, carried into what is computed from it
UPSTREAM_KEYS = ("operating_point",)


def modes_and_signals(modes_path, response_path) -> tuple[dict, Signals, dict]:
    """Modes, the response's signals, and the squeal inputs it carries (``UPSTREAM_KEYS``)."""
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

