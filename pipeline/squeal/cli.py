"""Actions of the squeal stage (``python -m pipeline squeal <action>``)."""

ACTIONS = {
    "fig24": ("pipeline.squeal.fig24_regimes", "Fig 24: squeal regimes per rail model and shunt state"),
}
