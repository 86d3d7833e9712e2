"""Reliability: corrupted results are detected, interrupted builds resume, the DAG reruns
exactly what changed (make dry runs on a fake results tree), results are never deleted by make.

Everything runs on tiny synthetic files under tmp_path; the real Makefile and mk/*.mk
are used with ``R=<tmp>/results`` so no result of the project is touched, and make's
``-W`` ("what if this file were new") is used instead of touching source files.
"""

import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from pipeline.__main__ import main as pipeline_main
from pipeline.core import io
from pipeline.core.errors import ResultError

ROOT = Path(__file__).resolve().parents[1]
PY = sys.executable


# ----------------------------------------------------------------- file level
def test_truncated_and_edited_npz_are_detected(tmp_path):
    p = io.write_npz(tmp_path / "a.npz", {"x": np.arange(1000.0)}, io.provenance())
    good = p.read_bytes()
    p.write_bytes(good[: len(good) // 2])                     # truncated
    with pytest.raises(ResultError, match="unreadable or truncated"):
        io.read_npz(p)
    p.write_bytes(good)
    arrays, _ = io.read_npz(p)
    with np.load(p) as z:
        stored = {k: z[k] for k in z.files}
    stored["x"] = stored["x"].copy()
    stored["x"][500] += 1e-9                                  # edited, still a valid npz
    np.savez(p, **stored)
    with pytest.raises(ResultError, match="checksum mismatch"):
        io.read_npz(p)


def test_edited_json_result_is_detected(tmp_path):
    p = io.write_json(tmp_path / "s.json", {"R_opt_RL_2_0_ohm": 2100.0}, io.provenance())
    assert io.read_json(p)["R_opt_RL_2_0_ohm"] == 2100.0
    p.write_text(p.read_text().replace("2100.0", "2200.0"))
    with pytest.raises(ResultError, match="checksum mismatch"):
        io.read_json(p)
    p.write_text("{ not json")
    with pytest.raises(ResultError, match="malformed JSON"):
        io.read_json(p)


def test_a_crash_while_writing_leaves_no_file(tmp_path, monkeypatch):
    target = tmp_path / "r" / "x.npz"

    def boom(*a, **k):
        raise KeyboardInterrupt          # what an interrupt in the middle of a write raises

    monkeypatch.setattr(np, "savez", boom)
    with pytest.raises(KeyboardInterrupt):
        io.write_npz(target, {"x": np.ones(3)}, io.provenance())
    assert not target.exists()
    assert list(target.parent.iterdir()) == []               # no temporary left behind


# ----------------------------------------------------------------- tiny upstream
PIEZO = {"R_opt_R_2_0_ohm": 2.5e4, "R_opt_RL_2_0_ohm": 2.1e3, "L_opt_RL_2_0_H": 11.0,
         "R_opt_RL_3_0_ohm": 6.0e2, "L_opt_RL_3_0_H": 1.5,
         **{f"zeta_added_case{k}_{m}_0": 0.01 for k in range(1, 5) for m in (2, 3)}}


def _upstream(results: Path):
    n, s, c = 3, 2, 15
    lab = {"m_nd": np.array([0, 2, 3]), "n_nc": np.zeros(n, int), "family": np.array(["axial"] * n)}
    phi = np.array([[0.02, 0.004], [0.03, 0.006], [0.03, -0.005]])
    io.write_npz(results / "modal" / "modes.npz",
                 {"f_hz": np.array([300.0, 363.0, 972.0]), "zeta": np.full(n, 1e-3), **lab,
                  "phi_contact": phi, "surf_r": np.ones(s), "surf_y": np.zeros(s),
                  "surf_len": np.ones(s), "surf_normal": np.ones((s, 2)),
                  "surf_face": np.array(["a"] * s), "surf_u": np.ones((n, s, 3)),
                  "contact_ry": np.array([0.46, 0.0134])}, io.provenance())
    io.write_npz(results / "modal" / "modes_free_wheel.npz",
                 {"f_hz": np.array([299.0, 362.0, 970.0]), "zeta": np.full(n, 1e-3), **lab,
                  "phi_contact": phi, "surf_r": np.ones(s), "surf_y": np.zeros(s),
                  "surf_len": np.ones(s), "surf_normal": np.ones((s, 2)),
                  "surf_face": np.array(["a"] * s), "surf_u": np.ones((n, s, 3))}, io.provenance())
    th = 2 * np.pi * 12 * np.cos(np.outer([0, 2, 3], 2 * np.pi * np.arange(c) / c)) * 7e-5
    io.write_npz(results / "piezo" / "coupling.npz",
                 {"f_short_hz": np.array([300.0, 363.0, 972.0]), **lab, "phi_contact": phi,
                  "Theta": th, "CS_F": np.full(c, 5e-9), "f_open_hz": np.array([301, 365, 975.0])},
                 io.provenance())
    io.write_json(results / "piezo" / "summary.json", PIEZO, io.provenance())


UPSTREAM = ("modal/modes.npz", "modal/modes_free_wheel.npz", "piezo/coupling.npz",
            "piezo/summary.json")


def _make(results: Path, *args, env_file=None, py=PY, **kw):
    """Run the project's make on a results tree under tmp; the synthetic upstream files
    are marked old (-o) so that make never runs the real upstream stages on them."""
    env_file = env_file or results.parent / ".installed"
    env_file.touch()
    old = [a for f in UPSTREAM for a in ("-o", str(results / f))]
    cmd = ["make", "--no-print-directory", f"R={results}", f"ENV={env_file}", f"PY={py}",
           *old, *args]
    return subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=120, **kw)


def test_corrupted_upstream_result_is_reported_not_used(tmp_path):
    r = tmp_path / "results"
    _upstream(r)
    target = r / "scenarios" / "case4_rl_multi.json"
    assert _make(r, str(target)).returncode == 0
    first = io.read_json(target)
    # someone edits the shunt design by hand: the rebuild must refuse it ...
    summ = r / "piezo" / "summary.json"
    summ.write_text(summ.read_text().replace("2100.0", "9999.0"))
    # (the synthetic upstream is marked old for make, so the rebuild is asked for with -W)
    out = _make(r, "-W", "params/scenarios/case4_rl_multi.toml", str(target))
    assert out.returncode != 0
    assert "checksum mismatch" in out.stderr and "piezo/summary.json" in out.stderr
    # ... the old result is left as it was, and asking again fails again (never silently)
    assert io.read_json(target) == first
    again = _make(r, "-W", "params/scenarios/case4_rl_multi.toml", str(target))
    assert again.returncode != 0 and "checksum mismatch" in again.stderr
    # the CLI itself: one-line error, exit 2, nothing written
    cpl = r / "piezo" / "coupling.npz"
    cpl.write_bytes(cpl.read_bytes()[:200])
    dest = tmp_path / "ss" / "wheel_ss.npz"
    assert pipeline_main(["scenarios", "coupled", "--modes", str(r / "modal/modes.npz"),
                          "--coupling", str(cpl), "--resolved", str(target),
                          "--out", str(dest)]) == 2
    assert not dest.exists()


def test_interrupted_make_resumes_to_the_same_results(tmp_path):
    r = tmp_path / "results"
    _upstream(r)
    goals = [str(r / "scenarios" / "case4_rl_multi.json"),
             str(r / "coupled" / "case4_rl_multi" / "wheel_ss.npz")]
    # a slow interpreter, so that the interrupt falls inside the second stage's process
    slow = tmp_path / "slowpy"
    slow.write_text(f"#!{PY}\nimport os, runpy, sys, time\nsys.path.insert(0, os.getcwd())\n"
                    "time.sleep(1.5)\n"
                    "assert sys.argv[1] == '-m'\nmod = sys.argv[2]\n"
                    "sys.argv = [mod] + sys.argv[3:]\n"
                    "runpy.run_module(mod, run_name='__main__', alter_sys=True)\n")
    slow.chmod(0o755)
    (tmp_path / ".installed").touch()
    old = [a for f in UPSTREAM for a in ("-o", str(r / f))]
    cmd = ["make", "--no-print-directory", f"R={r}", f"ENV={tmp_path / '.installed'}",
           f"PY={slow}", *old, *goals]
    proc = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            start_new_session=True)
    t0 = time.time()
    while not Path(goals[0]).exists() and time.time() - t0 < 60 and proc.poll() is None:
        time.sleep(0.05)
    assert Path(goals[0]).exists(), proc.communicate()
    time.sleep(0.5)                                          # second stage now sleeping
    os.killpg(proc.pid, signal.SIGINT)
    proc.communicate(timeout=60)
    assert proc.returncode != 0
    assert not Path(goals[1]).exists()                       # nothing half-made
    assert not list(r.rglob("*.part*"))
    io.read_json(goals[0])                                   # the finished one is intact
    # resume
    assert _make(r, *goals).returncode == 0
    resumed, _ = io.read_npz(goals[1])
    # against a clean, uninterrupted build
    r2 = tmp_path / "clean" / "results"
    _upstream(r2)
    assert _make(r2, str(r2 / "coupled" / "case4_rl_multi" / "wheel_ss.npz")).returncode == 0
    clean, _ = io.read_npz(r2 / "coupled" / "case4_rl_multi" / "wheel_ss.npz")
    assert set(clean) == set(resumed)
    for k in clean:
        np.testing.assert_array_equal(clean[k], resumed[k])


