"""The modal stage: meshes of the wheel(set), its modes (axisymmetric and 3D), Figs 0, 9, 10.

Model: axisym_model (section mesh, operators, axis conditions), solid_model
(3D P2 tetrahedra). Solve: axisym_solve, solid3d (a 3D case and its
comparison with the axisymmetric model). Labels and damping: classify,
harmonics, damping (eq 1). Studies: convergence_axisym, convergence_3d,
calibrate, bench, bench_tasks (with axisym_study, richardson, knobs).
Outputs: axisym_outputs, run, solid3d_run, mesh, mesh_summary. Figures:
fig00_wheel_section, fig09_axial_modes, fig10_mobility, fig_conv_axisym
(with modeset). Actions: cli.
"""
