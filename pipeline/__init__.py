"""wheelsqueal: railway wheel squeal with piezoelectric shunt damping.

Stages (one module each, each with ``main(...)`` and a command line
``python -m pipeline.<stage>``):

======================  =====================================================
``pipeline.modal.mesh``       gmsh meshes of the wheel(set) section and solid
``pipeline.modal.axisym``      bare-wheel modes (axisymmetric harmonic and 3D)
``pipeline.piezo.stage``      piezo-elastic short/open circuit modes, K_ij, shunts
``pipeline.track.stage``      UIC60 section properties, track receptance, state space
``pipeline.squeal.stage``     contact law and the transient squeal integrator
``pipeline.acoustic.stage``   Rayleigh integral, SPL spectra and maps
``pipeline.report.stage``     figures and the paper-vs-ours report
======================  =====================================================

Shared pieces: ``pipeline.core.io`` (atomic results with provenance),
``pipeline.core.params`` (validated parameter files), ``pipeline.core.materials``,
``pipeline.core.forms`` (weak forms), ``pipeline.core.progress``, ``pipeline.core.contracts``
(file layouts and the coordinate frame every stage shares).
"""

__version__ = "0.1.0"
