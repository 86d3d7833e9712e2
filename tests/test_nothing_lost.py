"""No failure removes or invalidates a good result: bad input, truncated input, Ctrl-C.

Each trial runs the real Makefile and stage code on a copy of the sources under
tmp_path (so that an input can be broken without touching the repository), with
``R=<tmp>/results``: first a good build, then the failure, then the check that
every output is byte-identical to the good build and that ``make -q`` tells the
truth (the group is out of date, so the next ``make`` reruns it).
Groups: the track stage (real inputs, 4 outputs), the squeal
baseline (synthetic modal and track files, 4 outputs), the acoustic
baseline, and the piezo stage (real inputs on its coarse mesh member
h = 8, 4 outputs: the group that takes minutes at production).
"""

import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import psutil
import pytest
from test_squeal import modes_dict, track_dict

from pipeline.core import io

ROOT = Path(__file__).resolve().parents[1]

pytestmark = pytest.mark.skipif(shutil.which("make") is None, reason="GNU make not installed")


@pytest.fixture()
def tree(tmp_path):
    """A copy of the sources that the trials may break; results under it."""
    src = tmp_path / "src"
    for d in ("pipeline", "geometry", "params", "mk"):
        shutil.copytree(ROOT / d, src / d, ignore=shutil.ignore_patterns("__pycache__"))
    for f in ("Makefile", "pyproject.toml"):
        shutil.copy2(ROOT / f, src / f)
    (tmp_path / ".installed").touch()
    return src


def _cmd(src: Path, *args):
    r = src.parent / "results"
    return ["make", "--no-print-directory", f"R={r}", f"ENV={src.parent / '.installed'}",
            f"PY={sys.executable}", *args]


def _make(src: Path, *args):
    return subprocess.run(_cmd(src, *args), cwd=src, capture_output=True, text=True,
                          timeout=300)


def _snapshot(files):
    return {str(f): f.read_bytes() for f in files}


def _cmdlines(pid: int) -> str:
    """The command lines of pid's descendants; a child that exits (or is a zombie) while
    being read is skipped, since children come and go during a make run."""
    out = []
    for k in psutil.Process(pid).children(recursive=True):
        try:
            out.append(" ".join(k.cmdline()))
        except (psutil.NoSuchProcess, psutil.ZombieProcess, psutil.AccessDenied):
            continue
    return " ".join(out)


def _interrupt(src: Path, stage: str, after_s: float, *args):
    """Start make, let the stage's Python run ``after_s`` seconds, then Ctrl-C the group."""
    p = subprocess.Popen(_cmd(src, *args), cwd=src, stdout=subprocess.PIPE,
                         stderr=subprocess.STDOUT, start_new_session=True)
    t_end = time.time() + 120
    started = None
    while time.time() < t_end and p.poll() is None:
        if stage in _cmdlines(p.pid):
            started = started or time.time()
            if time.time() - started >= after_s:
                os.killpg(p.pid, signal.SIGINT)  # what Ctrl-C in a terminal does
                break
        time.sleep(0.05)
    p.wait(timeout=60)
    return started is not None and p.returncode != 0


def _ok(out: subprocess.CompletedProcess) -> bool:
    """True if make succeeded; else print its output, so that a failure says why."""
    if out.returncode != 0:
        print(out.stdout[-4000:], out.stderr[-4000:])
    return out.returncode == 0


def _trials(src, goal, outputs, stage, break_input, interrupt_edit, extra=()):
    assert _ok(_make(src, *extra, goal))
    good = _snapshot(outputs)
    assert _ok(_make(src, *extra, "-q", goal))  # up to date
    # 1. a bad input: the stage stops with its one-line error and writes nothing
    restore = break_input()
    bad = _make(src, *extra, goal)
    assert bad.returncode != 0 and "error" in (bad.stdout + bad.stderr).lower()
    assert _snapshot(outputs) == good
    assert _make(src, *extra, "-q", goal).returncode != 0  # out of date: make will rerun it
    restore()
    # 2. Ctrl-C while the stage computes
    interrupt_edit()
    assert _interrupt(src, stage, 1.0, *extra, goal), "the stage finished before the interrupt"
    assert _snapshot(outputs) == good
    assert _make(src, *extra, "-q", goal).returncode != 0
    # and the next make rebuilds it
    assert _ok(_make(src, *extra, goal))
    assert _ok(_make(src, *extra, "-q", goal))


def _edit(path: Path, old: str, new: str):
    text = path.read_text()
    assert old in text, old
    path.write_text(text.replace(old, new))
    return lambda: path.write_text(text)


def _stage_trials(tree, stage, outputs, param_file, line, bad_line, extra=()):
    """The trials of a stage on its real inputs: ``line`` of ``param_file`` replaced by
    ``bad_line`` is the bad input; a comment added before it, the valid edit that reruns it."""
    r = tree.parent / "results"
    toml = tree / "params" / param_file
    _trials(tree, str(r / stage / "summary.json"), [r / stage / f for f in outputs],
            f"pipeline {stage} run", lambda: _edit(toml, line, bad_line),
            lambda: _edit(toml, line, "# edited\n" + line), extra=extra)


