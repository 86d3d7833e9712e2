"""Scenario comparison, its figures and the report (pipeline.report) on a synthetic results tree."""

import ast
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from pipeline.__main__ import main as pipeline_main
from pipeline.core.errors import ParameterError, ResultError
from pipeline.core.io import provenance, read_json, write_json, write_npz
from pipeline.core.signal import amplitude_spectrum
from pipeline.report.compare import compare
from pipeline.report.report import write_report
from pipeline.report.scenario_data import LABELS, band_of
from pipeline.report.values import load_paper_values, lookup

ROOT = Path(__file__).resolve().parents[1]
FS = 25600.0
F20, F30 = 363.0, 972.0


def _contact(path, a20, a30, t_end=0.25):
    t = np.arange(0, t_end, 1 / FS)
    v2 = a20 * np.sin(2 * np.pi * F20 * t) + a30 * np.sin(2 * np.pi * F30 * t)
    v = np.stack([v2, 0.05 * v2], axis=1)
    write_npz(path, {"t_s": t, "v_wheel": v, "v_rail": 0 * v, "F": 0 * v}, provenance())


def _spectrum(path, L20, L30):
    fc = np.array([315.0, 400.0, 500.0, 800.0, 1000.0, 1250.0])
    L = np.array([60.0, L20, 70.0, 65.0, L30, 66.0])
    write_npz(path, {"band_fc_hz": fc, "L_db": L}, provenance())


FIGURES = (("fig16", "fig16_rl_single_mode_spl_velocity"),
           ("fig17", "fig17_rl_single_mode_spectrum"),
           ("fig18", "fig18_r_and_multimode_spl_velocity"),
           ("fig19", "fig19_r_and_multimode_spectrum"),
           ("fig21", "fig21_coupled_vs_added_damping"))

CASES = {"baseline": (1.0, 2.0, 108.0, 113.0), "case1_rl_2_0": (0.1, 2.0, 90.0, 113.0),
         "case2_rl_3_0": (1.0, 0.2, 108.0, 80.0), "case3_r_2_0": (0.8, 0.1, 104.0, 88.0),
         "case4_rl_multi": (0.3, 0.01, 99.0, 67.0)}


def _case_tree(root, results, cases):
    for s, (a2, a3, L2, L3) in cases.items():
        _contact(root / "squeal" / s / "contact.npz", a2, a3)
        _spectrum(root / "acoustic" / s / "spectrum_1m.npz", L2, L3)
        if s != "baseline":
            _contact(root / "squeal_coupled" / s / "contact.npz", a2 * 0.5, a3 * 0.5)
            _spectrum(root / "acoustic_coupled" / s / "spectrum_1m.npz", L2 - 3, L3 - 3)
    compare(root, list(LABELS), root / "scenarios" / "summary.json",
            modal_summary=results / "modal" / "summary.json", coupled_results=results)
    suffix = "" if root != results else "_as_printed"
    common = ["--results", str(root), "--modal-summary", str(results / "modal" / "summary.json")]
    for action, name in FIGURES:
        extra = ["--scenarios", *LABELS] if action == "fig21" else []
        out = results / "figures" / f"{name}{suffix}.png"
        assert pipeline_main(["report", action, *common, *extra, "--out", str(out)]) == 0


@pytest.fixture(scope="module")
def tree(tmp_path_factory):
    r = tmp_path_factory.mktemp("rep") / "results"
    write_json(r / "modal" / "summary.json", {"f_hz_2_0": F20, "f_hz_3_0": F30}, provenance())
    _case_tree(r / "paper_case", r, CASES)
    # as printed: the R shunt at (2,0) barely reduces (3,0) (103 dB instead of 88 dB)
    _case_tree(r, r, {**CASES, "case3_r_2_0": (0.8, 0.1, 104.0, 103.0)})
    return r


def test_amplitude_spectrum_recovers_a_sinusoid():
    t = np.arange(0, 0.2, 1 / FS)
    f, A = amplitude_spectrum(0.7 * np.sin(2 * np.pi * 400.0 * t), FS)   # 400 Hz on a bin
    k = np.argmax(A)
    assert f[k] == pytest.approx(400.0)
    assert A[k] == pytest.approx(0.7, rel=1e-3)    # Hann coherent gain corrected


