"""Scenario comparison (Figs 16-19), the paper-vs-ours table and the report.

Physics card
------------
Inputs per scenario s (params/scenarios/<s>.toml): the squeal transient
``results/squeal/<s>/response.npz`` (contracts.py: t_s, v_wheel (k, 2) contact
velocity [2, 3] in m/s, qddot) and, when the acoustic stage has run for it,
the third-octave SPL at the paper's 1 m point ``results/acoustic/<s>/bands_1m.npz``
(``fc_hz`` nominal midband frequencies, ``L_db`` band levels, eq 12 with the RMS
pressure). Optionally the fully coupled variant ``results/squeal_coupled/<s>/``
(pipeline.scenarios.coupled).

Quantities (all over the analysis window [t_a, t_end], default the last 0.3 s,
the limit cycle of the baseline):

* RMS lateral wheel velocity v_rms = √(mean v_2²) (m/s);
* spectrum of v_2: |FFT| with a Hann window, amplitude-corrected (window sum),
  frequency resolution 1/(t_end − t_a) (Hz), Fig 17/19;
* SPL reduction at mode (m, n): ΔL = L_baseline − L_s in the third-octave band
  holding f_(m,n) (IEC 61260-1 edges, pipeline.acoustic.bands), Figs 16a/18a, paper §4.2.

Report: ``params/paper_values.toml`` lists every number the paper gives with its
source; each is shown beside ours (read from the stage summaries; never written
into them), with the relative difference and, beyond the stated tolerance, the
sentence that explains it. Every figure under results/figures is embedded.
"""

from __future__ import annotations

import argparse
import math
import os
import re
import subprocess
import tomllib
from pathlib import Path
from typing import Any

import numpy as np

from pipeline.core.cli import run
from pipeline.core.errors import ParameterError, ResultError
from pipeline.core.io import provenance, read_json, read_npz, write_json
from pipeline.core.params import flatten

PAPER_FIGS = {  # scenario groups of the paper's Figs 16-19 (§4.2)
    "fig16_17": ("baseline", "case1_rl_2_0", "case2_rl_3_0"),
    "fig18_19": ("baseline", "case3_r_2_0", "case4_rl_multi"),
}
LABELS = {
    "baseline": "no shunt", "case1_rl_2_0": "RL, all at (2,0)", "case2_rl_3_0": "RL, all at (3,0)",
    "case3_r_2_0": "R, all at (2,0)", "case4_rl_multi": "RL, 8 at (2,0) + 7 at (3,0)",
}


# ----------------------------------------------------------------- signal processing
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


def amplitude_spectrum(t: np.ndarray, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """One-sided amplitude spectrum of x(t) with a Hann window (amplitude-corrected).

    A sinusoid A sin(2π f t) on a bin gives A at f (Harris, Proc. IEEE 66 (1978)
    51-83: coherent gain of the Hann window = 0.5).
    """
    dt = float(np.mean(np.diff(t)))
    w = np.hanning(len(x))
    X = np.fft.rfft((x - np.mean(x)) * w)
    amp = 2 * np.abs(X) / w.sum()
    return np.fft.rfftfreq(len(x), dt), amp


def band_of(f_hz: float, fc_hz: np.ndarray) -> int:
    """Index into ``fc_hz`` (nominal third-octave centres) of the band holding ``f_hz``."""
    from pipeline.acoustic.bands import band_edges_hz, band_index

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


# ----------------------------------------------------------------------- loading
def load_response(path: str | Path) -> dict[str, np.ndarray]:
    """Read a squeal response (contracts.py), verified by its checksum."""
    arrays, prov = read_npz(path)
    for k in ("t_s", "v_wheel"):
        if k not in arrays:
            raise ResultError(f"{path}: missing array {k!r} (contracts.py squeal response)")
    arrays["_operating_point"] = prov.get("params", {}).get("operating_point")
    return arrays


def load_bands(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """Read third-octave levels at the 1 m point ([E]'s spectrum_1m.npz): (fc_hz, L_db)."""
    arrays, _ = read_npz(path)
    for fc_key in ("band_fc_hz", "fc_hz"):
        if fc_key in arrays and "L_db" in arrays:
            return np.asarray(arrays[fc_key], float), np.asarray(arrays["L_db"], float)
    raise ResultError(f"{path}: needs arrays 'band_fc_hz' and 'L_db'")


# ----------------------------------------------------------------------- figures
def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def fig_spl_and_time(path, names, responses, bands, f_modes, title):
    """Paper Fig 16/18: (a) SPL in third-octave bands at 1 m, (b) wheel lateral velocity."""
    plt = _plt()
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.2))
    for s in names:
        if s in bands:
            fc, L = bands[s]
            a.semilogx(fc, L, "o-", ms=3, label=LABELS.get(s, s))
    for lab, f in f_modes.items():
        a.axvline(f, color="0.6", lw=0.8, ls=":")
        a.text(f, a.get_ylim()[1] if a.lines else 1, f" ({lab.replace('_', ',')})", fontsize=8,
               va="top", color="0.4")
    a.set(xlabel="third-octave band centre frequency (Hz)", ylabel="SPL at 1 m (dB re 20 µPa)",
          title="(a) sound pressure level" + ("" if bands else ": acoustics not available"))
    if a.lines:
        a.legend(fontsize=8)
    a.grid(True, which="both", alpha=0.3)
    for s in names:
        if s in responses:
            r = responses[s]
            b.plot(r["t_s"], r["v_wheel"][:, 0], lw=0.6, label=LABELS.get(s, s))
    b.set(xlabel="time (s)", ylabel="wheel lateral velocity at contact (m/s)",
          title="(b) wheel lateral velocity")
    if b.lines:
        b.legend(fontsize=8)
    b.grid(True, alpha=0.3)
    fig.suptitle(title)
    fig.tight_layout()
    _save(fig, path)


