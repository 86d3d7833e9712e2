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