def test_band_of_uses_the_iec_edges():
    fc = np.array([315.0, 400.0, 500.0, 1000.0])
    assert fc[band_of(363.0, fc)] == 400.0    # 400 Hz band: 354.8-446.7 Hz
    assert fc[band_of(350.0, fc)] == 315.0
    assert fc[band_of(972.0, fc)] == 1000.0
    with pytest.raises(ResultError, match="no third-octave band"):
        band_of(2000.0, fc)


def test_compare_gives_reductions_figures_and_summary(tree):
    out = tree / "paper_case" / "scenarios" / "summary.json"
    figs = tree / "figures"
    summ = read_json(out)
    # reductions = baseline level − scenario level in the band of each mode
    assert summ["spl_reduction_db_case3_r_2_0_3_0"] == pytest.approx(113.0 - 88.0)
    assert summ["spl_reduction_db_case4_rl_multi_2_0"] == pytest.approx(108.0 - 99.0)
    assert summ["spl_reduction_db_case4_rl_multi_3_0"] == pytest.approx(113.0 - 67.0)
    assert summ["spl_reduction_db_case4_rl_multi_3_0_coupled"] == pytest.approx(113.0 - 64.0)
    # RMS of a1 sin + a2 sin (distinct frequencies, whole periods nearly) = √((a1² + a2²)/2)
    assert summ["v_lat_rms_m_per_s_baseline"] == pytest.approx(np.sqrt((1 + 4) / 2), rel=2e-3)
    assert summ["v_lat_over_v_vert_wheel_baseline"] == pytest.approx(20.0, rel=1e-9)
    for name in ("fig16_rl_single_mode_spl_velocity", "fig17_rl_single_mode_spectrum",
                 "fig18_r_and_multimode_spl_velocity", "fig19_r_and_multimode_spectrum",
                 "fig21_coupled_vs_added_damping"):
        p = figs / f"{name}.png"
        assert p.exists() and p.stat().st_size > 10_000
    assert read_json(out)["_provenance"]["inputs"]


def test_compare_needs_the_baseline(tmp_path):
    with pytest.raises(ResultError, match="baseline/contact.npz"):
        compare(tmp_path, ["baseline"], tmp_path / "s.json")


def test_report_table_puts_the_paper_beside_ours(tree, tmp_path):
    pv = tmp_path / "pv.toml"
    pv.write_text('''
[[value]]
name = "case 3 reduction"
paper = 25.0
ours = "scenarios/summary.json:spl_reduction_db_case3_r_2_0_3_0"
unit = "dB"
where = "§4.2"
rtol = 0.1
why_tol = "t"
note = "EXPLAINED-A"

[[value]]
name = "case 4 reduction at (2,0)"
paper = 12.0
ours = "scenarios/summary.json:spl_reduction_db_case4_rl_multi_2_0"
unit = "dB"
where = "§4.2"
rtol = 0.1
why_tol = "t"
note = "EXPLAINED-B"

[[value]]
name = "missing"
paper = 1.0
ours = "piezo/summary.json:K2_2_0"
unit = "-"
where = "x"
rtol = 0.1
why_tol = "t"
note = "n"
''')
    out = write_report(tree, pv, tree / "report.md")
    text = out.read_text()
    main_table = text.split("## The operating cases")[0]
    rows = [ln for ln in main_table.splitlines()
            if ln.startswith("| case") or ln.startswith("| missing")]
    assert len(rows) == 3
    # the paper case beside the paper, the as-printed case beside it
    assert "| 25 | 25 | 10 |" in rows[0] and "+0.0 %" in rows[0] and "agrees" in rows[0]
    assert "EXPLAINED-A" not in text.split("Tolerances")[0]
    # 9 dB against 12 dB: −25 %, beyond 10 %: the explanation is shown
    assert "-25.0 %" in rows[1] and "differs: EXPLAINED-B" in rows[1]
    assert "not computed yet" in rows[2]
    assert "fig19_r_and_multimode_spectrum.png" in text
    assert "1 of 3 agree" in text
    # scenario table: ΔL at (3,0) for case 3, added damping / coupled / the paper's (from pv)
    row3 = next(ln for ln in text.splitlines() if ln.startswith("| R, all at (2,0) |"))
    assert "| 25 / 28 / 25 |" in row3
    assert "- missing: not computed yet" in text


