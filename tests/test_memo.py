"""A stage command whose rule's inputs are unchanged in content is not run again (memo)."""

import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

from pipeline.core import memo as mm
from pipeline.core.io import atomic_path

ROOT = Path(__file__).resolve().parents[1]
PY = sys.executable


def _env(monkeypatch, tmp_path, *prereqs):
    monkeypatch.setenv("MEMO_PREREQS", " ".join(str(p) for p in prereqs))
    monkeypatch.setenv("MEMO_DIR", str(tmp_path / "memo"))
    monkeypatch.delenv("MEMO", raising=False)
    monkeypatch.delenv("MAKEFLAGS", raising=False)


def _rewrite(path: Path, text: str) -> None:
    """Write ``path`` again with a time one second after its last (a clock tick can be
    coarser than the test's steps)."""
    t = path.stat().st_mtime_ns
    path.write_text(text)
    os.utime(path, ns=(t + 10**9, t + 10**9))


def _run(args, out: Path, text: str) -> None:
    """One successful run of a fake action that writes ``out`` and a summary beside it, as
    the stages write (pipeline.core.io.atomic_path)."""
    m = mm.Memo.from_env(args)
    assert not m.unchanged()
    m.start()
    for path, body in ((out, text), (out.parent / "summary.json", "{}")):
        with atomic_path(path) as tmp:
            tmp.write_text(body)
    m.record()


def test_a_touched_input_keeps_the_outputs_and_a_changed_one_reruns(tmp_path, monkeypatch):
    src = tmp_path / "in.toml"
    src.write_text("a = 1\n")
    out = tmp_path / "res" / "out.npz"
    out.parent.mkdir()
    (out.parent / "other.txt").write_text("another rule's file in the same folder")
    _env(monkeypatch, tmp_path, src)
    args = ["stage", "action", "--in", str(src), "--out", str(out)]
    _run(args, out, "result")
    rec = mm.Memo.from_env(args).rec
    assert set(rec["outputs"]) == {str(out), str(out.parent / "summary.json")}  # not other.txt

    t_old = out.stat().st_mtime_ns
    time.sleep(0.02)  # the kept outputs' new time must be later than their old one
    _rewrite(src, "a = 1\n")  # the same bytes again: a newer file, the same content
    m = mm.Memo.from_env(args)
    assert m.unchanged()
    m.keep()
    assert out.read_text() == "result" and out.stat().st_mtime_ns > t_old
    assert mm.Memo.from_env(args).unchanged()  # the record follows the touched outputs

    _rewrite(src, "a = 2\n")
    assert not mm.Memo.from_env(args).unchanged()
    _rewrite(src, "a = 1\n")  # back to the recorded content
    assert mm.Memo.from_env(args).unchanged()
    assert not mm.Memo.from_env([*args, "--then"]).unchanged()  # another command line


def test_a_changed_or_missing_output_or_another_input_set_reruns(tmp_path, monkeypatch):
    src, other = tmp_path / "in.toml", tmp_path / "more.toml"
    src.write_text("x")
    other.write_text("y")
    out = tmp_path / "out.json"
    _env(monkeypatch, tmp_path, src)
    args = ["s", "a", "--out", str(out)]
    _run(args, out, "1")
    assert mm.Memo.from_env(args).unchanged()
    _rewrite(out, "edited by hand")
    assert not mm.Memo.from_env(args).unchanged()
    _run(args, out, "1")
    out.unlink()
    assert not mm.Memo.from_env(args).unchanged()
    _run(args, out, "1")
    _env(monkeypatch, tmp_path, src, other)
    assert not mm.Memo.from_env(args).unchanged()


def test_a_failed_run_leaves_no_record(tmp_path, monkeypatch):
    src, out = tmp_path / "in.toml", tmp_path / "out.json"
    src.write_text("x")
    _env(monkeypatch, tmp_path, src)
    args = ["s", "a", "--out", str(out)]
    _run(args, out, "1")
    m = mm.Memo.from_env(args)
    m.start()  # the run then fails: record() is never called
    assert mm.Memo.from_env(args).rec is None
    m = mm.Memo.from_env(args)
    m.start()
    m.record()  # a run that wrote nothing: no record, so it always runs
    assert mm.Memo.from_env(args).rec is None


def test_a_result_read_by_several_commands_is_hashed_once(tmp_path, monkeypatch):
    src = tmp_path / "response.npz"
    src.write_bytes(b"x" * 1000)
    _env(monkeypatch, tmp_path, src)
    calls = []
    sha = mm._sha256
    monkeypatch.setattr(mm, "_sha256", lambda p: calls.append(p) or sha(p))
    first, second = mm.Memo.from_env(["s", "a"]), mm.Memo.from_env(["s", "b"])
    assert calls == [src] and first.prereqs == second.prereqs
    _rewrite(src, "y" * 1001)  # rewritten: hashed again
    assert mm.Memo.from_env(["s", "a"]).prereqs[str(src)][2] != first.prereqs[str(src)][2]
    assert len(calls) == 2


