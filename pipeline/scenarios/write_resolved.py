"""Action ``python -m pipeline scenarios resolve``: a scenario file -> its resolved circuits.

Card
----
Reads ``params/scenarios/<name>.toml`` (``pipeline.scenarios.schema``) and, for a
shunted scenario, the piezo stage's ``summary.json`` (the shunt design) and
``coupling.npz`` (the reduced model, for this scenario's own added damping);
writes ``results/scenarios/<name>.json``: per circuit R (Ω, "inf" = open) and
L (H), the circuit angles, ``zeta_added_<m>_<n>`` (the paper's method, clipped at
0) and ``zeta_added_raw_<m>_<n>``, and where the added damping came from
(``pipeline.scenarios.resolve``).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from pipeline.core.io import provenance, read_json, read_npz, write_json
from pipeline.scenarios.resolve import resolve
from pipeline.scenarios.schema import load


def write(scenario: str | Path, piezo_summary: str | Path | None, output: str | Path,
          coupling_npz: str | Path | None = None) -> Path:
    """Resolve a scenario file and write ``results/scenarios/<name>.json``."""
    sc = load(scenario)
    piezo = coupling = None
    inputs = [scenario]
    if piezo_summary is not None:
        piezo = read_json(piezo_summary)
        inputs.append(piezo_summary)
    if coupling_npz is not None:
        coupling, _ = read_npz(coupling_npz)
        inputs.append(coupling_npz)
    res = resolve(sc, piezo, coupling)
    out = res.to_json()
    source = "none"
    if res.zeta_added:
        source = ("reduced piezo model with this scenario's circuits" if coupling is not None
                  else "results/piezo/summary.json case keys")
    out["added_damping_source"] = source
    return write_json(output, out, provenance(inputs, {"scenario": sc.name}))


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Options of ``python -m pipeline scenarios resolve``."""
    p.add_argument("--scenario", required=True, help="params/scenarios/<name>.toml")
    p.add_argument("--piezo", default=None, help="results/piezo/summary.json (shunt design)")
    p.add_argument("--coupling", default=None,
                   help="results/piezo/coupling.npz: compute this scenario's added damping")
    p.add_argument("--out", required=True, help="the resolved scenario to write (JSON file)")


def main(args: argparse.Namespace) -> None:
    """Resolve one scenario file."""
    write(args.scenario, args.piezo, args.out, args.coupling)