def test_paper_values_file_is_complete_and_read_only_where_declared():
    rows = load_paper_values(ROOT / "params" / "paper_values.toml")
    assert len(rows) >= 20
    names = {r["name"] for r in rows}
    assert any("Table" in r["where"] for r in rows) and len(names) == len(rows)
    # Table 7 and 8 fully present
    assert sum(r["where"] == "Table 8" for r in rows) == 8
    assert sum(r["where"] == "Table 7" for r in rows) == 5
    # references only: besides the report, only the piezo stage's side-by-side tables and
    # the modal calibration's declared targets read the file (its header says so); any
    # other module may name it in a docstring, never open it
    readers = {"pipeline/piezo/paper.py", "pipeline/modal/knobs.py"}
    for py in (ROOT / "pipeline").rglob("*.py"):
        rel = str(py.relative_to(ROOT))
        if "report" in py.relative_to(ROOT / "pipeline").parts or rel in readers:
            continue
        tree = ast.parse(py.read_text())
        docs = {id(n.body[0].value) for n in ast.walk(tree)
                if isinstance(n, (ast.Module, ast.FunctionDef, ast.ClassDef)) and n.body
                and isinstance(n.body[0], ast.Expr) and isinstance(n.body[0].value, ast.Constant)}
        code = [n.value for n in ast.walk(tree) if isinstance(n, ast.Constant)
                and isinstance(n.value, str) and id(n) not in docs]
        assert not any("paper_values" in c for c in code), rel
    header = (ROOT / "params" / "paper_values.toml").read_text()[:1200]
    assert "pipeline/piezo/paper.py" in header and "modal-calibrate" in header


def test_paper_values_entries_are_checked(tmp_path):
    p = tmp_path / "pv.toml"
    p.write_text('[[value]]\nname = "x"\npaper = 1.0\n')
    with pytest.raises(ParameterError, match="missing 'ours'"):
        load_paper_values(p)


def test_band_token_lookup(tmp_path):
    write_json(tmp_path / "acoustic" / "summary.json",
               {"band_hz_3_0": 1000.0, "spl_db_1m_band_1000": 111.0,
                "band_hz_2_0": 31.5, "spl_db_1m_band_31p5": 50.0}, provenance())
    assert lookup(tmp_path, "acoustic/summary.json:spl_db_1m_band_{band:3_0}") == 111.0
    assert lookup(tmp_path, "acoustic/summary.json:spl_db_1m_band_{band:2_0}") == 50.0
    assert lookup(tmp_path, "acoustic/summary.json:nothing") is None


def test_case_section_puts_both_cases_beside_the_paper_and_checks_the_map(tmp_path):
    from pipeline.report import cases as report_cases

    r = tmp_path / "results"
    reg = {"paper_case_slope": -2.0, "as_printed_slope": -8.31,
           "table1_creep_reduction_factor": 0.65, "paper_case_creep_reduction_factor": 0.86,
           "as_printed_creep_reduction_factor": 1.0,
           "paper_case_rail_model": "bending_only", "as_printed_rail_model": "head_roll"}
    for case, f_lin, lab, regime in (("paper_case", 361.6, "2_0", "wheel"),
                                     ("as_printed", 6608.0, "rail", "rail")):
        reg.update({f"{case}__none__f_fastest_hz": f_lin, f"{case}__none__label_fastest": lab,
                    f"{case}__none__regime": regime, f"{case}__none__sigma_max_per_s": 41.0})
    write_json(r / "regimes" / "summary.json", reg, provenance())
    # the paper case's limit cycle is its fastest root; the as-printed one is not
    write_json(r / "paper_case" / "squeal" / "baseline" / "summary.json",
               {"spectral_peak_1_hz": 360.3, "spectral_peak_1_nearest_mode": "2_0",
                "squeal_freq_hz": 360.3, "v_lat_rail_over_wheel_rms": 0.12}, provenance())
    write_json(r / "squeal" / "baseline" / "summary.json",
               {"spectral_peak_1_hz": 334.0, "spectral_peak_1_nearest_mode": "0_1",
                "squeal_freq_hz": 334.0, "v_lat_rail_over_wheel_rms": 1.97}, provenance())
    text = "\n".join(report_cases.case_section(r, []))
    row = next(ln for ln in text.splitlines() if ln.startswith("| friction slope"))
    assert "| -2.00 | -8.31 |" in row and "0.65" in row
    cons = [ln for ln in text.splitlines() if ln.startswith(("| paper case | none",
                                                             "| as printed | none"))]
    assert len(cons) == 2
    assert cons[0].endswith("| agrees |") and "0.12" in cons[0]
    assert "differs: a nonlinear selection" in cons[1] and "(0,1)" in cons[1]


