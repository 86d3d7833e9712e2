# Per operating case, the squeal stage: the baseline transient and the inputs of its
# Figs 13, 14a, and the merged sweeps with the inputs of their Figs 22, 23 (`python -m
# pipeline squeal ...`).
#
# $(1) results root of the operating case, $(2) extra arguments of the squeal and sweep
# commands, $(3) figure-name suffix, $(4) extra prerequisites (the case file); evaluated
# once per case by mk/cases/chain.mk.
define CASE_SQUEAL
# (the members of each grouped rule are listed for .PRECIOUS, see the Makefile)
GROUPED += $(1)/squeal/baseline/response.npz $(1)/squeal/baseline/contact.npz \
  $(1)/squeal/baseline/summary.json $(1)/squeal/baseline/linear.json $(1)/squeal/summary.json

# baseline transient, its linear analysis, the stage summary
$(1)/squeal/baseline/response.npz $(1)/squeal/baseline/contact.npz $(1)/squeal/baseline/summary.json \
  $(1)/squeal/baseline/linear.json $(1)/squeal/summary.json &: $(SQUEAL_IN) $$(SRC.squeal.run) $(4) | $(ENV)
	nice $(PIPE) squeal run $(SQUEAL_ARGS) $(2) --out $(1)/squeal/baseline

# Figs 13, 14a (their rules, one per figure for both cases: mk/cases/chain.mk)
FIG_IN.fig13_velocity_time$(3) := $(1)/squeal/baseline/contact.npz $(1)/squeal/baseline/linear.json
FIG_ARGS.fig13_velocity_time$(3) := --contact $(1)/squeal/baseline/contact.npz \
  --linear $(1)/squeal/baseline/linear.json
FIG_IN.fig14a_velocity_spectrum$(3) := $$(FIG_IN.fig13_velocity_time$(3))
FIG_ARGS.fig14a_velocity_spectrum$(3) := $$(FIG_ARGS.fig13_velocity_time$(3))

# the scenarios' transients and sweep parts: mk/cases/scenario.mk (both cases in one process)
# sweeps: one part per scenario (make runs the parts side by side; an edited scenario
# recomputes only its parts), merged into the study's table in the scenarios' order
$(1)/sweep/curving.csv: $(SCENARIOS:%=$(1)/sweep/curving/%.csv) $$(SRC.squeal.sweep-merge) | $(ENV)
	$(PIPE) squeal sweep-merge --parts $(SCENARIOS:%=$(1)/sweep/curving/%.csv) --out $$@
FIG_IN.fig22_squeal_map_creepage_speed$(3) := $(1)/sweep/curving.csv
FIG_ARGS.fig22_squeal_map_creepage_speed$(3) := --sweep $(1)/sweep/curving.csv

$(1)/sweep/detuning.csv: $(SHUNTED:%=$(1)/sweep/detuning/%.csv) $$(SRC.squeal.sweep-merge) | $(ENV)
	$(PIPE) squeal sweep-merge --parts $(SHUNTED:%=$(1)/sweep/detuning/%.csv) --out $$@
FIG_IN.fig23_shunt_detuning_robustness$(3) := $(1)/sweep/detuning.csv
FIG_ARGS.fig23_shunt_detuning_robustness$(3) := --sweep $(1)/sweep/detuning.csv

ALL_TARGETS += $(1)/squeal/summary.json $(FIG)/fig13_velocity_time$(3).png \
  $(FIG)/fig14a_velocity_spectrum$(3).png $(1)/sweep/curving.csv $(1)/sweep/detuning.csv \
  $(FIG)/fig22_squeal_map_creepage_speed$(3).png $(FIG)/fig23_shunt_detuning_robustness$(3).png
endef
