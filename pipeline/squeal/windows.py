"""Time windows of a stored transient: where its limit cycle is read.

The limit cycle is the second half of the record, [t_end/2, t_end]: long enough
after the impulse for the linear growth to have saturated in the production runs
(``summary.json`` reports the r.m.s. drift between its quarters, so a run that
is still growing is visible). The analysis (pipeline.squeal.analysis), the
sensitivity study and Fig 14a all read it here.
"""

from __future__ import annotations

import numpy as np


def limit_cycle_from(t: np.ndarray) -> float:
    """Return the start (s) of the limit-cycle window of a record with times ``t``."""
    return t[-1] / 2


def limit_cycle_mask(t: np.ndarray) -> np.ndarray:
    """Return the samples of ``t`` in the limit-cycle window."""
    return t >= limit_cycle_from(t)