# ----------------------------------------------------------------- make level
def test_make_never_deletes_results():
    """Writes are atomic, so make must not delete a failed group's (good, previous) outputs:
    no .DELETE_ON_ERROR, and every result is precious (kept on an interrupt)."""
    text = (ROOT / "Makefile").read_text()
    assert not re.search(r"^\.DELETE_ON_ERROR:", text, re.M)
    db = subprocess.run(["make", "-pq", "help"], cwd=ROOT, capture_output=True, text=True,
                        timeout=60).stdout
    assert not re.search(r"^\.DELETE_ON_ERROR:", db, re.M)
    # every member of every grouped rule is precious by name (make deletes the other
    # members of an interrupted group unless they are)
    blocks = [b for b in db.split("\n\n") if "#  Also makes:" in b]
    assert len(blocks) > 20
    for b in blocks:
        assert "#  Precious file" in b, b.splitlines()[0]


REMAKE = re.compile(r"Must remake target '([^']+)'")
NORULE = re.compile(r"No rule to make target '([^']+)'")


def _dry(results: Path, *args):
    env_file = results.parent / ".installed"
    env_file.touch()
    cmd = ["make", "--no-print-directory", f"R={results}", f"ENV={env_file}", f"PY={PY}", *args]
    return subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=120)


