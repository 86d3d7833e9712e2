# Stage modal3d: the full 3D P2-tetrahedra model of the free and the
# hub-clamped wheel, classified with the axisymmetric model's classifier and
# compared with it mode by mode; its h-convergence; the benchmark.
# The 3D solves take minutes and several GB (hundreds of thousands of DOF), and no figure
# or table of `make all` reads them: they are a verification, run by `make verify`
# (mk/verify.mk), which `make test` exercises on a coarse mesh.

# The production 3D mesh is results/mesh/wheel_solid.msh (mk/mesh.mk), with the
# [mesh] solid_* sizes of geometry/wheel.toml: chosen from `make convergence`
# (results/modal/convergence_3d.json) and the 0.5 % agreement with the axisymmetric model.
# Uniform 3D element size of the benchmark mesh (m): 0.02 gives about 160k DOF.
BENCH3D_H     ?= 0.02
# SuperLU is timed on a coarser uniform mesh: its factor at 160k DOF needs several
# times PARDISO's memory, too much beside the other jobs on a shared machine;
# PARDISO is timed on both meshes.
BENCH3D_SUPERLU_H ?= 0.03
# Highest frequency of the 3D check (Hz); the coarse test of `make verify` lowers it.
MODAL3D_FMAX  ?= 6000
MODAL3D_IN    := $(R)/mesh/wheel_solid.msh $(R)/mesh/wheel_section.msh params/materials.toml
MODAL3D_OUT   := $(R)/modal/modes_3d.npz $(R)/modal/modes_3d_clamped.npz $(R)/modal/modes_3d.vtu \
                 $(R)/modal/compare_axisym_3d.json $(R)/modal3d/summary.json

# (the members of a grouped rule are listed for .PRECIOUS, see the Makefile)
GROUPED += $(MODAL3D_OUT)
$(MODAL3D_OUT) &: $(MODAL3D_IN) $(SRC.modal.solid3d) | $(ENV)
	nice $(PIPE) modal solid3d --mesh $(R)/mesh/wheel_solid.msh \
	  --section $(R)/mesh/wheel_section.msh --out $(R)/modal/modes_3d.npz \
	  --vtu $(R)/modal/modes_3d.vtu --json $(R)/modal/compare_axisym_3d.json --fmax-hz $(MODAL3D_FMAX)

modal3d: $(MODAL3D_OUT) ## 3D free/clamped wheel modes to 6 kHz, ParaView file, 3D-vs-axisymmetric table (minutes, several GB of memory)
.PHONY: modal3d

# h- and p-refinement (P2, P1) of (2,0), (3,0), (4,0), (0,1), (1,1) of the free 3D wheel: the
# production builder with every size scaled (h = 1.6, 1.26, 1 x solid_size_m; the finest is
# the production mesh). Meshes are built in a temp dir.
CONV3D_SIZES ?= 0.056 0.0441 0.035
$(R)/modal/convergence_3d.json: geometry/wheel.toml $(R)/mesh/wheel_section.msh params/materials.toml \
  $(SRC.modal.convergence3d) | $(ENV) ## modal3d: 3D h-convergence study
	nice $(PIPE) modal convergence3d --geometry geometry/wheel.toml \
	  --sizes $(CONV3D_SIZES) --section $(R)/mesh/wheel_section.msh --out $@

# Timings and peak memory: axisymmetric wheelset, 3D wheel with PARDISO and SuperLU
$(R)/bench/modal.json: geometry/wheel.toml $(R)/mesh/wheelset_section.msh params/materials.toml \
  $(SRC.modal.bench) $(SRC.modal.bench-worker) | $(ENV) ## modal: wall time and peak memory, PARDISO vs SuperLU
	nice $(PIPE_RUN) modal bench --geometry geometry/wheel.toml \
	  --wheelset-section $(R)/mesh/wheelset_section.msh --h $(BENCH3D_H) \
	  --superlu-h $(BENCH3D_SUPERLU_H) --out $@

VERIFY_TARGETS += $(MODAL3D_OUT)
CONV_TARGETS  += $(R)/modal/convergence_3d.json
BENCH_TARGETS += $(R)/bench/modal.json
