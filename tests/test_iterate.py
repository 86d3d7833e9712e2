"""The design-iteration benchmark's parts (pipeline.report.iterate): its edits and its meter.

The benchmark itself (`make bench`) runs three full rebuilds; here, its edits are
checked to apply to the shipped files and to stay valid inputs, and the meter
(wall time, peak memory of the whole make process tree, result files written) is
checked on a tiny Makefile whose child allocates a known amount of memory.
"""

import shutil
import sys
import textwrap

import pytest

from geometry import wheel
from pipeline.core import paths
from pipeline.piezo import material as pm
from pipeline.report import costs, iterate
from pipeline.scenarios import schema as scen


def test_each_edit_applies_once_and_leaves_a_valid_input(tmp_path):
    loaders = {"shunt": scen.load, "patch": pm.load, "wheel": wheel.load_wheel}
    for name, (rel, old, new, _) in iterate.EDITS.items():
        dst = tmp_path / rel
        dst.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(paths.ROOT / rel, dst)
        before = loaders[name](dst)
        iterate.replace_once(dst, old, new)
        after = loaders[name](dst)
        assert after != before, name
        with pytest.raises(Exception, match="expected one"):
            iterate.replace_once(dst, old, new)  # the old text is gone: a second edit is refused


def test_meter_sees_a_child_s_memory_and_the_files_it_writes(tmp_path):
    (tmp_path / "results").mkdir()
    alloc = "import time; b = bytearray(400 * 2**20); b[::4096] = b'x' * len(b[::4096]); " \
            "time.sleep(1.0)"
    (tmp_path / "Makefile").write_text(textwrap.dedent(f"""\
        all: results/a results/b
        results/a:
        \t{sys.executable} -c "{alloc}"
        \ttouch $@
        results/b:
        \ttouch $@
        """))
    m = iterate.timed_make(tmp_path, "all", log=tmp_path / "log")
    assert m["written"] == 2
    assert m["wall_s"] >= 1.0
    assert 0.39 <= m["peak_rss_gb"] < 1.5  # the 400 MiB child (and make) were seen


def test_cost_section_says_when_nothing_was_measured(tmp_path):
    lines = costs.cost_lines(tmp_path)
    assert any("Not measured yet" in line for line in lines)


def test_cost_section_shows_each_measurement_beside_its_goal(tmp_path):
    from pipeline.core.io import provenance, write_json

    rec = {"make_jobs": "2", "load_average_1_5_15_before": [0.5, 0.6, 0.7]}
    for i, (key, *_rest) in enumerate(costs.ROWS):
        rec.update({f"{key}_wall_s": 10.0 + i, f"{key}_peak_rss_gb": 1.5,
                    f"{key}_files_written": 7})
    rec["iterate_shunt_reference_s"] = 1.234
    write_json(tmp_path / "bench" / "iterate.json", rec, provenance())
    rows = [line for line in costs.cost_lines(tmp_path) if line.startswith("| ")][1:]
    assert len(rows) == len(costs.ROWS)
    for i, (row, (_, _, goal_s, _)) in enumerate(zip(rows, costs.ROWS, strict=True)):
        cells = [c.strip() for c in row.strip("|").split("|")]
        assert cells[2] == f"{10 + i}" and cells[3] == f"{goal_s:.0f}" and cells[5] == "7"
        assert cells[6] == ("1.23" if i == 0 else "-")  # the machine's speed, when recorded



def test_the_edited_copy_keeps_the_caches_beside_the_sources_and_the_clean_one_does_not(
        tmp_path, monkeypatch):
    """The edits are timed in a tree as `make all` leaves it: results and compiled caches
    (numba's kernels would otherwise be compiled again by the first processes of the
    rebuild); the clean build starts without either, as a fresh clone does."""
    import os
    import subprocess

    root = tmp_path / "repo"
    (root / "pkg" / "__pycache__").mkdir(parents=True)
    (root / "results").mkdir()
    (root / ".venv").mkdir()
    (root / "pkg" / "mod.py").write_text("x = 1\n")
    (root / ".gitignore").write_text("__pycache__/\nresults/\n.venv\n")
    cache = root / "pkg" / "__pycache__" / "mod.kernel-1.py311.nbi"
    cache.write_bytes(b"index")
    os.utime(cache, (1e9, 1e9))
    (root / "results" / "a.json").write_text("{}")
    subprocess.run(["git", "init", "-q", str(root)], check=True)
    subprocess.run(["git", "-C", str(root), "add", "."], check=True)
    monkeypatch.setattr(paths, "ROOT", root)
    edited = iterate.scratch_copy(tmp_path / "edited", with_results=True)
    copied = edited / "pkg" / "__pycache__" / cache.name
    assert copied.read_bytes() == b"index" and copied.stat().st_mtime == 1e9
    assert (edited / "results" / "a.json").exists()
    clean = iterate.scratch_copy(tmp_path / "clean", with_results=False)
    assert (clean / "pkg" / "mod.py").exists()
    assert not (clean / "pkg" / "__pycache__").exists() and not (clean / "results").exists()