def _chromium():
    for name in ("chromium", "chromium-browser", "google-chrome"):
        if shutil.which(name):
            return shutil.which(name)
    return None


def test_report_html_is_self_contained_and_every_figure_loads(tree, tmp_path):
    """The HTML report in headless Chromium: every figure decodes, every table has rows."""
    out = write_report(tree, ROOT / "params" / "paper_values.toml", tree / "report.md")
    page = out.with_suffix(".html")
    text = page.read_text()
    assert "<img" in text and 'src="data:image/png;base64,' in text
    assert not re.search(r'<img[^>]+src="(?!data:)', text)  # nothing loaded from disk
    assert text.count("<table>") >= 3
    browser = _chromium()
    if browser is None:
        pytest.skip("no Chromium here (Debian: apt-get install chromium); the page was checked "
                    "as text only")
    dom = subprocess.run(
        [browser, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
         "--no-first-run", "--disable-background-networking", "--disable-component-update",
         "--disable-sync", f"--user-data-dir={tmp_path / 'profile'}",
         "--virtual-time-budget=10000", "--dump-dom", page.as_uri()],
        capture_output=True, text=True, timeout=120).stdout
    m = re.search(r'<body[^>]*data-images-total="(\d+)"[^>]*data-images-ok="(\d+)"'
                  r'[^>]*data-tables="(\d+)"[^>]*data-tables-empty="(\d+)"', dom)
    assert m, "the page's load check did not run: " + dom[:300]
    total, ok, tables, empty = (int(x) for x in m.groups())
    n_png = len(list((tree / "figures").glob("*.png")))
    assert total == n_png and ok == total and total > 0
    assert tables >= 3 and empty == 0


def test_the_scenario_figures_depend_on_the_scenarios_they_draw():
    """mk/report.mk names the scenarios of Figs 16-17 and 18-19 for make's prerequisites
    (an edit of one scenario redraws only the pair that shows it); they must be the
    groups the figures draw."""
    from pipeline.report import scenario_data

    text = (ROOT / "mk" / "report.mk").read_text()
    for var, group in (("FIG16_17_SCEN", scenario_data.FIG16_17),
                       ("FIG18_19_SCEN", scenario_data.FIG18_19)):
        m = re.search(rf"^{var} := (.*)$", text, re.M)
        assert m, f"{var} is not defined in mk/report.mk"
        assert tuple(m.group(1).split()) == group, (var, m.group(1), group)


def test_the_k2_section_tabulates_the_convergence_record_and_says_when_there_is_none(tmp_path):
    """Each family's members with their K², and the stage's deviation from the finest check
    member computed from the record (4.2 % above a member at 6.348e-3 for 6.612e-3)."""
    from pipeline.report.k2_accuracy import k2_lines

    assert any("Not measured in this tree" in x for x in k2_lines(tmp_path))

    def row(h, n, k2, k3):
        return {"h_scale": h, "n_dof_u_sector": n, "K2_2_0": k2, "K2_3_0": k3}

    prod = row(1.0, 46773, 6.6122e-3, 7.7699e-3)
    fine = row(0.71, 356979, 6.3483e-3, 7.4562e-3)
    rec = {"rows": [prod], "production": prod,
           "similar_check": {"rows": [row(1.41, 84135, 6.5104e-3, 7.6477e-3), fine]},
           "production_rel_dev_from_similar_finest_K2_2_0": (prod["K2_2_0"] - fine["K2_2_0"])
           / fine["K2_2_0"],
           "production_rel_dev_from_similar_finest_K2_3_0": (prod["K2_3_0"] - fine["K2_3_0"])
           / fine["K2_3_0"]}
    write_json(tmp_path / "piezo" / "convergence.json", rec, provenance())
    text = "\n".join(k2_lines(tmp_path))
    assert "| every size near the patches refined together | h = 0.71 | 356,979 | 6.3483 | " \
           "7.4562 |" in text
    assert "| the stage's size family (every size times h) | h = 1 | 46,773 | 6.6122 |" in text
    assert "K² of (2,0) 4.2 % above it, of (3,0) 4.2 % above it" in text
    assert "Not measured" not in text
