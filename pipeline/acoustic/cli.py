"""Actions of the acoustic stage (``python -m pipeline acoustic <action>``)."""

ACTIONS = {
    "run": ("pipeline.acoustic.run", "SPL at the 1 m point, SPL maps and summary of one response"),
    "compare": ("pipeline.acoustic.compare", "SPL reduction maps of two responses (Fig 20's data)"),
    "bench": ("pipeline.acoustic.bench", "wall times of the maps and the 1 m spectrum"),
    "convergence": ("pipeline.acoustic.convergence",
                    "piston error against panel size, observed order"),
    "fig14b": ("pipeline.acoustic.fig14b", "Fig 14b: third-octave SPL at the 1 m point"),
    "fig15": ("pipeline.acoustic.fig15", "Fig 15: SPL maps, near and far plane at two times"),
    "fig20": ("pipeline.acoustic.fig20", "Fig 20: SPL reduction maps, without minus with shunts"),
}
