# Per operating case, the scenario comparison: <root>/scenarios/summary.json, and the
# inputs of Figs 16-19, 21 (each figure its own rule, reading the per-scenario results).
#
# $(1) results root of the operating case, $(2) extra arguments of the squeal and sweep
# commands, $(3) figure-name suffix, $(4) extra prerequisites (the case file); evaluated
# once per case by mk/cases/chain.mk.
define CASE_REPORT
# comparison: RMS velocities, SPL reductions, the coupled models' damping, Fig 20's extremes
$(1)/scenarios/summary.json: $(SCENARIOS:%=$(1)/squeal/%/contact.npz) \
    $(SCENARIOS:%=$(1)/acoustic/%/spectrum_1m.npz) $(SHUNTED:%=$(1)/squeal_coupled/%/contact.npz) \
    $(SHUNTED:%=$(1)/acoustic_coupled/%/spectrum_1m.npz) $(SC_COUPLED) \
    $(1)/acoustic/compare_$(FIG20_CASE).npz $(R)/modal/summary.json $(SRC.report.compare) | $(ENV)
	$(PIPE) report compare --results $(1) --modal-summary $(R)/modal/summary.json \
	  --coupled-results $(R) --scenarios $(SCENARIOS) \
	  --fig20 $(1)/acoustic/compare_$(FIG20_CASE).npz --out $$@

# Figs 16-19: SPL at 1 m and wheel velocity (16, 18), velocity spectra (17, 19); each
# draws its paper group of scenarios (pipeline/report/scenario_data.py); Fig 21: the
# circuits as states against the paper's added damping, per shunted scenario. The rules,
# one per figure drawing it for both cases, are in mk/cases/chain.mk: here are this
# case's inputs and options.
FIG_IN.fig16_rl_single_mode_spl_velocity$(3) := $(FIG16_17_SCEN:%=$(1)/squeal/%/contact.npz) \
  $(FIG16_17_SCEN:%=$(1)/acoustic/%/spectrum_1m.npz) $(R)/modal/summary.json
FIG_ARGS.fig16_rl_single_mode_spl_velocity$(3) := --results $(1) --modal-summary $(R)/modal/summary.json
FIG_IN.fig17_rl_single_mode_spectrum$(3) := $(FIG16_17_SCEN:%=$(1)/squeal/%/contact.npz) \
  $(R)/modal/summary.json
FIG_ARGS.fig17_rl_single_mode_spectrum$(3) := --results $(1) --modal-summary $(R)/modal/summary.json
FIG_IN.fig18_r_and_multimode_spl_velocity$(3) := $(FIG18_19_SCEN:%=$(1)/squeal/%/contact.npz) \
  $(FIG18_19_SCEN:%=$(1)/acoustic/%/spectrum_1m.npz) $(R)/modal/summary.json
FIG_ARGS.fig18_r_and_multimode_spl_velocity$(3) := --results $(1) --modal-summary $(R)/modal/summary.json
FIG_IN.fig19_r_and_multimode_spectrum$(3) := $(FIG18_19_SCEN:%=$(1)/squeal/%/contact.npz) \
  $(R)/modal/summary.json
FIG_ARGS.fig19_r_and_multimode_spectrum$(3) := --results $(1) --modal-summary $(R)/modal/summary.json
FIG_IN.fig21_coupled_vs_added_damping$(3) := $(REPORT_SCEN_IN:%=$(1)/%) \
  $(SHUNTED:%=$(1)/squeal_coupled/%/contact.npz) $(SHUNTED:%=$(1)/acoustic_coupled/%/spectrum_1m.npz) \
  $(R)/modal/summary.json
FIG_ARGS.fig21_coupled_vs_added_damping$(3) := --results $(1) --modal-summary $(R)/modal/summary.json \
  --scenarios $(SCENARIOS)

ALL_TARGETS += $(1)/scenarios/summary.json $(SC_FIG_NAMES:%=$(FIG)/%$(3).png)
endef