def fig_spectrum(path, names, responses, f_modes, title, length_s=0.2):
    """Paper Fig 17/19: spectrum of the wheel lateral velocity, baseline vs scenarios."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(7.5, 4.2))
    res_hz = None
    for s in names:
        if s in responses:
            r = responses[s]
            m = window(r["t_s"], length_s=length_s)
            f, A = amplitude_spectrum(r["t_s"][m], r["v_wheel"][m, 0])
            res_hz = f[1]
            ax.semilogy(f, np.maximum(A, 1e-12), lw=0.7, label=LABELS.get(s, s))
    for fm in f_modes.values():
        ax.axvline(fm, color="0.6", lw=0.8, ls=":")
    note = f"\nHann window, last {length_s} s, Δf = {res_hz:.2f} Hz" if res_hz else ""
    ax.set(xlim=(0, 3000), xlabel="frequency (Hz)",
           ylabel="amplitude of wheel lateral velocity (m/s)", title=title + note)
    if ax.lines:
        ax.legend(fontsize=8)
    ax.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    _save(fig, path)


def _save(fig, path):
    from pipeline.core.io import atomic_path

    path = Path(path)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=150, format="png")
    _plt().close(fig)


def fig_coupled(path, scen, responses, coupled, bands, bands_c, f_modes, length_s):
    """Fig 21 (beyond the paper): the paper's added damping against coupled circuits.

    Per shunted scenario: wheel lateral velocity spectrum and third-octave SPL at 1 m.
    """
    plt = _plt()
    shunted = [s for s in scen if s != "baseline"]
    fig, axes = plt.subplots(2, max(len(shunted), 1), figsize=(3.6 * max(len(shunted), 1), 6.4),
                             squeeze=False)
    for k, s in enumerate(shunted):
        a, b = axes[0, k], axes[1, k]
        for lab, src, style in (("no shunt", responses.get("baseline"), "0.6"),
                                ("added damping (paper)", responses.get(s), "C0"),
                                ("coupled circuits", coupled.get(s), "C3")):
            if src is None:
                continue
            m = window(src["t_s"], length_s=length_s)
            f, A = amplitude_spectrum(src["t_s"][m], src["v_wheel"][m, 0])
            a.semilogy(f, np.maximum(A, 1e-12), color=style, lw=0.7, label=lab)
        for lab, src, style in (("no shunt", bands.get("baseline"), "0.6"),
                                ("added damping (paper)", bands.get(s), "C0"),
                                ("coupled circuits", bands_c.get(s), "C3")):
            if src is not None:
                b.semilogx(src[0], src[1], "o-", ms=2.5, color=style, label=lab)
        for fm in f_modes.values():
            a.axvline(fm, color="0.7", lw=0.6, ls=":")
            b.axvline(fm, color="0.7", lw=0.6, ls=":")
        a.set(xlim=(0, 3000), title=LABELS.get(s, s), xlabel="frequency (Hz)")
        b.set(xlabel="band centre (Hz)")
        if k == 0:
            a.set_ylabel("wheel lateral velocity amplitude (m/s)")
            b.set_ylabel("SPL at 1 m (dB re 20 µPa)")
        for ax in (a, b):
            ax.grid(True, which="both", alpha=0.3)
            if ax.lines:
                ax.legend(fontsize=7)
    fig.suptitle("Fully coupled shunt circuits vs the paper's added modal damping")
    fig.tight_layout()
    _save(fig, path)


def compare(results: str | Path, scenarios: list[str], out_summary: str | Path,
            figures: str | Path, length_s: float = 0.2, fig20_npz: str | Path | None = None,
            modal_summary: str | Path | None = None, fig_suffix: str = "",
            coupled_results: str | Path | None = None) -> dict[str, Any]:
    """Figs 16-19, 21 and ``results/scenarios/summary.json`` from the per-scenario results.

    ``results``: the root of one operating case's results (``results`` for the
    as-printed case, ``results/paper_case``); ``modal_summary`` defaults to
    ``results/modal/summary.json``; ``fig_suffix`` is appended to the figure names;
    ``coupled_results`` is where ``coupled/<s>/summary.json`` lie (default ``results``:
    the wheel + circuit models do not depend on the operating case).
    """
    root = Path(results)
    croot = Path(coupled_results) if coupled_results is not None else root
    inputs: list[Path] = []

    def _get(sub: str, s: str, fname: str, loader):
        p = (croot if sub == "coupled" else root) / sub / s / fname
        if p.exists():
            inputs.append(p)
            return loader(p)
        return None

    responses, bands, coupled, bands_c, eig = {}, {}, {}, {}, {}
    for s in scenarios:
        for store, sub, fname, loader in (
                (responses, "squeal", "response.npz", load_response),
                (bands, "acoustic", "spectrum_1m.npz", load_bands),
                (coupled, "squeal_coupled", "response.npz", load_response),
                (bands_c, "acoustic_coupled", "spectrum_1m.npz", load_bands),
                (eig, "coupled", "summary.json", read_json)):
            v = _get(sub, s, fname, loader)
            if v is not None:
                store[s] = v
    if "baseline" not in responses:
        raise ResultError(f"{root}/squeal/baseline/response.npz: missing; the comparison needs it")
    mp = Path(modal_summary) if modal_summary is not None else root / "modal" / "summary.json"
    modal = read_json(mp) if mp.exists() else {}
    f_modes = {lab: float(modal[f"f_hz_{lab}"]) for lab in ("2_0", "3_0") if f"f_hz_{lab}" in modal}
    summ: dict[str, Any] = {"analysis_window_s": length_s}
    for tag, store in (("", responses), ("_coupled", coupled)):
        for s, r in store.items():
            m = window(r["t_s"], length_s=length_s)
            summ[f"v_lat_rms_m_per_s_{s}{tag}"] = rms(r["v_wheel"][m, 0])
            summ[f"v_vert_rms_m_per_s_{s}{tag}"] = rms(r["v_wheel"][m, 1])
    b = summ.get("v_vert_rms_m_per_s_baseline", 0.0)
    if b > 0:
        summ["v_lat_over_v_vert_wheel_baseline"] = summ["v_lat_rms_m_per_s_baseline"] / b
    summ.update(reductions(bands, f_modes))
    if "baseline" in bands:
        red_c = reductions({"baseline": bands["baseline"], **bands_c}, f_modes)
        summ.update({k + "_coupled": v for k, v in red_c.items()})
    for s, e in eig.items():
        summ.update({f"{k}_{s}": v for k, v in e.items() if not k.startswith("_")})
    if fig20_npz is not None and Path(fig20_npz).exists():
        arr, _ = read_npz(fig20_npz)
        inputs.append(Path(fig20_npz))
        summ["spl_reduction_near_max_db"] = float(np.max(arr["reduction_db"][0]))
        summ["spl_reduction_far_max_db"] = float(np.max(arr["reduction_db"][1]))
    # the summary first, the figures after it: make sees the figures (targets that hang
    # off the summary) as newer than it
    op = responses["baseline"].get("_operating_point")
    write_json(out_summary, summ, provenance(inputs, {"window_s": length_s,
                                                      "operating_point": op}))
    figs = Path(figures)
    def fig(name):
        return figs / f"{name}{fig_suffix}.png"

    fig_spl_and_time(fig("fig16_rl_single_mode_spl_velocity"), PAPER_FIGS["fig16_17"],
                     responses, bands, f_modes, "RL shunt tuned to one mode (paper Fig 16)")
    fig_spectrum(fig("fig17_rl_single_mode_spectrum"), PAPER_FIGS["fig16_17"], responses,
                 f_modes, "RL shunt tuned to one mode (paper Fig 17)", length_s)
    fig_spl_and_time(fig("fig18_r_and_multimode_spl_velocity"), PAPER_FIGS["fig18_19"],
                     responses, bands, f_modes, "R and multimode RL shunts (paper Fig 18)")
    fig_spectrum(fig("fig19_r_and_multimode_spectrum"), PAPER_FIGS["fig18_19"], responses,
                 f_modes, "R and multimode RL shunts (paper Fig 19)", length_s)
    fig_coupled(fig("fig21_coupled_vs_added_damping"), scenarios, responses, coupled, bands,
                bands_c, f_modes, length_s)
    return summ


# ----------------------------------------------------------------------- report
def load_paper_values(path: str | Path) -> list[dict[str, Any]]:
    """Read and check params/paper_values.toml (every entry complete)."""
    with open(path, "rb") as f:
        tree = tomllib.load(f)
    need = ("name", "paper", "ours", "unit", "where", "rtol", "why_tol", "note")
    rows = tree.get("value", [])
    for i, r in enumerate(rows):
        for k in need:
            if k not in r:
                raise ParameterError(f"{path}: value {i + 1} ({r.get('name', '?')}): missing {k!r}")
        if ":" not in r["ours"]:
            raise ParameterError(f"{path}: value {i + 1}: ours = {r['ours']!r} is not 'file:key'")
    return rows


def lookup(results: Path, ref: str) -> float | None:
    """Our value for ``file:key``: a results summary (JSON) or a parameter file (TOML)."""
    fname, key = ref.split(":", 1)
    p = results / fname if not fname.startswith(("params/", "geometry/")) else Path(fname)
    if not p.exists():
        return None
    if p.suffix == ".toml":
        with open(p, "rb") as f:
            data = flatten(tomllib.load(f))
    else:
        data = read_json(p)
    # "{band:m_n}" in a key: the band key ([E]'s format) of the band holding mode (m, n),
    # read from the same file's band_hz_<m>_<n>
    tok = re.search(r"\{band:(\d+_\d+)\}", key)
    if tok:
        fc = data.get(f"band_hz_{tok.group(1)}")
        if not isinstance(fc, (int, float)):
            return None
        key = key.replace(tok.group(0), f"{fc:g}".replace(".", "p"))
    v = data.get(key)
    return float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else None


#: result folders whose numbers depend on the operating case (pipeline.squeal.operating_point)
CASE_DEPENDENT = ("squeal/", "acoustic/", "scenarios/summary.json", "squeal_coupled/",
                  "acoustic_coupled/", "sweep/")


def compare_rows(rows: list[dict[str, Any]], results: Path) -> list[dict[str, Any]]:
    """Each paper value beside ours: relative difference and the verdict.

    Numbers that depend on the operating case are the paper case's
    (``results/paper_case``, the case that carries the paper's figures), with the
    as-printed value beside them (``value_as_printed``).
    """
    from pipeline.report.cases import case_root

    out = []
    for r in rows:
        dependent = r["ours"].startswith(CASE_DEPENDENT)
        ours = lookup(case_root(results, "paper_case") if dependent else results, r["ours"])
        printed = lookup(results, r["ours"]) if dependent else None
        rel = None if ours is None else (ours - r["paper"]) / abs(r["paper"])
        if ours is None:
            verdict = "not computed yet"
        elif abs(rel) <= r["rtol"]:
            verdict = "agrees"
        else:
            verdict = "differs: " + r["note"]
        out.append({**r, "value_ours": ours, "value_as_printed": printed, "rel_diff": rel,
                    "verdict": verdict})
    return out


def _fmt(v: float | None) -> str:
    if v is None:
        return "—"
    return f"{v:.4g}"


def _git_rev() -> str:
    try:
        return subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True,
                              text=True, timeout=5).stdout.strip() or "unknown"
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def scenario_section(results: Path, rows: list[dict[str, Any]] = ()) -> list[str]:
    """Per scenario: SPL reductions and wheel velocity, paper's method vs coupled circuits.

    The paper's reductions (§4.2) are taken from ``rows`` (params/paper_values.toml).
    """
    ref_of = {r["ours"].split(":", 1)[1]: r["paper"] for r in rows
              if r["ours"].startswith("scenarios/summary.json:")}
    p = results / "scenarios" / "summary.json"
    if not p.exists():
        return ["## Scenarios", "", "`results/scenarios/summary.json` not computed yet.", ""]
    d = read_json(p)
    out = ["## Scenarios (paper case): the paper's added damping against fully coupled circuits",
           "",
           "ΔL = SPL at 1 m without shunts minus with, in the third-octave band of the mode; "
           "ζ: damping of the mode, the paper's method (eq 1 + Table 8 analogue) against the "
           "least damped eigenvalue of the wheel + circuits (pipeline.scenarios.coupled).", "",
           "| scenario | ΔL (2,0) added / coupled / paper (dB) | ΔL (3,0) added / coupled / paper "
           "(dB) | v_lat RMS added / coupled (m/s) | ζ (2,0) added / coupled | ζ (3,0) added / "
           "coupled |", "|---|---|---|---|---|---|"]

    def g(key):
        v = d.get(key)
        return f"{v:.3g}" if isinstance(v, (int, float)) else "—"

    for s_ in LABELS:
        if s_ == "baseline":
            continue
        cells = [LABELS[s_]]
        for lab in ("2_0", "3_0"):
            ref = ref_of.get(f"spl_reduction_db_{s_}_{lab}")
            cells.append(f"{g(f'spl_reduction_db_{s_}_{lab}')} / "
                         f"{g(f'spl_reduction_db_{s_}_{lab}_coupled')} / "
                         f"{'—' if ref is None else f'{ref:g}'}")
        cells.append(f"{g(f'v_lat_rms_m_per_s_{s_}')} / {g(f'v_lat_rms_m_per_s_{s_}_coupled')}")
        for lab in ("2_0", "3_0"):
            cells.append(f"{g(f'zeta_paper_method_{lab}_{s_}')} / "
                         f"{g(f'zeta_least_coupled_{lab}_{s_}')}")
        out.append("| " + " | ".join(cells) + " |")
    out += ["", f"Baseline wheel lateral velocity RMS: {g('v_lat_rms_m_per_s_baseline')} m/s "
            f"over the last {g('analysis_window_s')} s.", ""]
    out += ["Where the added-damping shortcut and the coupled circuits differ (> 3 dB in a "
            "mode's band, or > 20 % in its least damping):", ""]
    notes = []
    for s_ in LABELS:
        for lab in ("2_0", "3_0"):
            a = d.get(f"spl_reduction_db_{s_}_{lab}")
            c = d.get(f"spl_reduction_db_{s_}_{lab}_coupled")
            if isinstance(a, float) and isinstance(c, float) and abs(a - c) > 3.0:
                notes.append(f"- {LABELS[s_]}, ({lab.replace('_', ',')}): ΔL {a:.1f} dB with added "
                             f"damping, {c:.1f} dB with the circuits.")
            za = d.get(f"zeta_paper_method_{lab}_{s_}")
            zc = d.get(f"zeta_least_coupled_{lab}_{s_}")
            if (isinstance(za, float) and isinstance(zc, float) and zc > 0
                    and abs(za / zc - 1) > 0.2):
                notes.append(f"- {LABELS[s_]}, ({lab.replace('_', ',')}): ζ {za:.3g} (added) "
                             f"against {zc:.3g}, the least damped eigenvalue of the wheel + "
                             "circuits (a tuned RL splits the mode in two: the shortcut's single "
                             "ζ describes neither).")
    out += (notes or ["- nowhere in this run."]) + [""]
    return out


def write_report(results: str | Path, paper_values: str | Path, output: str | Path) -> Path:
    """Write ``results/report.md``: the comparison table, every figure, every summary."""
    from pipeline.core.io import atomic_path
    from pipeline.report.cases import case_root, case_section
    from pipeline.report.html import caption, html_page

    results = Path(results)
    rows = compare_rows(load_paper_values(paper_values), results)
    lines = ["# wheelsqueal: reproduction report", "",
             f"Package revision `{_git_rev()}`. Generated by `make all` (pipeline/report/stage.py).", "",
             "## The paper's numbers beside ours", "",
             "Paper values are references from `params/paper_values.toml`; ours are read from the "
             "stage summaries (or parameter files) named in the last column: for squeal, sound "
             "and shunt results those of the paper case (`results/paper_case/`), with the "
             "as-printed case's beside them. "
             "'rel. diff.' = (ours − paper)/|paper|; beyond the tolerance the verdict says why.",
             ""]
    head = ["| quantity | paper | ours | as printed | unit | rel. diff. | tol. | verdict "
            "| source (paper) | ours from |", "|---|---|---|---|---|---|---|---|---|---|"]
    results_rows = [r for r in rows if r["rtol"] > 1e-6]
    input_rows = [r for r in rows if r["rtol"] <= 1e-6]
    for title, group in (("### Results", results_rows),
                         ("### Inputs: the paper's data as our parameter files hold them",
                          input_rows)):
        if not group:
            continue
        lines += [title, "", *head]
        for r in group:
            rel = "—" if r["rel_diff"] is None else f"{100 * r['rel_diff']:+.1f} %"
            tol = f"{100 * r['rtol']:.0f} %" if r["rtol"] > 1e-6 else "exact"
            lines.append(f"| {r['name']} | {_fmt(r['paper'])} | {_fmt(r['value_ours'])} | "
                         f"{_fmt(r['value_as_printed'])} | "
                         f"{r['unit']} | {rel} | {tol} | {r['verdict']} | "
                         f"{r['where']} | `{r['ours']}` |")
        lines.append("")
    n_ok = sum(r["verdict"] == "agrees" for r in rows)
    n_miss = sum(r["value_ours"] is None for r in rows)
    lines += ["", f"{n_ok} of {len(rows)} agree within tolerance; {n_miss} not computed yet.", "",
              "Tolerances and why:", ""]
    lines += [f"- {r['name']}: {100 * r['rtol']:.0f} %: {r['why_tol']}" for r in results_rows]
    lines += case_section(results, rows)
    lines += scenario_section(case_root(results, "paper_case"), rows)
    lines += ["## Open items", ""]
    open_items = [r for r in rows if r["verdict"] != "agrees"]
    lines += [f"- {r['name']}: {r['verdict']}" for r in open_items] or ["- none"]
    lines.append("")
    figs = sorted((results / "figures").glob("*.png")) if (results / "figures").exists() else []
    lines += ["", "## Figures", ""]
    if not figs:
        lines.append("No figures were produced.")
    for f in figs:
        rel = os.path.relpath(f, Path(output).parent)
        lines += [f"### {f.stem}", "", f"![{f.stem}]({rel})", "", f"*{caption(f.stem)}*", ""]
    lines += ["## Stage summaries", ""]
    summaries = sorted(results.glob("*/summary.json"))
    for s in summaries + sorted(results.glob("paper_case/*/summary.json")):
        data = read_json(s)
        lines += [f"### `{s.relative_to(results)}`", "", "| key | value |", "|---|---|"]
        for k, v in sorted(data.items()):
            if k.startswith("_"):
                continue
            lines.append(f"| {k} | {v:.6g} |" if isinstance(v, float) else f"| {k} | {v} |")
        lines.append("")
    text = "\n".join(lines) + "\n"
    page = html_page(text, Path(output).parent)  # everything computed before anything written
    with atomic_path(Path(output).with_suffix(".html")) as tmp:
        tmp.write_text(page)
    with atomic_path(output) as tmp:
        tmp.write_text(text)
    return Path(output)


def cli(argv: list[str] | None = None) -> None:
    """Command line: ``compare`` (Figs 16-19 + scenarios summary) or ``report``."""
    ap = argparse.ArgumentParser(prog="python -m pipeline.report.stage",
                                 description=__doc__.split("\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    c = sub.add_parser("compare", help="Figs 16-19 and results/scenarios/summary.json")
    c.add_argument("--results", default="results")
    c.add_argument("--scenarios", nargs="+", required=True)
    c.add_argument("--figures", default="results/figures")
    c.add_argument("--window-s", type=float, default=0.2, help="analysis window at the end (s)")
    c.add_argument("--fig20", default=None, help="[E]'s Fig 20 reduction maps (.npz), optional")
    c.add_argument("-o", "--output", required=True, help="results/scenarios/summary.json")
    c.add_argument("--modal-summary", default=None,
                   help="results/modal/summary.json (default: under --results)")
    c.add_argument("--fig-suffix", default="", help="appended to the figure names")
    c.add_argument("--coupled-results", default=None,
                   help="root of coupled/<s>/summary.json (default: --results)")
    r = sub.add_parser("report", help="results/report.md")
    r.add_argument("--results", default="results")
    r.add_argument("--paper", default="params/paper_values.toml")
    r.add_argument("-o", "--output", required=True)
    a = ap.parse_args(argv)
    if a.cmd == "compare":
        compare(a.results, a.scenarios, a.output, a.figures, a.window_s, a.fig20,
                a.modal_summary, a.fig_suffix, a.coupled_results)
    else:
        write_report(a.results, a.paper, a.output)


if __name__ == "__main__":
    raise SystemExit(run(cli))
