# Per operating case, the squeal stage: the baseline transient (Figs 13, 14a), the scenario
# transients (added damping; circuits as states) and the sweeps (Figs 22, 23).
#
# $(1) results root of the operating case, $(2) extra arguments of the squeal and sweep
# commands, $(3) figure-name suffix, $(4) extra prerequisites (the case file); evaluated
# once per case by mk/cases/chain.mk.
define CASE_SQUEAL
# (the members of each grouped rule are listed for .PRECIOUS, see the Makefile)
GROUPED += $(1)/squeal/baseline/response.npz $(1)/squeal/baseline/summary.json \
  $(1)/squeal/baseline/linear.json $(1)/squeal/summary.json $(FIG)/fig13_velocity_time$(3).png \
  $(FIG)/fig14a_velocity_spectrum$(3).png

# baseline transient, its linear analysis, the stage summary, Figs 13 and 14a
$(1)/squeal/baseline/response.npz $(1)/squeal/baseline/summary.json $(1)/squeal/baseline/linear.json \
  $(1)/squeal/summary.json $(FIG)/fig13_velocity_time$(3).png $(FIG)/fig14a_velocity_spectrum$(3).png &: \
  $(SQUEAL_IN) $(SQUEAL_DEPS) $(4) | $(ENV)
	nice $(PY) -m pipeline.squeal.stage run $(SQUEAL_ARGS) $(2) -o $(1)/squeal/baseline --fig-dir $(FIG) \
	  --fig-suffix "$(3)"

# a scenario's transient, paper's method: bare modes + added modal damping
$(1)/squeal/%/response.npz: $(R)/scenarios/%.json $(MODES_NPZ) $(TRACK_SS) $(CURVING) $(SQUEAL_MODS) \
    $(COMMON) $(4) | $(ENV)
	nice $(PY) -m pipeline.squeal.stage run --modes $(MODES_NPZ) --track $(TRACK_SS) --params $(CURVING) $(2) \
	  --added-damping $$< -o $$(@D)

# beyond the paper: the transient with the circuits as states, and its acoustics
$(1)/squeal_coupled/%/response.npz: $(R)/coupled/%/wheel_ss.npz $(MODES_NPZ) $(TRACK_SS) $(CURVING) \
    $(SQUEAL_MODS) $(COMMON) $(4) | $(ENV)
	nice $(PY) -m pipeline.squeal.stage run --modes $(MODES_NPZ) --track $(TRACK_SS) --params $(CURVING) $(2) \
	  --wheel-ss $$< -o $$(@D)

# sweeps (pipeline.squeal.sweep) on Dask: the squeal map over creepage x speed, +-5 % L detuning
$(1)/sweep/curving.csv: $(SC_RESOLVED) $(MODES_NPZ) $(TRACK_SS) $(CURVING) $(SWEEP_MODS) $(COMMON) \
    $(4) | $(ENV)
	nice $(PY) -m pipeline.squeal.sweep curving --modes $(MODES_NPZ) --track $(TRACK_SS) --params $(CURVING) $(2) \
	  --scenarios $(SC_RESOLVED) $(SWEEP_FLAGS) --gamma $(SWEEP_GAMMA) --speed $(SWEEP_SPEED) \
	  --figure $(FIG)/fig22_squeal_map_creepage_speed$(3).png -o $$@
$(FIG)/fig22_squeal_map_creepage_speed$(3).png: $(1)/sweep/curving.csv
	$$(SIDE_OUTPUT)

$(1)/sweep/detuning.csv: $(SC_RESOLVED) $(MODES_NPZ) $(FREE_WHEEL_NPZ) $(TRACK_SS) $(COUPLING_NPZ) \
    $(CURVING) $(SWEEP_MODS) $(COMMON) $(4) | $(ENV)
	nice $(PY) -m pipeline.squeal.sweep detuning --modes $(MODES_NPZ) --track $(TRACK_SS) --params $(CURVING) $(2) \
	  --coupling $(COUPLING_NPZ) --free-wheel $(FREE_WHEEL_NPZ) --scenarios $(SC_RESOLVED) $(SWEEP_FLAGS) \
	  --figure $(FIG)/fig23_shunt_detuning_robustness$(3).png -o $$@
$(FIG)/fig23_shunt_detuning_robustness$(3).png: $(1)/sweep/detuning.csv
	$$(SIDE_OUTPUT)

ALL_TARGETS += $(1)/squeal/summary.json $(FIG)/fig13_velocity_time$(3).png \
  $(FIG)/fig14a_velocity_spectrum$(3).png $(1)/sweep/curving.csv $(1)/sweep/detuning.csv \
  $(FIG)/fig22_squeal_map_creepage_speed$(3).png $(FIG)/fig23_shunt_detuning_robustness$(3).png
endef
