"""Actions of the squeal stage (``python -m pipeline squeal <action>``)."""

ACTIONS = {
    "run": ("pipeline.squeal.run", "one squeal transient (baseline or a scenario) and its analysis"),
    "fig13": ("pipeline.squeal.fig13_velocity", "Fig 13: contact velocities of the baseline in time"),
    "fig14a": ("pipeline.squeal.fig14a_spectrum", "Fig 14a: spectrum of the wheel lateral velocity"),
    "bench": ("pipeline.squeal.bench", "production integrator vs scipy solve_ivp over one window"),
    "convergence": ("pipeline.squeal.convergence", "time-step halving and mode-count study"),
    "sensitivity": ("pipeline.squeal.sensitivity", "short transients and linear roots per model variant"),
    "fig14c": ("pipeline.squeal.fig14c_sensitivity", "Fig 14c: why the baseline squeals where it does"),
    "regimes": ("pipeline.squeal.regimes", "linear regime map: friction slope x rail model x shunt state"),
    "fig24": ("pipeline.squeal.fig24_regimes", "Fig 24: squeal regimes per rail model and shunt state"),
    "sweep": ("pipeline.squeal.sweep", "Dask parameter study: creepage x speed map, or L detuning"),
    "fig22": ("pipeline.squeal.fig22_creepage_speed", "Fig 22: squeal map over creepage and speed"),
    "fig23": ("pipeline.squeal.fig23_detuning", "Fig 23: shunt detuning robustness"),
}
