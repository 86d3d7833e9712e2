"""Report sections: what a design iteration costs, and what ``make verify`` checks.

``cost_lines(results)`` tabulates ``results/bench/iterate.json`` (pipeline.report.iterate,
``make bench``) when it exists: per edit the rebuild's wall time and peak memory beside
the goal, and ``make all`` from a clean copy; it says when the record is absent. The
goals are the project's design-iteration targets on a 2-core, 24 GB machine.
``verify_lines()`` says what ``make verify`` checks and where its verdicts are.
"""

from __future__ import annotations

from pathlib import Path

from pipeline.core.io import read_json

#: (key prefix, what is edited and rebuilt, goal wall time s, goal peak GB or None)
ROWS = (
    ("iterate_shunt", "one scenario's resistance -> its transients, SPL, comparison, report",
     30.0, None),
    ("iterate_patch", "a patch dimension -> K², shunts, every scenario and after", 90.0, None),
    ("iterate_wheel", "a wheel dimension -> meshes, modes and everything downstream",
     180.0, None),
    ("make_all", "`make all` from a copy without results (environment excepted)", 360.0, 4.0),
)


def cost_lines(results: Path) -> list[str]:
    """Return the iteration-cost section (module card)."""
    lines = ["## What an iteration costs", ""]
    path = results / "bench" / "iterate.json"
    if not path.exists():
        return lines + ["Not measured yet: `make iterate` (part of `make bench`) writes "
                        "`results/bench/iterate.json` (and then this section).", ""]
    rec = read_json(path)
    load = ", ".join(f"{x:.2f}" for x in rec["load_average_1_5_15_before"])
    lines += [f"Measured by `make iterate` (`pipeline/report/iterate.py`) at "
              f"{rec['_provenance']['time_utc']}, make jobs: {rec['make_jobs']}, load average "
              f"before (1, 5, 15 min): {load}. Each edit is applied to a scratch copy after "
              "the previous one and followed by `make all`. The reference workload (50 "
              "eigenvalue problems of 300 states on one core, timed before each step) says "
              "how fast the shared machine was then: compare runs at similar references.", "",
              "| edit | rebuilds | wall (s) | goal (s) | peak memory (GB) | result files written "
              "| reference workload before (s) |",
              "|---|---|---|---|---|---|---|"]
    for key, what, goal_s, goal_gb in ROWS:
        edit = rec.get(f"{key}_edit", "")
        gb = f"{rec[f'{key}_peak_rss_gb']:.2f}" + (f" (goal {goal_gb:g})" if goal_gb else "")
        lines.append(f"| {key.replace('iterate_', '')}{(': ' + edit) if edit else ''} | "
                     f"{what} | {rec[f'{key}_wall_s']:.0f} | {goal_s:.0f} | {gb} | "
                     f"{rec[f'{key}_files_written']} | {_ref(rec, key)} |")
    return lines + [""]


def _ref(rec: dict, key: str) -> str:
    v = rec.get(f"{key}_reference_s")
    return "-" if v is None else f"{v:.2f}"


def verify_lines() -> list[str]:
    """Return what ``make verify`` checks (its results are not part of this report)."""
    return ["## Verification (`make verify`)", "",
            "Two independent checks are not part of `make all`: the full 3D wheel (P2 "
            "tetrahedra) against the axisymmetric model, every classified mode below 6 kHz "
            "within 0.5 %, free and hub-clamped; and the full-FE shunted receptance against "
            "the reduced piezo model near (2,0) and (3,0), within 1 dB. `make verify` runs "
            "them and writes `results/verify/summary.json` only if both pass (else "
            "`failed.json`, and make fails); Fig 7 with the full-FE check beside it is "
            "`results/verify/figures/fig07_shunted_response.png`.", ""]
