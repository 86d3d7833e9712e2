"""The paper's values (params/paper_values.toml) and ours, looked up by ``file:key``.

``params/paper_values.toml`` lists every number the paper gives, each with its
source, the file and key of ours (a results summary, JSON, relative to the
results root, or a parameter file, TOML, relative to the repository), a
tolerance and why, and the sentence that explains a difference beyond it. The
file is a reference only: no stage reads it; the report shows each value
beside ours.

A key may hold ``{band:m_n}``: the band key of the third-octave band that holds
mode (m, n), read from the same file's ``band_hz_<m>_<n>`` (the acoustic stage
names its band levels ``spl_db_1m_band_<fc>``, with "." written "p").
"""

from __future__ import annotations

import re
import tomllib
from pathlib import Path
from typing import Any

from pipeline.core.errors import ParameterError
from pipeline.core.io import read_json
from pipeline.core.params import flatten

NEED = ("name", "paper", "ours", "unit", "where", "rtol", "why_tol", "note")


def load_paper_values(path: str | Path) -> list[dict[str, Any]]:
    """Read and check params/paper_values.toml (every entry complete)."""
    with open(path, "rb") as f:
        tree = tomllib.load(f)
    rows = tree.get("value", [])
    for i, r in enumerate(rows):
        for k in NEED:
            if k not in r:
                raise ParameterError(f"{path}: value {i + 1} ({r.get('name', '?')}): missing {k!r}")
        if ":" not in r["ours"]:
            raise ParameterError(f"{path}: value {i + 1}: ours = {r['ours']!r} is not 'file:key'")
    return rows


def paper_row(rows: list[dict[str, Any]], ref: str) -> dict[str, Any] | None:
    """Return the paper value whose ``ours`` is ``ref`` (None if the file has none)."""
    return next((r for r in rows if r["ours"] == ref), None)


def lookup(results: Path, ref: str) -> float | None:
    """Our value for ``file:key``: a results summary (JSON) or a parameter file (TOML)."""
    fname, key = ref.split(":", 1)
    p = results / fname if not fname.startswith(("params/", "geometry/")) else Path(fname)
    if not p.exists():
        return None
    if p.suffix == ".toml":
        with open(p, "rb") as f:
            data = flatten(tomllib.load(f))
    else:
        data = read_json(p)
    tok = re.search(r"\{band:(\d+_\d+)\}", key)
    if tok:
        fc = data.get(f"band_hz_{tok.group(1)}")
        if not isinstance(fc, (int, float)):
            return None
        key = key.replace(tok.group(0), f"{fc:g}".replace(".", "p"))
    v = data.get(key)
    return float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else None
