"""Skip a stage command whose rule's inputs are unchanged in content.

Card
----
Make reruns a rule when a prerequisite is newer than a target, also when the
prerequisite was only touched or saved again with the same bytes (an editor's
save, a ``git checkout`` that rewrites files, a branch switched and switched
back). When make runs a stage command (``python -m pipeline``,
pipeline/__main__.py), the command first asks its :class:`Memo`. After a
successful run it records, under the command line's SHA-256 in ``MEMO_DIR``
(``results/.make/memo``), the SHA-256 of each prerequisite of the rule (make
exports them as ``MEMO_PREREQS``: ``$^``, the order-only ones excluded) and the
size and modification time of each output (each file the run wrote, as
pipeline.core.io notes them). When make runs the same command again and every
prerequisite has the recorded content and every output is as the run left it,
the action is not run: its outputs are touched, so that make sees the rule done
and the rules after it, which find their own prerequisites unchanged in turn,
are skipped the same way.

A prerequisite whose size and modification time are those of the record is
taken to be unchanged without reading it; any other is hashed, once for all the
commands that read it (``MEMO_DIR/hashes``). A missing or changed output,
another set of prerequisites, or a failed or interrupted run (its record is
dropped before it starts) run the action. ``MEMO=0`` in the environment,
or ``make -B``, always run it; the Makefile runs the benchmarks with ``MEMO=0``
(they measure time, not a function of their inputs).
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import sys
from dataclasses import dataclass
from pathlib import Path

#: where the records live unless MEMO_DIR says otherwise
DEFAULT_DIR = "results/.make/memo"


def _sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def _stat(path: Path) -> list[int]:
    st = path.stat()
    return [st.st_size, st.st_mtime_ns]


def prerequisites_state(paths: list[str], old: dict | None, memo_dir: Path) -> dict:
    """Return {path: [size, mtime_ns, sha256]} of the prerequisites ``paths``.

    A hash is reused where size and time agree: ``old``'s, or the one another command
    took of the same file (``memo_dir``/hashes: a result several rules read is hashed once).
    """
    old = old or {}
    out = {}
    for p in paths:
        st = _stat(Path(p))
        prev = old.get(p)
        if prev and prev[:2] == st:
            out[p] = prev
            continue
        cache = memo_dir / "hashes" / f"{hashlib.sha256(p.encode()).hexdigest()}.json"
        try:
            known = json.loads(cache.read_text())
        except (OSError, ValueError):
            known = None
        if not (known and known[:2] == st):
            known = st + [_sha256(Path(p))]
            _write(cache, known)
        out[p] = known
    return out


#: the result files this process has written (pipeline.core.io.atomic_path notes each)
_WRITTEN: list[str] = []


def note_written(path: str | os.PathLike) -> None:
    """Note ``path`` as an output of this command."""
    _WRITTEN.append(str(path))


def _forced() -> bool:
    if os.environ.get("MEMO", "1") == "0":
        return True
    flags = os.environ.get("MAKEFLAGS", "").split()
    return bool(flags) and not flags[0].startswith("-") and "B" in flags[0]


def _write(path: Path, rec) -> None:
    """Write a record or a hash atomically.

    One that cannot be written is a lost shortcut (the command runs next time), never a
    failed command.
    """
    tmp = path.with_name(f"{path.name}.{os.getpid()}.part")  # two commands may write one hash
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp.write_text(json.dumps(rec))
        tmp.replace(path)
    except OSError as exc:
        print(f"[memo] warning: could not write {path}: {exc}", file=sys.stderr, flush=True)
    finally:  # also on Ctrl-C: no partial file is left behind
        with contextlib.suppress(OSError):
            tmp.unlink(missing_ok=True)


@dataclass
class Memo:
    """The record of one command line (module card)."""

    args: list[str]
    path: Path
    prereqs: dict
    rec: dict | None
    started: int = 0

    @classmethod
    def from_env(cls, args: list[str]) -> Memo | None:
        """Return the memo of ``args`` (``<stage> <action> <options>``) when make runs it.

        make exports MEMO_PREREQS (the rule's prerequisites) and MEMO_DIR; a command run
        by hand, ``MEMO=0`` or ``make -B`` get None and always run.
        """
        if "MEMO_PREREQS" not in os.environ or _forced():
            return None
        key = hashlib.sha256("\0".join(args).encode()).hexdigest()
        path = Path(os.environ.get("MEMO_DIR", DEFAULT_DIR)) / f"{key}.json"
        try:
            rec = json.loads(path.read_text())
        except (OSError, ValueError):
            rec = None
        paths = [p for p in os.environ["MEMO_PREREQS"].split() if Path(p).is_file()]
        state = prerequisites_state(paths, rec["prereqs"] if rec else None, path.parent)
        return cls(list(args), path, state, rec)

    def unchanged(self) -> bool:
        """Every prerequisite has the recorded content and every output is as the run left it."""
        rec = self.rec
        if rec is None or set(rec["prereqs"]) != set(self.prereqs):
            return False
        if any(rec["prereqs"][p][2] != st[2] for p, st in self.prereqs.items()):
            return False
        outs = rec["outputs"]
        return bool(outs) and all(Path(p).is_file() and _stat(Path(p)) == st
                                  for p, st in outs.items())

    def keep(self) -> None:
        """Touch the recorded outputs (make then sees the rule done) and update the record."""
        for p in self.rec["outputs"]:
            os.utime(p)
        self.rec.update(prereqs=self.prereqs,
                        outputs={p: _stat(Path(p)) for p in self.rec["outputs"]})
        _write(self.path, self.rec)
        print(f"[memo] {' '.join(self.args[:2])}: inputs unchanged in content, "
              f"{len(self.rec['outputs'])} file(s) kept", flush=True)

    def start(self) -> None:
        """Mark the start of the run and drop the record.

        The run's outputs are the files written after this; a failed or interrupted run
        leaves no record.
        """
        self.started = len(_WRITTEN)
        with contextlib.suppress(OSError):  # a record left behind still matches its files only
            self.path.unlink(missing_ok=True)

    def record(self) -> None:
        """Record the prerequisites and the outputs (the files written) of a successful run.

        The outputs are the files written that still exist: a scratch file the run wrote
        and removed again (a temporary mesh) is none. A run that left none gets no record
        and always runs.
        """
        outs = {}
        for f in sorted(set(_WRITTEN[self.started:])):
            with contextlib.suppress(OSError):
                outs[f] = _stat(Path(f))
        if outs:
            _write(self.path, {"args": self.args, "prereqs": self.prereqs, "outputs": outs})