def test_a_record_that_cannot_be_written_does_not_fail_the_command(tmp_path, monkeypatch,
                                                                   capsys):
    src, out = tmp_path / "in.toml", tmp_path / "out.json"
    src.write_text("x")
    _env(monkeypatch, tmp_path, src)
    (tmp_path / "memo").write_text("a file where the records' folder should be")
    args = ["s", "a", "--out", str(out)]
    m = mm.Memo.from_env(args)
    m.start()
    with atomic_path(out) as tmp:
        tmp.write_text("1")
    m.record()  # no exception: the command succeeds, only its shortcut is lost
    assert "could not write" in capsys.readouterr().err
    assert mm.Memo.from_env(args).rec is None


def test_a_scratch_file_written_and_removed_is_no_output(tmp_path, monkeypatch):
    """A run that writes a temporary mesh through atomic_path and deletes it (as the
    convergence studies do) succeeds, and its record holds only the files that remain; a
    run whose files are all gone gets no record."""
    src, out, scratch = tmp_path / "in.toml", tmp_path / "out.json", tmp_path / "mesh.msh"
    src.write_text("x")
    _env(monkeypatch, tmp_path, src)
    args = ["s", "a", "--out", str(out)]
    m = mm.Memo.from_env(args)
    m.start()
    for path in (scratch, out):
        with atomic_path(path) as tmp:
            tmp.write_text("1")
    scratch.unlink()
    m.record()
    assert set(mm.Memo.from_env(args).rec["outputs"]) == {str(out)}
    m = mm.Memo.from_env(args + ["--again"])
    m.start()
    with atomic_path(scratch) as tmp:
        tmp.write_text("1")
    scratch.unlink()
    m.record()
    assert mm.Memo.from_env(args + ["--again"]).rec is None


@pytest.mark.parametrize("env", [{"MEMO": "0"}, {"MAKEFLAGS": "B -j2 --jobserver-auth=3,4"},
                                 {"MAKEFLAGS": "Bk"}])
def test_forced_runs_and_commands_run_by_hand_have_no_memo(tmp_path, monkeypatch, env):
    src = tmp_path / "in.toml"
    src.write_text("x")
    _env(monkeypatch, tmp_path, src)
    for k, v in env.items():
        monkeypatch.setenv(k, v)
    assert mm.Memo.from_env(["s", "a"]) is None
    monkeypatch.delenv("MEMO_PREREQS")
    monkeypatch.delenv("MEMO", raising=False)
    monkeypatch.delenv("MAKEFLAGS", raising=False)
    assert mm.Memo.from_env(["s", "a"]) is None
    monkeypatch.setenv("MEMO_PREREQS", str(src))
    monkeypatch.setenv("MAKEFLAGS", " -j2 --jobserver-auth=3,4")  # a plain parallel make
    assert mm.Memo.from_env(["s", "a"]) is not None


def _make(results: Path, *args, **env):
    env_file = results.parent / ".installed"
    env_file.touch()
    e = {k: v for k, v in os.environ.items() if not k.startswith(("MEMO", "MAKE"))}
    e.update(env)
    return subprocess.run(["make", "--no-print-directory", f"R={results}", f"ENV={env_file}",
                           f"PY={PY}", *args], cwd=ROOT, capture_output=True, text=True,
                          timeout=300, env=e)


def test_make_with_a_newer_but_identical_input_keeps_the_result(tmp_path):
    """The Makefile's own wiring: a section mesh, then make as if geometry/wheel.toml were
    newer (-W: the file itself is not touched). The mesh is kept with its bytes and a new
    time, the tree is then up to date; with MEMO=0 the mesh is written again."""
    r = tmp_path / "results"
    target = r / "mesh" / "wheel_section.msh"
    first = _make(r, str(target))
    assert first.returncode == 0, first.stderr
    data, t1 = target.read_bytes(), target.stat().st_mtime_ns
    again = _make(r, "-W", "geometry/wheel.toml", str(target))
    assert again.returncode == 0, again.stderr
    assert "[memo] modal mesh: inputs unchanged in content" in again.stdout
    assert target.read_bytes() == data and target.stat().st_mtime_ns > t1
    assert _make(r, "-q", str(target)).returncode == 0
    forced = _make(r, "-W", "geometry/wheel.toml", str(target), MEMO="0")
    assert forced.returncode == 0 and "[memo]" not in forced.stdout
