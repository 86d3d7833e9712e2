"""Actions of the modal stage (``python -m pipeline modal <action>``)."""

ACTIONS = {
    "mesh": ("pipeline.modal.mesh", "one wheel(set) mesh (.msh) and its measured record (.json)"),
    "mesh-summary": ("pipeline.modal.mesh_summary", "the mesh records merged into summary.json"),
    "fig00": ("pipeline.modal.fig00_wheel_section", "Fig 0: the wheel section and its named faces"),
    "run": ("pipeline.modal.run", "axisymmetric modes: free wheelset, free and clamped wheel"),
    "fig09": ("pipeline.modal.fig09_axial_modes", "Fig 9: the axial modes (m, 0) of wheel 1"),
    "fig10": ("pipeline.modal.fig10_mobility", "Fig 10: contact-point mobility of the wheelset"),
    "convergence": ("pipeline.modal.convergence_axisym", "axisymmetric h/p convergence study"),
    "fig-conv-axisym": ("pipeline.modal.fig_conv_axisym", "figure of the axisymmetric convergence"),
    "calibrate": ("pipeline.modal.calibrate", "REWRITES geometry/wheel.toml: tune (2,0), (3,0)"),
    "solid3d": ("pipeline.modal.solid3d_run", "3D free/clamped wheel modes vs the axisymmetric"),
    "convergence3d": ("pipeline.modal.convergence_3d", "3D h/p convergence of the free wheel"),
    "bench": ("pipeline.modal.bench", "wall time and peak memory, PARDISO vs SuperLU"),
    "bench-worker": ("pipeline.modal.bench_tasks", "one benchmark task in its own process"),
}
