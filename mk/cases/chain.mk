# The operating-point-dependent part of the DAG, built once per operating case.
#
# Two cases (pipeline/squeal/operating_point.py):
#   as printed  results/...             params/curving.toml alone (eq 7-9 as printed)
#   paper case  results/paper_case/...  params/curving.toml with params/paper_case.toml's
#                                       [operating_point] (the declared calibration)
# The paper's figures (Figs 13-20, and Figs 21-23 beyond it) come from the paper case;
# the as-printed ones sit beside them with the suffix _as_printed.
#
# Per case: the baseline transient (Figs 13, 14a) and its acoustics (Figs 14b, 15);
# per scenario the transient with the paper's added damping and its acoustics, the
# transient with the circuits as states and its acoustics; the comparison (Figs 16-19,
# 21); Fig 20; the creepage x speed and detuning sweeps (Figs 22, 23). The resolved
# scenarios and the coupled wheel state spaces do not depend on the operating point
# and are shared (mk/scenarios.mk).
#
# This file is read after mk/*.mk, whose variables the template uses.
#
# The rules are templates, one file per stage: mk/cases/{squeal,acoustic,report}.mk.
PAPER_CASE      := params/paper_case.toml
PAPER_CASE_ROOT := $(R)/paper_case

include mk/cases/squeal.mk mk/cases/acoustic.mk mk/cases/report.mk
$(foreach t,CASE_SQUEAL CASE_ACOUSTIC CASE_REPORT,$(eval $(call $(t),$(R),,_as_printed,)))
$(foreach t,CASE_SQUEAL CASE_ACOUSTIC CASE_REPORT,\
  $(eval $(call $(t),$(PAPER_CASE_ROOT),--operating-point $(PAPER_CASE),,$(PAPER_CASE))))

# The scenarios' transients, acoustics and sweep parts: one rule per scenario and kind of
# run, making both cases' files in one process (mk/cases/scenario.mk).
include mk/cases/scenario.mk
$(foreach s,$(SCENARIOS),$(eval $(call SCENARIO_RUNS,$(s))))

# The figures of both cases: one rule per figure draws the paper case's and the
# as-printed one in one process (`<options> --then <options>`, pipeline/__main__.py), so
# that an edit feeding both cases pays the start-up and imports once, not twice;
# FIG_IN.<name>[_as_printed] and FIG_ARGS.<name>[_as_printed] (the templates above) are
# each case's inputs and options. (A change to one case's results alone, e.g. to
# params/paper_case.toml, redraws the other case's figure too.)
# $(1) figure name, $(2) <stage>.<action>
define BOTH_CASES
GROUPED += $(FIG)/$(1).png $(FIG)/$(1)_as_printed.png
$(FIG)/$(1).png $(FIG)/$(1)_as_printed.png &: $(FIG_IN.$(1)) $(FIG_IN.$(1)_as_printed) \
    $(SRC.$(2)) | $(ENV)
	$(PIPE) $(subst ., ,$(2)) $(FIG_ARGS.$(1)) --out $(FIG)/$(1).png \
	  --then $(FIG_ARGS.$(1)_as_printed) --out $(FIG)/$(1)_as_printed.png
endef
CASE_FIGURES := fig13_velocity_time:squeal.fig13 fig14a_velocity_spectrum:squeal.fig14a \
  fig22_squeal_map_creepage_speed:squeal.fig22 fig23_shunt_detuning_robustness:squeal.fig23 \
  fig14b_spl_third_octave:acoustic.fig14b fig15_spl_maps:acoustic.fig15 \
  fig20_spl_reduction_maps:acoustic.fig20 fig16_rl_single_mode_spl_velocity:report.fig16 \
  fig17_rl_single_mode_spectrum:report.fig17 fig18_r_and_multimode_spl_velocity:report.fig18 \
  fig19_r_and_multimode_spectrum:report.fig19 fig21_coupled_vs_added_damping:report.fig21
$(foreach f,$(CASE_FIGURES),$(eval $(call BOTH_CASES,$(word 1,$(subst :, ,$(f))),$(word 2,$(subst :, ,$(f))))))
