"""The sweep's tidy table: one CSV row per (point, metric), and reading it back.

The CSV (pipeline.squeal.sweep writes it) has the columns ``index``, the
point's parameters (``study``, ``scenario``, ``gamma2``, ``speed_m_s``,
``detune_L``; empty where a study has no such axis), ``metric`` and ``value``.
Values are written as ``repr`` (an exact round trip), so the figures that read
the table back (:func:`read_results`) see the numbers the sweep computed.
:func:`write_outputs` writes the CSV and its JSON record (provenance and the
CSV's SHA-256).
"""

from __future__ import annotations

import csv
import hashlib
import io as _io
from pathlib import Path

from pipeline.core.io import atomic_path, write_json

PARAM_COLS = ("study", "scenario", "gamma2", "speed_m_s", "detune_L")
#: the numeric parameter columns (empty in the CSV where a study has no such axis)
NUMERIC_COLS = ("gamma2", "speed_m_s", "detune_L")


def tidy_rows(results: list[dict]) -> list[dict]:
    """One row per (point, metric): index, parameters, metric, value."""
    rows = []
    for r in results:
        params = {c: r.get(c, "") for c in PARAM_COLS}
        for k, v in r.items():
            if k in PARAM_COLS or k == "index":
                continue
            rows.append({"index": r["index"], **params, "metric": k, "value": float(v)})
    return rows


def csv_text(results: list[dict]) -> str:
    """Return the tidy table as CSV text (values as repr: exact round trip)."""
    buf = _io.StringIO()
    w = csv.DictWriter(buf, fieldnames=["index", *PARAM_COLS, "metric", "value"],
                       lineterminator="\n")
    w.writeheader()
    for row in tidy_rows(results):
        w.writerow({**row, "value": repr(row["value"])})
    return buf.getvalue()


def read_results(path: str | Path) -> list[dict]:
    """Return the sweep's points from its CSV: one dict per point (parameters, metrics)."""
    points: dict[int, dict] = {}
    with open(path, newline="") as fh:
        for row in csv.DictReader(fh):
            i = int(row["index"])
            r = points.setdefault(i, {"index": i, "study": row["study"],
                                      "scenario": row["scenario"]})
            for c in NUMERIC_COLS:
                if row[c] != "":
                    r[c] = float(row[c])
            r[row["metric"]] = float(row["value"])
    return [points[i] for i in sorted(points)]


def write_outputs(results: list[dict], output: str | Path, prov: dict) -> Path:
    """Write the CSV and its JSON record (provenance + checksum)."""
    output = Path(output)
    text = csv_text(results)
    with atomic_path(output) as tmp:
        tmp.write_text(text)
    write_json(output.with_suffix(".json"),
               {"csv": output.name, "csv_sha256": hashlib.sha256(text.encode()).hexdigest(),
                "n_points": len(results)}, prov)
    return output
