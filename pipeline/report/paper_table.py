"""The paper's numbers beside ours: each value of params/paper_values.toml with our value.

Numbers that depend on the operating case (``CASE_DEPENDENT`` results) are the
paper case's (``results/paper_case``, the case that carries the paper's
figures), with the as-printed value beside them. The relative difference
(ours − paper)/|paper| is judged against the value's tolerance; beyond it the
verdict carries the value's explanation. Rows with a tolerance of zero are
inputs (the paper's data as our parameter files hold them) and are listed apart.
Output: the rows and their Markdown lines.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from pipeline.report.cases import case_root
from pipeline.report.values import lookup

#: result folders whose numbers depend on the operating case (pipeline.squeal.operating_point)
CASE_DEPENDENT = ("squeal/", "acoustic/", "scenarios/summary.json", "squeal_coupled/",
                  "acoustic_coupled/", "sweep/")
INPUT_RTOL = 1e-6  # a tolerance at or below this marks an input, shown as "exact"


def compare_rows(rows: list[dict[str, Any]], results: Path) -> list[dict[str, Any]]:
    """Each paper value beside ours: relative difference and the verdict."""
    out = []
    for r in rows:
        dependent = r["ours"].startswith(CASE_DEPENDENT)
        ours = lookup(case_root(results, "paper_case") if dependent else results, r["ours"])
        printed = lookup(results, r["ours"]) if dependent else None
        rel = None if ours is None else (ours - r["paper"]) / abs(r["paper"])
        if ours is None:
            verdict = "not computed yet"
        elif abs(rel) <= r["rtol"]:
            verdict = "agrees"
        else:
            verdict = "differs: " + r["note"]
        out.append({**r, "value_ours": ours, "value_as_printed": printed, "rel_diff": rel,
                    "verdict": verdict})
    return out


def fmt(v: float | None) -> str:
    """Format a number for a table cell (4 significant digits, "—" if missing)."""
    if v is None:
        return "—"
    return f"{v:.4g}"


def _row(r: dict[str, Any]) -> str:
    rel = "—" if r["rel_diff"] is None else f"{100 * r['rel_diff']:+.1f} %"
    tol = f"{100 * r['rtol']:.0f} %" if r["rtol"] > INPUT_RTOL else "exact"
    return (f"| {r['name']} | {fmt(r['paper'])} | {fmt(r['value_ours'])} | "
            f"{fmt(r['value_as_printed'])} | "
            f"{r['unit']} | {rel} | {tol} | {r['verdict']} | "
            f"{r['where']} | `{r['ours']}` |")


def table_lines(rows: list[dict[str, Any]]) -> list[str]:
    """Return the section "The paper's numbers beside ours" (Markdown lines)."""
    lines = ["## The paper's numbers beside ours", "",
             "Paper values are references from `params/paper_values.toml`; ours are read from the "
             "stage summaries (or parameter files) named in the last column: for squeal, sound "
             "and shunt results those of the paper case (`results/paper_case/`), with the "
             "as-printed case's beside them. "
             "'rel. diff.' = (ours − paper)/|paper|; beyond the tolerance the verdict says why.",
             ""]
    head = ["| quantity | paper | ours | as printed | unit | rel. diff. | tol. | verdict "
            "| source (paper) | ours from |", "|---|---|---|---|---|---|---|---|---|---|"]
    results_rows = [r for r in rows if r["rtol"] > INPUT_RTOL]
    input_rows = [r for r in rows if r["rtol"] <= INPUT_RTOL]
    for title, group in (("### Results", results_rows),
                         ("### Inputs: the paper's data as our parameter files hold them",
                          input_rows)):
        if not group:
            continue
        lines += [title, "", *head, *(_row(r) for r in group), ""]
    n_ok = sum(r["verdict"] == "agrees" for r in rows)
    n_miss = sum(r["value_ours"] is None for r in rows)
    lines += ["", f"{n_ok} of {len(rows)} agree within tolerance; {n_miss} not computed yet.", "",
              "Tolerances and why:", ""]
    lines += [f"- {r['name']}: {100 * r['rtol']:.0f} %: {r['why_tol']}" for r in results_rows]
    return lines
