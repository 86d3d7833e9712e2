# The report (Markdown and one self-contained HTML page): every figure and a table of every number the paper gives
# beside ours (params/paper_values.toml holds the paper's values and sources).
#
# It depends on every other final result: those are collected in ALL_TARGETS by
# all mk/*.mk files, some of which are read after this one, so the prerequisite
# list is expanded a second time, after all makefiles are read.
# The scenario comparison and its figures of each operating case: mk/cases/report.mk.

REPORT := $(R)/report.md
# the per-scenario inputs of the scenario figures, relative to a case root
REPORT_SCEN_IN = $(SCENARIOS:%=squeal/%/contact.npz) $(SCENARIOS:%=acoustic/%/spectrum_1m.npz)
# the scenarios Figs 16-17 and Figs 18-19 draw (FIG16_17, FIG18_19 of
# pipeline/report/scenario_data.py; tests/test_report.py checks that the lists agree), so
# that an edit of one scenario redraws only the pair that shows it
FIG16_17_SCEN := baseline case1_rl_2_0 case2_rl_3_0
FIG18_19_SCEN := baseline case3_r_2_0 case4_rl_multi

.SECONDEXPANSION:
GROUPED += $(REPORT) $(R)/report.html
# (the iteration costs of `make iterate`, when measured, are shown too: a prerequisite
# only once the file exists, and one make never remakes: see `iterate` below. The K²
# study of `make convergence` is shown when it exists but is no prerequisite, since its
# rule would rerun the nine-minute study inside `make all` after every solver edit;
# `make convergence` redraws the report itself.)
REPORT_ARGS = report report --results $(R) --paper params/paper_values.toml --out $(REPORT)
$(REPORT) $(R)/report.html &: $(SRC.report.report) params/paper_values.toml params/paper_case.toml \
           $$(filter-out $(REPORT) $(R)/report.html,$$(ALL_TARGETS)) $(wildcard $(R)/bench/iterate.json) | $(ENV)
	$(PIPE) $(REPORT_ARGS)

report: $(REPORT) ## results/report.md and report.html (self-contained): the paper's numbers beside ours, every figure
.PHONY: report

ALL_TARGETS += $(REPORT) $(R)/report.html

# make bench: what a design iteration costs (pipeline/report/iterate.py): on a scratch copy of
# the repository and its up-to-date results, a shunt, a patch and a wheel edit, each followed
# by `make all`, timed with its peak memory; then `make all` from a copy without results.
# No file rule for results/bench/iterate.json: the benchmark times `make all` itself (it
# needs every result up to date, and takes a quarter of an hour), so with a rule the
# report's prerequisite on it would rerun it after every edit. The report shows the last
# measurement when there is one (for make, a source file), redrawn at the end.
iterate: $(SRC.report.iterate) | $(ENV) ## the cost of a design iteration: shunt, patch and wheel edit -> make all; make all from clean (~15 min)
	@$(MAKE) --no-print-directory all
	$(PIPE_RUN) report iterate --out $(R)/bench/iterate.json
	@$(MAKE) --no-print-directory $(REPORT)
.PHONY: iterate