def _fake_tree(tmp: Path, goal: str = "all") -> Path:
    """Create every file ``goal`` needs under tmp/results, all with one mtime.

    Files without a rule (upstream stages not written yet) are created too: for
    make they are then sources, as in a tree where those stages have run.
    """
    r = tmp / "results"
    stamp = time.time() + 5
    for _ in range(40):
        out = _dry(r, "-k", "-n", "--debug=b", goal)
        text = out.stdout + out.stderr
        files = {Path(f) for f in REMAKE.findall(text) + NORULE.findall(text)
                 if f.startswith(str(tmp))}
        if not files and _dry(r, "-q", goal).returncode == 0:
            return r
        for f in files:
            f.parent.mkdir(parents=True, exist_ok=True)
            f.touch()
        for f in list(r.rglob("*")) + [tmp / ".installed"]:
            if f.is_file():
                os.utime(f, (stamp, stamp))
    raise AssertionError("could not build a consistent fake results tree")


def _would_remake(r: Path, *changed: str) -> set[str]:
    """Results make -n would rebuild if ``changed`` files were new (-W: nothing is touched)."""
    what_if = [a for f in changed for a in ("-W", f)]
    out = _dry(r, "-n", "--debug=b", *what_if, "all")
    assert out.returncode == 0, out.stderr
    return {str(Path(f).relative_to(r)) for f in REMAKE.findall(out.stdout) if f.startswith(str(r))}


def _scenario_groups(s: str) -> dict[str, set[str]]:
    """The grouped rules of shunted scenario ``s``'s runs (mk/cases/scenario.mk): kind -> files."""
    cases = ("", "paper_case/")
    return {
        "transients": {f"{c}{k}/{s}/{f}" for c in cases for k in ("squeal", "squeal_coupled")
                       for f in ("response.npz", "contact.npz")},
        "acoustics": {f"{c}{k}/{s}/spectrum_1m.npz" for c in cases
                      for k in ("acoustic", "acoustic_coupled")},
        "sweep parts": {f"{c}sweep/{k}/{s}.csv" for c in cases for k in ("curving", "detuning")},
    }


def _with_groups(named: set[str], s: str) -> set[str]:
    """``named`` with every member of each of scenario ``s``'s groups of which make named one."""
    out = set(named)
    for members in _scenario_groups(s).values():
        if members & named:
            out |= members
    return out


