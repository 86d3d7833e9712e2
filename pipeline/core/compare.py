"""Compare two results trees number by number: ``python -m pipeline.core.compare REF NEW``.

Every JSON file (every numeric leaf, except provenance, timings and memory), every
NPZ file (every numeric array) and every CSV table (every cell) under REF is
compared with the file of the same relative path under NEW. Two numbers agree when
|a - b| <= rtol * scale, where scale is max(|a|, |b|) for a JSON number or a CSV
cell and the largest magnitude of the reference array for an NPZ array (so entries
that are zero up to round-off are judged on the array's own scale). Strings, labels
and booleans must be equal; keys and arrays only in NEW are additions and are not
reported. A CSV's checksum in its JSON record is not compared (its cells are), nor
are ``bench/`` (machine timings) and ``.make/`` (make's bookkeeping: the dependency
lists and the memo of unchanged inputs, pipeline.core.memo).
Prints one line per disagreement and a count; exit code 1 if any.

Used to show that a refactoring leaves every result unchanged.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import re
import sys
from pathlib import Path

import numpy as np

# provenance, and the checksum of an NPZ payload (its arrays are compared one by one, and
# an added array changes the checksum without changing any existing one)
SKIP_KEYS = ("_provenance", "__provenance__", "__payload_sha256__", "csv_sha256")
# folders of a results tree that hold no results
SKIP_DIRS = ("bench", ".make")
# keys that measure the machine, not the physics
SKIP_KEY_PARTS = ("timings", "wall_s", "wall", "peak_rss", "rss_gb", "load_average", "elapsed",
                  "cpu_s", "seconds", "timestamp", "created")
TIMING = re.compile(r"(^|_)(assemble|solve|build|full_fe)_s$")  # stage timings (s)


def _skip(key: str) -> bool:
    return key in SKIP_KEYS or any(p in key for p in SKIP_KEY_PARTS) or bool(TIMING.search(key))


def compare_json(a, b, rtol: float, where: str, out: list[str]) -> int:
    """Compare two decoded JSON values; append disagreements to out; return leaves compared."""
    if isinstance(a, dict) and isinstance(b, dict):
        n = 0
        for k in a:
            if _skip(k):
                continue
            if k not in b:
                out.append(f"{where}.{k}: missing in new")
                continue
            n += compare_json(a[k], b[k], rtol, f"{where}.{k}", out)
        return n  # keys only in new are additions, not changes
    if isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            out.append(f"{where}: length {len(a)} vs {len(b)}")
            return 1
        return sum(compare_json(x, y, rtol, f"{where}[{i}]", out)
                   for i, (x, y) in enumerate(zip(a, b, strict=True)))
    num = (int, float)
    numbers = isinstance(a, num) and isinstance(b, num)
    if numbers and not isinstance(a, bool) and not isinstance(b, bool):
        fa, fb = float(a), float(b)
        if math.isnan(fa) and math.isnan(fb):
            return 1
        if not abs(fa - fb) <= rtol * max(abs(fa), abs(fb)):
            out.append(f"{where}: {a!r} vs {b!r}")
        return 1
    if a != b:
        out.append(f"{where}: {a!r} vs {b!r}")
    return 1


def compare_npz(pa: Path, pb: Path, rtol: float, where: str, out: list[str]) -> int:
    """Compare the arrays of two NPZ files; return the number of arrays compared."""
    with np.load(pa, allow_pickle=False) as A, np.load(pb, allow_pickle=False) as B:
        n = 0
        for k in A.files:
            if _skip(k):
                continue
            if k not in B.files:
                out.append(f"{where}:{k}: missing in new")
                continue
            x, y = A[k], B[k]
            n += 1
            if x.shape != y.shape:
                out.append(f"{where}:{k}: shape {x.shape} vs {y.shape}")
            elif np.issubdtype(x.dtype, np.number) and np.issubdtype(y.dtype, np.number):
                scale = float(np.nanmax(np.abs(x))) if x.size else 0.0
                d = float(np.nanmax(np.abs(x - y))) if x.size else 0.0
                if not d <= rtol * scale or not np.array_equal(np.isnan(x), np.isnan(y)):
                    out.append(f"{where}:{k}: max |diff| {d:.3e} on scale {scale:.3e}")
            elif not np.array_equal(x, y):
                out.append(f"{where}:{k}: differs")
        return n


def compare_csv(pa: Path, pb: Path, rtol: float, where: str, out: list[str]) -> int:
    """Compare two CSV tables cell by cell (numbers to ``rtol``); return the cells compared."""
    with pa.open(newline="") as fa, pb.open(newline="") as fb:
        A, B = list(csv.reader(fa)), list(csv.reader(fb))
    if len(A) != len(B) or (A and A[0] != B[0]):
        out.append(f"{where}: {len(A)} rows vs {len(B)}, or another header")
        return 1
    n = 0
    for i, (ra, rb) in enumerate(zip(A[1:], B[1:], strict=True), start=1):
        if len(ra) != len(rb):
            out.append(f"{where}:{i}: {len(ra)} cells vs {len(rb)}")
            continue
        for name, x, y in zip(A[0], ra, rb, strict=True):
            try:
                val = (float(x), float(y))
            except ValueError:
                val = None
            n += compare_json(val[0] if val else x, val[1] if val else y, rtol,
                              f"{where}:{i}:{name}", out)
    return n


def compare_trees(ref: Path, new: Path, rtol: float) -> tuple[int, int, list[str]]:
    """Return (files compared, values compared, disagreements) of two results trees."""
    out: list[str] = []
    files = values = 0
    for pa in sorted(ref.rglob("*")):
        if (pa.suffix not in (".json", ".npz", ".csv")
                or any(d in pa.relative_to(ref).parts for d in SKIP_DIRS)):
            continue
        rel = pa.relative_to(ref)
        pb = new / rel
        if not pb.exists():
            out.append(f"{rel}: missing in new")
            continue
        files += 1
        if pa.suffix == ".json":
            values += compare_json(json.loads(pa.read_text()), json.loads(pb.read_text()), rtol,
                                   str(rel), out)
        elif pa.suffix == ".csv":
            values += compare_csv(pa, pb, rtol, str(rel), out)
        else:
            values += compare_npz(pa, pb, rtol, str(rel), out)
    return files, values, out


def main(argv: list[str] | None = None) -> int:
    """Command line; exit code 1 when any value disagrees."""
    ap = argparse.ArgumentParser(prog="python -m pipeline.core.compare",
                                 description=__doc__.split("\n")[0])
    ap.add_argument("ref", type=Path, help="the reference results folder")
    ap.add_argument("new", type=Path, help="the results folder to check")
    ap.add_argument("--rtol", type=float, default=1e-9, help="relative tolerance (default 1e-9)")
    a = ap.parse_args(argv)
    files, values, bad = compare_trees(a.ref, a.new, a.rtol)
    for line in bad:
        print(line)
    print(f"{files} files, {values} values compared at rtol {a.rtol:g}: {len(bad)} disagree")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
