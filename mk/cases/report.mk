# Per operating case, the scenario comparison: <root>/scenarios/summary.json and
# Figs 16-19, 21, each figure its own rule reading the per-scenario results.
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
# draws its paper group of scenarios (pipeline/report/scenario_data.py)
$(FIG)/fig16_rl_single_mode_spl_velocity$(3).png: $(REPORT_SCEN_IN:%=$(1)/%) $(R)/modal/summary.json \
    $(SRC.report.fig16) | $(ENV)
	$(PIPE) report fig16 --results $(1) --modal-summary $(R)/modal/summary.json --out $$@

$(FIG)/fig17_rl_single_mode_spectrum$(3).png: $(SCENARIOS:%=$(1)/squeal/%/contact.npz) \
    $(R)/modal/summary.json $(SRC.report.fig17) | $(ENV)
	$(PIPE) report fig17 --results $(1) --modal-summary $(R)/modal/summary.json --out $$@

$(FIG)/fig18_r_and_multimode_spl_velocity$(3).png: $(REPORT_SCEN_IN:%=$(1)/%) $(R)/modal/summary.json \
    $(SRC.report.fig18) | $(ENV)
	$(PIPE) report fig18 --results $(1) --modal-summary $(R)/modal/summary.json --out $$@

$(FIG)/fig19_r_and_multimode_spectrum$(3).png: $(SCENARIOS:%=$(1)/squeal/%/contact.npz) \
    $(R)/modal/summary.json $(SRC.report.fig19) | $(ENV)
	$(PIPE) report fig19 --results $(1) --modal-summary $(R)/modal/summary.json --out $$@

# Fig 21: the circuits as states against the paper's added damping, per shunted scenario
$(FIG)/fig21_coupled_vs_added_damping$(3).png: $(REPORT_SCEN_IN:%=$(1)/%) \
    $(SHUNTED:%=$(1)/squeal_coupled/%/contact.npz) $(SHUNTED:%=$(1)/acoustic_coupled/%/spectrum_1m.npz) \
    $(R)/modal/summary.json $(SRC.report.fig21) | $(ENV)
	$(PIPE) report fig21 --results $(1) --modal-summary $(R)/modal/summary.json \
	  --scenarios $(SCENARIOS) --out $$@

ALL_TARGETS += $(1)/scenarios/summary.json $(SC_FIG_NAMES:%=$(FIG)/%$(3).png)
endef