def test_changing_one_scenario_reruns_only_its_chain(tmp_path):
    """Each kind of run of a scenario (its transients, their acoustics, its sweep parts)
    makes the files of both operating cases in one recipe (a grouped rule,
    mk/cases/scenario.mk). Make 4.3's dry run names one member of a grouped rule and does
    not propagate through it, so a kind counts as rerun when any member of its group is
    named, and the next link is shown with the group's files declared new (-W)."""
    r = _fake_tree(tmp_path)
    s = "case3_r_2_0"
    groups = _scenario_groups(s)
    first = _would_remake(r, f"params/scenarios/{s}.toml")
    assert groups["transients"] & first and groups["sweep parts"] & first, sorted(first)
    made = [str(r / f) for g in ("transients", "sweep parts") for f in groups[g]]
    redo = first | _would_remake(r, *made)
    for name, members in groups.items():
        assert members & redo, (name, sorted(redo))
    must = {f"scenarios/{s}.json", f"coupled/{s}/wheel_ss.npz", "scenarios/summary.json",
            "paper_case/scenarios/summary.json", "sweep/detuning.csv",
            "paper_case/sweep/curving.csv", "report.md"}
    assert must <= redo, must - redo
    # one recipe draws a figure of both cases (a grouped rule): make names one of the two
    assert any(f.startswith("figures/fig18_r_and_multimode_spl_velocity") for f in redo), redo
    # Figs 16-17 do not show case 3: they are not redrawn
    assert not any(f.startswith(("figures/fig16_", "figures/fig17_")) for f in redo), redo
    others = [s for s in ("baseline", "case1_rl_2_0", "case2_rl_3_0", "case4_rl_multi")]
    for f in redo:
        assert not any(f"/{s}/" in f or f.endswith(f"{s}.json") or f.endswith(f"/{s}.csv")
                       for s in others), f
        assert not f.startswith(("modal/", "piezo/", "track/", "mesh/")), f


def test_an_edit_redraws_the_report_but_does_not_rerun_the_iteration_benchmark(tmp_path):
    """The report shows the last iteration benchmark when there is one; the benchmark
    (a quarter of an hour, timing `make all` itself) must not be rerun by the next
    edit's `make all`, which it would refuse as not up to date."""
    r = _fake_tree(tmp_path)
    bench = r / "bench" / "iterate.json"
    bench.parent.mkdir(parents=True, exist_ok=True)
    bench.touch()
    out = _dry(r, "-n", "-W", "params/scenarios/case3_r_2_0.toml", "all")
    assert out.returncode == 0, out.stderr
    assert "report report" in out.stdout and "report iterate" not in out.stdout


def test_changing_the_wheel_geometry_reruns_all_but_the_track(tmp_path):
    """Shown link by link: GNU make 4.3's dry run does not propagate through grouped
    targets (`a b &: ...`, used by the mesh/modal/piezo/squeal/acoustic rules), so the
    outputs of each link are declared new (-W) for the next one."""
    r = tmp_path / "results"
    probe = _dry(r, "-n", str(r / "modal" / "modes.npz"), str(r / "piezo" / "summary.json"),
                 str(r / "track" / "statespace.npz"))
    if "No rule to make target" in probe.stderr:
        pytest.skip("the modal, piezo or track rules (mk/<stage>.mk of A2/B/C) are not "
                    "written yet: " + NORULE.findall(probe.stderr)[0])
    r = _fake_tree(tmp_path)
    first = _would_remake(r, "geometry/wheel.toml")
    for stage in ("mesh/", "modal/", "piezo/"):
        assert any(f.startswith(stage) for f in first), (stage, sorted(first))
    # the next link: everything the new modes and piezo results feed
    new = [str(r / f) for f in ("mesh/wheel_section.msh", "modal/modes.npz",
                                "modal/summary.json", "piezo/coupling.npz", "piezo/summary.json")]
    second = _would_remake(r, "geometry/wheel.toml", *new)
    # and the link after it: the resolved scenarios and coupled wheels feed every transient
    links = [str(r / f) for f in ("scenarios/baseline.json", "scenarios/case1_rl_2_0.json",
                                  "coupled/case1_rl_2_0/wheel_ss.npz")]
    third = _would_remake(r, "geometry/wheel.toml", *new, *links)
    # and the acoustics: the transients (response.npz with contact.npz, one recipe) are new
    fourth = _would_remake(r, *(str(r / f"{c}squeal/baseline/response.npz")
                                for c in ("", "paper_case/")))
    # (a scenario's runs make both cases' files in one grouped recipe, of which make names one)
    later = _with_groups(second | third | fourth, "case1_rl_2_0")
    for stage in ("squeal/", "acoustic/", "scenarios/", "coupled/", "sweep/", "regimes/",
                  "paper_case/squeal/", "paper_case/acoustic/", "paper_case/sweep/"):
        assert any(f.startswith(stage) for f in later), (stage, sorted(later))
    assert "report.md" in second
    assert not any(f.startswith("track/") for f in first | later), sorted(first | later)


