"""Action ``acoustic run``: the sound of one squeal transient (spectrum at 1 m, maps, summary).

For one scenario's response: the third-octave SPL at the 1 m point and the
SPL maps on the near and far planes (pipeline.acoustic.field), and a flat summary
of the run (the loudest band, the overall levels, the levels in the bands of
(2,0) and (3,0), the discretisation). ``--no-maps`` (the shunt scenarios, whose
maps no figure or table reads: Fig 20 computes its own from the responses)
writes the spectrum and the summary only. With ``--summary`` (the baseline) the
stage summary also carries the piston verification errors
(pipeline.acoustic.piston). Figures are separate actions (``fig14b``, ``fig15``)
that read what this writes.

Inputs: results/modal/modes.npz, results/squeal/<s>/response.npz,
params/acoustic.toml, params/materials.toml [air].
Outputs: ``--out`` folder results/acoustic/<s>/ with spectrum_1m.npz, maps.npz
(with the rim radius r_rim_m for the wheel outline of Fig 15) and summary.json;
``--summary`` results/acoustic/summary.json.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from pipeline.acoustic import bands
from pipeline.acoustic.field import (
    level_maps,
    map_axes,
    mode_frequency,
    point_1m,
    spectrum_at,
    wheel_setup,
)
from pipeline.acoustic.piston import verify_piston
from pipeline.acoustic.radiator import panel_size_m
from pipeline.acoustic.settings import (
    PARAMS,
    WINDOWS,
    check_windows,
    load_params,
    modes_and_signals,
)
from pipeline.acoustic.signals import interp_worst_err_db
from pipeline.core.errors import ParameterError
from pipeline.core.io import provenance, write_json, write_npz, write_summary
from pipeline.core.materials import MATERIALS, air
from pipeline.core.progress import Progress


def band_key(fc: float) -> str:
    """Key fragment of a band's nominal frequency (1000 -> "1000", 31.5 -> "31p5")."""
    return f"{fc:g}".replace(".", "p")


def _maps(rad, air_, sig, p: dict, U: int, r_rim: float) -> dict:
    """Return the Fig 15 maps and their axes (the arrays of maps.npz)."""
    x1, x3 = map_axes(p, p["maps.n_grid"])
    dists = (p["maps.near_distance_m"], p["maps.far_distance_m"])
    with Progress("acoustic maps (2 planes x 2 times)"):
        L = level_maps(rad, air_, sig, x1, x3, p, U)
    return {
        "x1_m": x1,
        "x3_m": x3,
        "x2_m": rad.y_front + np.array(dists),
        "distance_m": np.array(dists),
        "t_s": np.array((p["maps.t_a_s"], p["maps.t_b_s"])),
        "window_s": p["maps.window_s"],
        "L_db": L,
        "r_rim_m": r_rim,
    }


def _energy_above(sig, f_max: float) -> float:
    """Fraction of the modal acceleration energy above f_max (what the panels do not resolve)."""
    e_tot = np.sum(sig.qddot**2)
    spec_q = np.abs(np.fft.rfft(sig.qddot, axis=0)) ** 2
    fq = np.fft.rfftfreq(sig.qddot.shape[0], 1 / sig.fs)
    return float(np.sum(spec_q[fq > f_max]) / max(np.sum(spec_q), 1e-300)) if e_tot > 0 else 0.0


def _mode_bands(modes: dict, spec: dict) -> dict:
    """Return the band of (2,0) and (3,0) and the level at 1 m in it."""
    out = {}
    for m_ in (2, 3):
        f = mode_frequency(modes, m_, 0)
        if f is None:
            continue
        x = int(bands.band_index(f))
        fc = float(bands.nominal_hz(x)[0])
        hit = np.nonzero(bands.band_index(spec["band_fm_hz"]) == x)[0]
        out[f"band_hz_{m_}_0"] = fc
        if hit.size:
            out[f"spl_db_1m_band_{band_key(fc)}"] = float(spec["L_db"][hit[0]])
    return out