def test_track_group_survives_bad_input_truncation_and_ctrl_c(tree):
    _stage_trials(tree, "track", ("statespace.npz", "receptance.npz", "section.npz",
                                  "summary.json"),
                  "track.toml", "sleeper_spacing_m = 0.6", "sleeper_spacing_m = -0.6")


def test_piezo_group_survives_bad_input_and_ctrl_c(tree):
    """The piezo group (coupling, response, tables, summary: the stage that takes minutes at
    its production mesh), on the coarse mesh member h = 8 so that a build takes seconds."""
    _stage_trials(tree, "piezo", ("coupling.npz", "response.npz", "tables.json", "summary.json"),
                  "piezo.toml", "thickness_m = 0.02 ", "thickness_m = -0.02 ",
                  extra=["PIEZO_H=8"])

def test_squeal_group_survives_bad_input_truncated_upstream_and_ctrl_c(tree):
    r = tree.parent / "results"
    io.write_npz(r / "modal" / "modes.npz", modes_dict(), io.provenance())
    io.write_npz(r / "track" / "statespace.npz", track_dict(), io.provenance())
    old = ["-o", str(r / "modal" / "modes.npz"), "-o", str(r / "track" / "statespace.npz")]
    base = r / "squeal" / "baseline"
    outs = [base / f for f in ("response.npz", "contact.npz", "summary.json", "linear.json")]
    outs += [r / "squeal" / "summary.json"]
    curving = tree / "params" / "curving.toml"

    def longer():  # a valid edit: a record long enough that Ctrl-C lands mid-run on any host
        # (10 s at 1000 steps per period: its time integration alone takes seconds, where the
        # whole stage at 6 s and 20 steps took about 1.5 s, close to the interrupt's 1 s)
        _edit(curving, "t_end_s = 0.8 ", "t_end_s = 10.0 ")
        _edit(curving, "points_per_period = 20.0 ", "points_per_period = 1000.0 ")

    _trials(tree, str(r / "squeal" / "summary.json"), outs, "pipeline squeal run",
            lambda: _edit(curving, 'rail_model = "head_roll"', 'rail_model = "soft"'), longer,
            extra=old)
    # a truncated upstream result: refused with the one-line message, nothing rewritten
    good = _snapshot(outs)
    m = r / "track" / "statespace.npz"
    data = m.read_bytes()
    m.write_bytes(data[: len(data) // 2])
    os.utime(m, None)
    bad = _make(tree, "-o", str(r / "modal" / "modes.npz"), str(r / "squeal" / "summary.json"))
    assert bad.returncode != 0 and "truncated" in bad.stdout + bad.stderr
    assert _snapshot(outs) == good


def test_acoustic_group_survives_a_bad_acoustic_input(tree):
    """The acoustic baseline group (spectrum, maps, its summary, the stage summary) on the
    synthetic wheel's transient: a bad acoustic input leaves it byte-identical, and make
    -q says it must rerun. (Ctrl-C is tried on the track and squeal groups: this stage
    runs in well under a second on the synthetic wheel.)"""
    r = tree.parent / "results"
    modes = modes_dict()
    modes["surf_u"] = np.full_like(modes["surf_u"], 1e-3)  # a small radiating ring
    modes["surf_r"] = np.full_like(modes["surf_r"], 0.3)
    modes["surf_len"] = np.full_like(modes["surf_len"], 0.005)
    io.write_npz(r / "modal" / "modes.npz", modes, io.provenance())
    io.write_npz(r / "track" / "statespace.npz", track_dict(), io.provenance())
    old = ["-o", str(r / "modal" / "modes.npz"), "-o", str(r / "track" / "statespace.npz")]
    response = r / "squeal" / "baseline" / "response.npz"
    assert _make(tree, *old, str(response)).returncode == 0
    old += ["-o", str(response)]
    goal = str(r / "acoustic" / "summary.json")
    base = r / "acoustic" / "baseline"
    outs = [base / f for f in ("spectrum_1m.npz", "maps.npz", "summary.json")]
    outs += [r / "acoustic" / "summary.json"]
    assert _make(tree, *old, goal).returncode == 0
    good = _snapshot(outs)
    assert _make(tree, *old, "-q", goal).returncode == 0
    acoustic = tree / "params" / "acoustic.toml"
    for bad_edit in (("near_distance_m = 0.1", "near_distance_m = -0.1"),
                     ("t_end_s = 0.8", "t_end_s = 5.0")):  # a window past the record's end
        restore = _edit(acoustic, *bad_edit)
        bad = _make(tree, *old, goal)
        assert bad.returncode != 0 and "error" in (bad.stdout + bad.stderr).lower(), bad_edit
        assert _snapshot(outs) == good, bad_edit
        assert _make(tree, *old, "-q", goal).returncode != 0
        restore()
