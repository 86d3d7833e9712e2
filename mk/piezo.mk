# Stage piezo (issue B, paper §2.6, §3, eq 13-17, Tables 5-8, Figs 5/12, 7, 8): the
# wheel with 2 x 15 PZT patches, short/open-circuit modes, K_ij^2, C^S, Theta, shunt
# design, shunted receptances (reduced model and full FE) and added damping.
#
# One recipe writes coupling.npz (pipeline/core/contracts.py), response.npz, tables.json,
# summary.json and Figs 7, 8, 12. PIEZO_H is the member of the mesh-size family of
# params/piezo_mesh.toml (every size times PIEZO_H; production value from
# `make convergence`: from PIEZO_H on, each refinement changes K^2 by < 2 %).
# The stage solves the cyclic sector of one patch pair harmonic by harmonic
# (pipeline/piezo/cyclic.py: exact for the 15 identical pairs; --full-ring for the
# whole ring), the very mesh of the convergence study's member PIEZO_H.

PIEZO_H     ?= 1.0
PIEZO_MODES ?= 5
PIEZO_FULL_FE_POINTS ?= 3
PIEZO_DEPS  := pipeline/piezo/stage.py pipeline/piezo/fe.py pipeline/piezo/cyclic.py \
               pipeline/piezo/material.py pipeline/piezo/shunt.py \
               pipeline/core/forms.py pipeline/core/linalg.py pipeline/modal/solid3d.py pipeline/modal/axisym.py \
               pipeline/scenarios/resolve.py geometry/patches.py geometry/wheel.py geometry/__init__.py \
               geometry/wheel.toml params/piezo.toml params/piezo_mesh.toml $(COMMON)
PIEZO_FIGS  := $(FIG)/fig12_patch_layout.png $(FIG)/fig07_shunted_response.png $(FIG)/fig08_half_power.png
PIEZO_OUT   := $(R)/piezo/coupling.npz $(R)/piezo/response.npz $(R)/piezo/tables.json \
               $(R)/piezo/summary.json

# (the members of a grouped rule are listed for .PRECIOUS, see the Makefile)
GROUPED += $(PIEZO_OUT) $(PIEZO_FIGS)
$(PIEZO_OUT) $(PIEZO_FIGS) &: $(PIEZO_DEPS) | $(ENV) ## piezo wheel: K^2, C^S, Theta, Table 7/8, Figs 7, 8, 12
	nice $(PY) -m pipeline.piezo.stage geometry/wheel.toml params/piezo.toml --mesh params/piezo_mesh.toml -o $(R)/piezo/coupling.npz \
	  --h-scale $(PIEZO_H) --modes-per-harmonic $(PIEZO_MODES) \
	  --full-fe-points $(PIEZO_FULL_FE_POINTS) --figures $(FIG)

piezo: $(R)/piezo/summary.json ## the piezo stage: K^2, shunts, Table 8, full-FE check (~8 min, 3.5 GB)
.PHONY: piezo

# make bench: short + open eigenproblems at the production mesh (wall time, peak RSS)
$(R)/bench/piezo.json: $(PIEZO_DEPS) | $(ENV) ## piezo: wall time and peak memory of the short + open solves
	nice $(PY) -m pipeline.piezo.stage geometry/wheel.toml params/piezo.toml --mesh params/piezo_mesh.toml \
	  -o $(R)/bench/piezo_run/piezo/coupling.npz --h-scale $(PIEZO_H) \
	  --modes-per-harmonic $(PIEZO_MODES) --full-fe-points 0 --figures $(R)/bench/piezo_run/figures \
	  --bench $@

# make convergence: K^2 of (2,0), (3,0) under mesh refinement (family h = 2.83 ... 0.5 of
# params/piezo_mesh.toml, solved exactly on the cyclic sector of one patch pair)
$(R)/piezo/convergence.json: pipeline/piezo/convergence.py $(PIEZO_DEPS) | $(ENV) ## piezo: K^2 under mesh refinement
	nice $(PY) -m pipeline.piezo.convergence geometry/wheel.toml params/piezo.toml --mesh params/piezo_mesh.toml \
	  --production-h $(PIEZO_H) -o $@

ALL_TARGETS   += $(PIEZO_OUT) $(PIEZO_FIGS)
BENCH_TARGETS += $(R)/bench/piezo.json
CONV_TARGETS  += $(R)/piezo/convergence.json
