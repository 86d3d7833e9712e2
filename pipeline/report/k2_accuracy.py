"""Report section: how far the piezo stage's K² lies from its mesh limit.

``k2_lines(results)`` reads ``results/piezo/convergence.json`` (``make convergence``,
pipeline.piezo.convergence) when it exists. Per family solved there (the size family
of the stage's own mesh, the edge-graded and the similar check families, the stage's
member with only its bonded-face edges refined) it tabulates each member's unknowns per
sector and K² of (2,0) and (3,0), then how far the stage's K² lies from the finest
member of each. K² falls as the mesh near the patches is refined, so a positive
deviation bounds the stage's error from below. Without the record the section says so.
Either way it says why the stage's K² is not the converged value and what that means
for the shunt damping: the added damping of an RL shunt tuned by eq 15 grows as √K²
(the peak of the single-mode receptance, pipeline.piezo.shunt; Hagood & von Flotow,
J. Sound Vib. 146 (1991) 243-268), so it is optimistic by about half the K² error.
"""

from __future__ import annotations

from pathlib import Path

from pipeline.core.io import read_json

#: (key in convergence.json, the family's description, key of the production deviation)
FAMILIES = (
    (None, "the stage's size family (every size times h)", None),
    ("graded_check", "edges graded toward the bonded faces", "graded_finest"),
    ("similar_check", "every size near the patches refined together", "similar_finest"),
    ("edge_refinement", "the stage's member, only its bonded-face edges refined",
     "finest_edges"),
)

WHY = ("The stage's K² is not the converged value: the patches' bonded-face edges are "
       "steel/PZT corners with a singular strain and charge field, and K² keeps falling as "
       "the sizes near the patches are refined. The stage's mesh is chosen for the time of a "
       "design iteration. The added damping of a tuned RL shunt grows as √K² "
       "(`pipeline/piezo/shunt.py`), so it is optimistic by about half the K² error; the "
       "error is about the same in (2,0) and (3,0), so comparisons between shunts move "
       "less. The README section 'How converged K² is' gives members finer than "
       "`make convergence` solves.")


def k2_lines(results: Path) -> list[str]:
    """Return the K² accuracy section (module card)."""
    lines = ["## How converged K² is", "", WHY, ""]
    path = results / "piezo" / "convergence.json"
    if not path.exists():
        return lines + ["Not measured in this tree: `make convergence` writes "
                        "`results/piezo/convergence.json` (and then the table here).", ""]
    rec = read_json(path)
    lines += [f"From `results/piezo/convergence.json` ({rec['_provenance']['time_utc']}), "
              "K² × 10³ on the stage's cyclic sector:", "",
              "| family | member | unknowns per sector | (2,0) | (3,0) |", "|---|---|---|---|---|"]
    for key, what, _ in FAMILIES:
        fam = rec if key is None else rec.get(key)
        if not fam:
            continue
        edges = key == "edge_refinement"
        for i, row in enumerate(fam["rows"]):
            member = (f"edges {fam['edge_sizes_m'][i] * row['h_scale'] * 1e3:g} mm" if edges
                      else f"h = {row['h_scale']:g}")
            lines.append(f"| {what} | {member} | {row['n_dof_u_sector']:,} | "
                         f"{row['K2_2_0'] * 1e3:.4f} | {row['K2_3_0'] * 1e3:.4f} |")
    prod = rec.get("production")
    if prod:
        lines += ["", f"The stage's member (h = {prod['h_scale']:g}, "
                      f"{prod['n_dof_u_sector']:,} unknowns per sector) against the finest "
                      "member of each check:", ""]
        for _, what, dev in FAMILIES:
            if dev is None or f"production_rel_dev_from_{dev}_K2_2_0" not in rec:
                continue
            d2, d3 = (rec[f"production_rel_dev_from_{dev}_K2_{m}_0"] for m in (2, 3))
            lines.append(f"- {what}: K² of (2,0) {_signed(d2)}, of (3,0) {_signed(d3)}")
    return lines + [""]


def _signed(d: float) -> str:
    return f"{abs(d) * 100:.1f} % {'above' if d > 0 else 'below'} it"
