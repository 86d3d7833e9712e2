# Stage piezo (paper §2.6, §3, eq 13-17, Tables 5-8, Figs 5/12, 7, 8): the wheel with
# 2 x 15 PZT patches, short/open-circuit modes, K_ij^2, C^S, Theta, shunt design,
# shunted receptances of the reduced model and added damping. The full-FE shunted
# receptance that checks the reduced model (one factorisation per harmonic and
# frequency, several times the cost of the stage) is a verification: `make verify`
# (mk/verify.mk) runs the same stage with it.
#
# `piezo run` writes coupling.npz (pipeline/core/contracts.py), response.npz, tables.json
# and summary.json; Figs 7, 8 and 12 are their own actions reading those files.
# PIEZO_H is the member of the mesh-size family of params/piezo_mesh.toml (every size
# times PIEZO_H; production value from `make convergence`: from PIEZO_H on, each
# refinement changes K^2 by < 2 %). The stage solves the cyclic sector of one patch
# pair harmonic by harmonic (exact for the 15 identical pairs; --full-ring for the
# whole ring), the very mesh of the convergence study's member PIEZO_H.

PIEZO_H     ?= 1.0
PIEZO_MODES ?= 5
PIEZO_PARAMS := geometry/wheel.toml params/piezo.toml params/piezo_mesh.toml params/paper_values.toml
PIEZO_MODEL  := --wheel geometry/wheel.toml --piezo params/piezo.toml --mesh params/piezo_mesh.toml \
                --h-scale $(PIEZO_H) --modes-per-harmonic $(PIEZO_MODES)
PIEZO_FIGS  := $(FIG)/fig12_patch_layout.png $(FIG)/fig07_shunted_response.png $(FIG)/fig08_half_power.png
PIEZO_OUT   := $(R)/piezo/coupling.npz $(R)/piezo/response.npz $(R)/piezo/tables.json \
               $(R)/piezo/summary.json

# (the members of a grouped rule are listed for .PRECIOUS, see the Makefile)
GROUPED += $(PIEZO_OUT)
$(PIEZO_OUT) &: $(PIEZO_PARAMS) $(SRC.piezo.run) | $(ENV)
	nice $(PIPE) piezo run $(PIEZO_MODEL) --full-fe-points 0 --out $(R)/piezo/coupling.npz

$(FIG)/fig07_shunted_response.png: $(R)/piezo/response.npz $(R)/piezo/tables.json $(SRC.piezo.fig07) | $(ENV) ## Fig 7: shunted receptance around (2,0), (3,0)
	$(PIPE) piezo fig07 --response $(R)/piezo/response.npz --tables $(R)/piezo/tables.json --out $@

$(FIG)/fig08_half_power.png: $(R)/piezo/response.npz $(R)/piezo/tables.json $(SRC.piezo.fig08) | $(ENV) ## Fig 8: eq 17's half-power construction
	$(PIPE) piezo fig08 --response $(R)/piezo/response.npz --tables $(R)/piezo/tables.json --out $@

$(FIG)/fig12_patch_layout.png: $(R)/piezo/tables.json $(SRC.piezo.fig12) | $(ENV) ## Fig 12: the patch layout with the node lines
	$(PIPE) piezo fig12 --tables $(R)/piezo/tables.json --out $@

piezo: $(R)/piezo/summary.json $(PIEZO_FIGS) ## the piezo stage: K^2, shunts, Table 8, Figs 7, 8, 12
.PHONY: piezo

# make bench: short + open eigenproblems at the production mesh (wall time, peak RSS)
$(R)/bench/piezo.json: $(PIEZO_PARAMS) $(SRC.piezo.bench) | $(ENV) ## piezo: wall time and peak memory of the short + open solves
	nice $(PIPE_RUN) piezo bench $(PIEZO_MODEL) --work $(R)/bench/piezo_run --out $@

# make convergence: K^2 of (2,0), (3,0) under mesh refinement (family h = 2.83 ... 0.5 of
# params/piezo_mesh.toml, and the coarser members of its two check families, solved exactly
# on the cyclic sector of one patch pair; pipeline/piezo/convergence.py)
$(R)/piezo/convergence.json: geometry/wheel.toml params/piezo.toml params/piezo_mesh.toml $(SRC.piezo.convergence) | $(ENV) ## piezo: K^2 under mesh refinement
	nice $(PIPE) piezo convergence --wheel geometry/wheel.toml --piezo params/piezo.toml \
	  --mesh params/piezo_mesh.toml --production-h $(PIEZO_H) --out $@

ALL_TARGETS   += $(PIEZO_OUT) $(PIEZO_FIGS)
BENCH_TARGETS += $(R)/bench/piezo.json
CONV_TARGETS  += $(R)/piezo/convergence.json
