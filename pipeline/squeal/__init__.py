"""The squeal stage: contact, transient squeal model, regimes, sweeps, Figs 13, 14a, 14c, 22-24.

The wheel/rail contact, the transient squeal model (paper Fig 4), its linear
stability, the regime map and the parameter sweeps.

Modules by role: model and inputs (``contact``, ``operating_point``, ``model``,
``inputs``), solve (``kernel``, ``integrator``, ``linear``, ``limit_cycle``),
analysis (``analysis``), studies (``bench``, ``convergence``, ``sensitivity``,
``regimes``, ``sweep``, ``sweep_table``), actions (``run`` and the studies; ``cli``
lists them) and figures (``fig13_velocity``, ``fig14a_spectrum``,
``fig14c_sensitivity``, ``fig22_creepage_speed``, ``fig23_detuning``,
``fig24_regimes``).
"""
