"""wheelsqueal: railway wheel squeal with piezoelectric shunt damping.

One package per stage, in the order of the DAG (a stage imports only the ones
before it): ``pipeline.modal`` (meshes, bare-wheel modes, the 3D check),
``pipeline.piezo`` (piezo-elastic modes, K_ij, shunt design),
``pipeline.scenarios`` (shunt scenarios, wheel + circuits), ``pipeline.track``
(UIC60 section, track receptance), ``pipeline.squeal`` (contact, transient,
regimes, sweeps), ``pipeline.acoustic`` (Rayleigh radiation, SPL),
``pipeline.report`` (scenario comparison, the report); shared pieces in
``pipeline.core``. The command line: ``python -m pipeline <stage> <action>``.
See docs/architecture.md.
"""

__version__ = "0.1.0"
