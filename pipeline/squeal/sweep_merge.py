"""Action ``squeal sweep-merge``: one study's table from its per-scenario parts.

Make runs a study one scenario at a time (``results/sweep/<study>/<s>.csv``,
``squeal sweep`` with one scenario), so that editing a scenario recomputes only
its points. This action concatenates the parts in the order given, numbers the
points 0, 1, ... in that order (the numbering of the study run on all scenarios
at once, whose grid is scenario-major: pipeline.squeal.sweep.grid), and writes
the study's CSV and JSON record (pipeline.squeal.sweep_table.write_outputs). Every
part must come from the same study settings (study, axes, operating point,
executor aside); a part whose record disagrees, or whose CSV does not match
the checksum in its record, is a one-line error.
"""

from __future__ import annotations

import argparse
import hashlib
from pathlib import Path

from pipeline.core.errors import ResultError
from pipeline.core.io import provenance, read_json
from pipeline.squeal.sweep_table import read_results, write_outputs


def merge(parts: list[str | Path], output: str | Path) -> Path:
    """Concatenate the part tables into ``output`` (module card)."""
    parts = [Path(p) for p in parts]
    if not parts:
        raise ResultError("sweep-merge: no part given")
    settings = []
    for p in parts:
        rec = read_json(p.with_suffix(".json"))
        if hashlib.sha256(p.read_bytes()).hexdigest() != rec["csv_sha256"]:
            raise ResultError(f"{p}: does not match the checksum in its record; rebuild it")
        settings.append({k: v for k, v in rec["_provenance"]["params"].items() if k != "executor"})
    for p, s in zip(parts[1:], settings[1:], strict=True):
        if s != settings[0]:
            raise ResultError(f"sweep-merge: {p} was computed with other study settings than "
                              f"{parts[0]}; rebuild it")
    results = []
    for p in parts:
        for r in read_results(p):
            results.append({**r, "index": len(results)})
    prov = provenance(parts, {**settings[0], "executor": "per-scenario parts",
                              "parts": [p.stem for p in parts]})
    return write_outputs(results, output, prov)


def add_arguments(ap: argparse.ArgumentParser) -> None:
    """Options of ``python -m pipeline squeal sweep-merge``."""
    ap.add_argument("--parts", nargs="+", required=True,
                    help="the part tables, in order (results/sweep/<study>/<s>.csv)")
    ap.add_argument("--out", required=True, help="the study's table (results/sweep/<study>.csv)")


def main(a: argparse.Namespace) -> None:
    """Merge the parts and write the study's table."""
    merge(a.parts, a.out)
