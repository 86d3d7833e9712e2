"""Actions of the piezo stage (``python -m pipeline piezo <action>``)."""

ACTIONS = {
    "run": ("pipeline.piezo.run", "K², C^S, Θ, shunt design, Tables 7/8, full-FE check"),
    "bench": ("pipeline.piezo.bench", "wall time and peak memory of the short + open solves"),
    "convergence": ("pipeline.piezo.convergence", "K² of (2,0), (3,0) under mesh refinement"),
    "fig07": ("pipeline.piezo.fig07_shunted_response",
              "Fig 7: shunted lateral receptance at the contact around (2,0) and (3,0)"),
    "fig08": ("pipeline.piezo.fig08_half_power", "Fig 8: eq 17's half-power construction"),
    "fig12": ("pipeline.piezo.fig12_patch_layout",
              "Fig 12: the patch layout on both rim faces with the node lines"),
}
