"""Action ``report iterate``: what a design iteration costs, measured on a scratch copy.

Card
----
Engineers use the pipeline by editing an input and looking at the new damping,
squeal and SPL. This benchmark copies the repository into a scratch folder as
the user's own tree is after ``make all``: its tracked files, ``results/`` with
its timestamps (so the copy starts up to date) and the caches that the run left
beside the sources (``__pycache__``: Python's bytecode and numba's compiled
kernels, which a rebuild would otherwise compile again in every process that
starts before the first has written them); the virtual environment is linked,
not copied. It makes three edits one
after the other and times the ``make all`` each one triggers, with the peak
memory of the whole process tree (the sum of the resident sets of make and its
children, sampled every 0.1 s):

* ``shunt``: one scenario's resistance -> its resolved
  circuits, coupled model, transients, SPL, the comparisons and the report;
* ``patch``: a patch dimension -> K², the shunt design,
  every scenario and everything after it;
* ``wheel``: a wheel dimension -> the meshes, the modes and
  everything downstream.

Then ``make all`` in a second copy without ``results/`` and without the caches
(``make_all``): the whole study from a clean clone, the environment excepted
(its bootstrap is a package download, timed by the README's first run, not
here). Each step checks that make is up to date afterwards (``make -q all``).
The load average before and after is recorded: the machines are shared.

Output: ``--out`` (``results/bench/iterate.json``): ``iterate_<edit>_wall_s``,
``iterate_<edit>_peak_rss_gb``, ``iterate_<edit>_files_written`` (result files
the rebuild wrote), ``make_all_wall_s``, ``make_all_peak_rss_gb``, ``make_jobs`` and
``load_average_1_5_15`` before and after, and ``*_reference_s``: a fixed one-core
workload timed before each step (:func:`reference_s`), how fast the shared machine was.
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import psutil

from pipeline.core import paths
from pipeline.core.errors import ParameterError, ResultError
from pipeline.core.io import provenance, write_json
from pipeline.core.parallel import openblas_threads

#: (file, text, replacement, what it is) of each edit, applied in this order
EDITS = {
    "shunt": ("params/scenarios/case1_rl_2_0.toml", "target_mode = [2, 0]\ncircuits",
              "target_mode = [2, 0]\ndetune_R = 1.1\ncircuits",
              "scenario 1's designed R +10 % (detune_R = 1.1)"),
    "patch": ("params/piezo.toml", "length_m = 0.163 ", "length_m = 0.155 ",
              "patch arc length 0.163 -> 0.155 m"),
    "wheel": ("geometry/wheel.toml", "thickness_rim_m = 0.022 ", "thickness_rim_m = 0.023 ",
              "web thickness at the rim 22 -> 23 mm"),
}


def replace_once(path: Path, old: str, new: str) -> None:
    """Replace the one occurrence of ``old`` in ``path`` by ``new``."""
    text = path.read_text()
    if text.count(old) != 1:
        raise ParameterError(f"{path}: {text.count(old)} occurrences of {old!r}, expected one")
    path.write_text(text.replace(old, new))


def _mtimes(results: Path) -> dict[str, int]:
    return {str(p): p.stat().st_mtime_ns for p in results.rglob("*")
            if p.is_file() and ".make" not in p.parts}


def _tree_rss(proc: psutil.Process) -> int:
    """Resident set (bytes) of ``proc`` and all its descendants now."""
    total = 0
    for p in [proc, *proc.children(recursive=True)]:
        try:
            total += p.memory_info().rss
        except (psutil.NoSuchProcess, psutil.ZombieProcess, psutil.AccessDenied):
            pass
    return total


#: what a calling make puts in the environment (its flags and jobserver; the variables
#: set on its command line, e.g. ``make bench``'s JOBS=1; the BLAS threads it exports; the
#: memo's switch and prerequisites, pipeline.core.memo): the timed make must pick its own
#: defaults, as a user's ``make all`` does
_MAKE_ENV = ("MAKEFLAGS", "MFLAGS", "MAKELEVEL", "JOBS", "CORES", "BLAS_THREADS",
             "OPENBLAS_NUM_THREADS", "MEMO", "MEMO_PREREQS", "MEMO_DIR")


def _user_env() -> dict:
    """Return the environment of a user's own ``make`` (not a sub-make of ``make bench``)."""
    return {k: v for k, v in os.environ.items() if k not in _MAKE_ENV}


def timed_make(root: Path, *args: str, log: Path) -> dict:
    """Run ``make <args>`` in ``root``; return wall time, peak tree RSS, results written."""
    before = _mtimes(root / "results")
    t0 = time.perf_counter()
    with open(log, "w") as fh:
        proc = subprocess.Popen(["make", "-C", str(root), *args], stdout=fh,
                                stderr=subprocess.STDOUT, env=_user_env())
        ps = psutil.Process(proc.pid)
        peak = 0
        while proc.poll() is None:
            peak = max(peak, _tree_rss(ps))
            time.sleep(0.1)
    wall = time.perf_counter() - t0
    if proc.returncode != 0:
        raise ResultError(f"make {' '.join(args)} in {root} failed (exit {proc.returncode}): "
                          f"see {log}")
    after = _mtimes(root / "results")
    written = sum(1 for p, t in after.items() if before.get(p) != t)
    return {"wall_s": wall, "peak_rss_gb": peak / 1024**3, "written": written}