def summary(spec: dict, maps: dict | None, rad, sig, p: dict, U: int, c0: float, modes: dict,
            walls: tuple[float, float]) -> dict:
    """Return the flat summary of one run (summary.json); ``maps`` None: no map entries."""
    f_max = p["discretisation.f_max_hz"]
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
        "qddot_energy_frac_above_fmax": _energy_above(sig, f_max),
        "radiating_faces": " ".join(rad.faces),
        "spectrum_wall_s": walls[0],
    }
    summ.update(_mode_bands(modes, spec))
    if maps is None:
        return summ
    summ["map_window_s"] = p["maps.window_s"]
    summ["map_wall_s"] = walls[1]
    L = maps["L_db"]
    for ip, d in enumerate(maps["distance_m"]):
        for it in range(len(maps["t_s"])):
            summ[f"map_max_db_x{band_key(float(d))}m_t{it}"] = float(np.max(L[it, ip]))
    return summ


def run(
    modes_path: str | Path,
    response_path: str | Path,
    output_dir: str | Path,
    params_path: str | Path = PARAMS,
    summary_path: str | Path | None = None,
    materials: str | Path | None = None,
    maps: bool = True,
) -> dict:
    """Run the acoustic stage for one scenario; write its results; return its summary.

    Writes ``output_dir``/spectrum_1m.npz, maps.npz (if ``maps``) and
    summary.json, and ``summary_path`` (results/acoustic/summary.json,
    baseline) with the piston verification errors.
    """
    if summary_path is not None and not maps:
        raise ParameterError("acoustic run: the stage summary (--summary) needs the maps")
    p = load_params(params_path)
    air_ = air(materials or MATERIALS)
    modes, sig, upstream = modes_and_signals(modes_path, response_path)
    check_windows(p, sig, str(params_path), WINDOWS[:3])
    U, rad = wheel_setup(p, modes, sig.fs, air_.c)
    output_dir = Path(output_dir)
    prov = provenance([modes_path, response_path, params_path, materials or MATERIALS],
                      {**p, **upstream})
    t0 = time.perf_counter()
    with Progress("acoustic spectrum at the 1 m point"):
        spec = spectrum_at(rad, air_.rho, air_.c, air_.p_ref, sig, point_1m(rad, p), p, U)
    wall_spec = time.perf_counter() - t0
    t0 = time.perf_counter()
    level = _maps(rad, air_, sig, p, U, float(np.max(modes["surf_r"]))) if maps else None
    wall_map = time.perf_counter() - t0
    write_npz(output_dir / "spectrum_1m.npz", spec, prov)
    if level is not None:
        write_npz(output_dir / "maps.npz", level, prov)
    else:  # a maps.npz of an earlier run would not belong to this spectrum
        (output_dir / "maps.npz").unlink(missing_ok=True)
    summ = summary(spec, level, rad, sig, p, U, air_.c, modes, (wall_spec, wall_map))
    write_json(output_dir / "summary.json", summ, prov)
    if summary_path is not None:
        summ.update(
            verify_piston(
                air_.rho,
                air_.c,
                p["discretisation.f_max_hz"],
                p["discretisation.panels_per_wavelength"],
                p["discretisation.interp_err_db"],
            )
        )
        sp = Path(summary_path)
        write_summary(sp.parent.name, summ, prov, results=sp.parent.parent)
    return summ


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Options of ``python -m pipeline acoustic run``."""
    p.add_argument("--modes", required=True, help="results/modal/modes.npz")
    p.add_argument("--response", required=True, help="results/squeal/<s>/response.npz")
    p.add_argument("--out", required=True,
                   help="folder to write (results/acoustic/<s>): spectrum_1m.npz, maps.npz, "
                        "summary.json")
    p.add_argument("--params", default=str(PARAMS), help="params/acoustic.toml")
    p.add_argument("--summary", default=None,
                   help="the stage summary results/acoustic/summary.json to write as well, "
                        "with the piston verification (baseline)")
    p.add_argument("--no-maps", action="store_true",
                   help="the spectrum and summary only, no SPL maps (the shunt scenarios)")


def main(args: argparse.Namespace) -> None:
    """Run the stage for one response."""
    s = run(args.modes, args.response, args.out, args.params, args.summary,
            maps=not args.no_maps)
    print(f"SPL max at 1 m: {s['spl_max_db_1m']:.1f} dB, {s['spl_max_band_hz_1m']:g} Hz band")
