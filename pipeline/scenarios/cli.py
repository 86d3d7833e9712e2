"""Actions of the scenarios stage (``python -m pipeline scenarios <action>``)."""

ACTIONS = {
    "resolve": ("pipeline.scenarios.write_resolved",
                "scenario file -> per-circuit R, L and its added damping (JSON)"),
    "damp": ("pipeline.scenarios.damped_modes",
             "modes.npz with a scenario's added damping (the paper's method)"),
    "coupled": ("pipeline.scenarios.write_coupled",
                "wheel + shunt circuits as one state space (NPZ, summary beside it)"),
}
