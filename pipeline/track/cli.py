"""Actions of the track stage (``python -m pipeline track <action>``)."""

ACTIONS = {
    "run": ("pipeline.track.run", "section, track receptances, their state space (results only)"),
    "bench": ("pipeline.track.bench", "wall times of the track stage, finite vs periodic solver"),
    "fig01": ("pipeline.track.fig01_rail_section",
              "Fig 1: the UIC60 section, its head/web/foot regions and dimensions"),
    "fig11": ("pipeline.track.fig11_track_mobility",
              "Fig 11: track point mobility, its state-space fit and decay rates"),
}