def scratch_copy(dest: Path, with_results: bool) -> Path:
    """Copy the tracked files to ``dest`` and link the venv.

    ``with_results``: also ``results/`` with its times and the ``__pycache__``
    folders beside the tracked sources (bytecode, numba's kernels; the copy keeps
    the source times they check), and ``results/.make/deps.mk``, whose fingerprint of
    those times then matches, as in the user's own tree (without it every edit would
    pay the regeneration of the import prerequisites, which a user's tree does not).
    """
    root = paths.ROOT
    files = subprocess.run(["git", "-C", str(root), "ls-files", "-z"], capture_output=True,
                           check=True).stdout.decode().split("\0")
    for rel in filter(None, files):
        src = root / rel
        if src.is_file():
            (dest / rel).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, dest / rel)
    if with_results:
        for rel in sorted({Path(f).parent for f in files if f.endswith(".py")}):
            cache = root / rel / "__pycache__"
            if cache.is_dir():
                shutil.copytree(cache, dest / rel / "__pycache__", dirs_exist_ok=True)
        shutil.copytree(root / "results", dest / "results", symlinks=True, dirs_exist_ok=True,
                        ignore=shutil.ignore_patterns("bench", "verify", "modal3d",
                                                     "modes_3d*", "wheel_solid.*",
                                                     "compare_axisym_3d.json"))
    os.symlink(root / ".venv", dest / ".venv")
    return dest


def reference_s() -> float:
    """Seconds of a fixed workload on one core: 50 eigenvalue problems of 300 states.

    The machines are shared, and the same rebuild's time drifts with the host's speed
    (without any steal time showing): this number, measured before each step, says
    how fast the machine was then, so that runs can be compared (a workload like the
    regime map's and the sweeps').
    """
    a = np.random.default_rng(0).standard_normal((300, 300))
    with openblas_threads(1):
        t0 = time.perf_counter()
        for _ in range(50):
            np.linalg.eigvals(a)
        return time.perf_counter() - t0


def _up_to_date(root: Path) -> bool:
    r = subprocess.run(["make", "-C", str(root), "-q", "all"], capture_output=True,
                       env=_user_env())
    return r.returncode == 0


def run(out: Path, work: Path, jobs: str | None) -> dict:
    """Run the three edits and the clean build (module card); write ``out``."""
    make_args = ["all"] + ([f"-j{jobs}"] if jobs else [])
    rec: dict = {"make_jobs": jobs or "Makefile default",
                 "load_average_1_5_15_before": list(os.getloadavg())}
    edited = scratch_copy(work / "edited", with_results=True)
    if not _up_to_date(edited):
        raise ResultError("results/ is not up to date with the sources: run `make all` first")
    for name, (rel, old, new, what) in EDITS.items():
        rec[f"iterate_{name}_reference_s"] = reference_s()
        replace_once(edited / rel, old, new)
        print(f"[iterate] {name}: {rel}: {what}", flush=True)
        m = timed_make(edited, *make_args, log=work / f"{name}.log")
        if not _up_to_date(edited):
            raise ResultError(f"after the {name} edit make is not up to date")
        rec[f"iterate_{name}_edit"] = f"{rel}: {what}"
        rec[f"iterate_{name}_wall_s"] = m["wall_s"]
        rec[f"iterate_{name}_peak_rss_gb"] = m["peak_rss_gb"]
        rec[f"iterate_{name}_files_written"] = m["written"]
        print(f"[iterate] {name}: {m['wall_s']:.1f} s, {m['peak_rss_gb']:.2f} GB", flush=True)
    clean = scratch_copy(work / "clean", with_results=False)
    print("[iterate] make all from a clean copy", flush=True)
    rec["make_all_reference_s"] = reference_s()
    m = timed_make(clean, *make_args, log=work / "make_all.log")
    rec["make_all_wall_s"] = m["wall_s"]
    rec["make_all_peak_rss_gb"] = m["peak_rss_gb"]
    rec["make_all_files_written"] = m["written"]
    rec["load_average_1_5_15_after"] = list(os.getloadavg())
    write_json(out, rec, provenance([], {"edits": {k: list(v) for k, v in EDITS.items()},
                                         "jobs": jobs}))
    return rec


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``report iterate``."""
    parser.add_argument("--out", required=True, help="results/bench/iterate.json")
    parser.add_argument("--jobs", default=None,
                        help="make -j for every build (default: the Makefile's own)")
    parser.add_argument("--keep", action="store_true", help="keep the scratch copies")


def main(args: argparse.Namespace) -> None:
    """Run ``report iterate``."""
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    work = Path(tempfile.mkdtemp(prefix="iterate_", dir=out.parent))
    try:
        run(out, work, args.jobs)
    except BaseException:
        print(f"[iterate] the scratch copies and make logs are kept in {work}", file=sys.stderr)
        raise
    if not args.keep:
        shutil.rmtree(work, ignore_errors=True)
