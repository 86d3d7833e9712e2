"""Actions of the report stage (``python -m pipeline report <action>``)."""

ACTIONS = {
    "compare": ("pipeline.report.compare",
                "the scenario comparison's numbers: <root>/scenarios/summary.json"),
    "fig16": ("pipeline.report.fig16", "Fig 16: RL shunts tuned to one mode, SPL and velocity"),
    "fig17": ("pipeline.report.fig17", "Fig 17: RL shunts tuned to one mode, velocity spectra"),
    "fig18": ("pipeline.report.fig18", "Fig 18: R and multimode RL shunts, SPL and velocity"),
    "fig19": ("pipeline.report.fig19", "Fig 19: R and multimode RL shunts, velocity spectra"),
    "fig21": ("pipeline.report.fig21", "Fig 21: the circuits as states against added damping"),
    "iterate": ("pipeline.report.iterate",
                "what a design iteration costs: edit -> make all, timed on a scratch copy"),
    "report": ("pipeline.report.report", "report.md and the self-contained report.html"),
    "verify": ("pipeline.report.verify",
               "verdicts of make verify: the 3D modal check and the full-FE piezo check"),
}