def test_editing_a_figure_module_redraws_only_that_figure(tmp_path):
    """Figures apart from solves, at the make level: on an up-to-date tree, a newer figure
    module makes make redraw its figure (of both operating cases) and the report, nothing
    else. One figure module per stage."""
    r = _fake_tree(tmp_path)
    cases = {"pipeline/modal/fig09_axial_modes.py": "fig09_axial_modes",
             "pipeline/piezo/fig07_shunted_response.py": "fig07_shunted_response",
             "pipeline/track/fig11_track_mobility.py": "fig11_track_mobility",
             "pipeline/squeal/fig13_velocity.py": "fig13_velocity_time",
             "pipeline/acoustic/fig15.py": "fig15_spl_maps",
             "pipeline/report/fig21.py": "fig21_coupled_vs_added_damping"}
    for module, figure in cases.items():
        assert (ROOT / module).is_file(), module
        redo = _would_remake(r, module)
        figs = {f for f in redo if f.startswith("figures/")}
        assert figs and all(Path(f).name.startswith(figure) for f in figs), (module, sorted(redo))
        assert redo - figs <= {"report.md", "report.html"}, (module, sorted(redo - figs))


def test_every_result_rule_is_precious():
    """Make deletes the target of an interrupted recipe unless it is precious, and a pattern
    in .PRECIOUS covers only the pattern rules with that very target pattern (GNU make): so
    every pattern rule and every rule with a recipe under results/ must be listed."""
    r = "/nonexistent/results"
    lines = subprocess.run(["make", "-pn", f"R={r}", "help"], cwd=ROOT, capture_output=True,
                           text=True, timeout=60).stdout.splitlines()
    precious = {t for ln in lines if ln.startswith(".PRECIOUS:") for t in ln[10:].split()}
    ruled = set()
    for i, ln in enumerate(lines):
        if not (ln.startswith(r + "/") and ":" in ln):
            continue
        j = i + 1
        while j < len(lines) and lines[j].startswith("#"):
            j += 1
        if j < len(lines) and lines[j].startswith("\t"):  # a rule with a recipe
            ruled |= {t for t in ln.split(":", 1)[0].split() if t.startswith(r + "/")}
    patterns = {p for p in ruled if "%" in p}

    def covered(t):
        return t in precious or any(
            t.startswith(a) and t.endswith(b) for a, b in (p.split("%", 1) for p in precious
                                                            if "%" in p))

    # (the parse found the rules: the pattern rules, and the explicit grouped rules of the
    # scenarios' runs, mk/cases/scenario.mk)
    assert len(patterns) >= 4 and len(ruled) > 100
    assert f"{r}/paper_case/squeal_coupled/case3_r_2_0/contact.npz" in ruled
    assert patterns <= precious, sorted(patterns - precious)
    assert all(covered(t) for t in ruled), sorted(t for t in ruled if not covered(t))


def test_make_j2_has_no_target_written_by_two_rules():
    out = subprocess.run(["make", "-n", "-j2", "R=/nonexistent/results", "help"], cwd=ROOT,
                         capture_output=True, text=True, timeout=60)
    assert "warning: overriding recipe" not in out.stderr, out.stderr
    assert "warning: ignoring old recipe" not in out.stderr, out.stderr


def test_make_help_lists_every_documented_target():
    """Every rule that carries a ``## doc`` (also on a continuation line) is in make help."""
    out = subprocess.run(["make", "--no-print-directory", "help"], cwd=ROOT, capture_output=True,
                         text=True, timeout=60).stdout
    listed = {ln.split()[0] for ln in out.splitlines()[1:] if ln.strip()}
    files = [ROOT / "Makefile", *sorted((ROOT / "mk").rglob("*.mk"))]
    documented = set()
    for f in files:
        lines = f.read_text().splitlines()
        for i, ln in enumerate(lines):
            if "## " not in ln or ln.startswith(("#", "\t")):
                continue
            j = i
            while j > 0 and lines[j - 1].endswith("\\"):  # back to the rule's first line
                j -= 1
            head = lines[j].split(":")[0].split()[0]
            documented.add(head.replace("$(R)", "results").replace("$(FIG)", "results/figures"))
    assert documented and documented <= listed, sorted(documented - listed)
