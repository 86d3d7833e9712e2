# The report (Markdown and one self-contained HTML page): every figure and a table of every number the paper gives
# beside ours (params/paper_values.toml holds the paper's values and sources).
#
# It depends on every other final result: those are collected in ALL_TARGETS by
# all mk/*.mk files, some of which are read after this one, so the prerequisite
# list is expanded a second time, after all makefiles are read.

REPORT := $(R)/report.md

.SECONDEXPANSION:
GROUPED += $(REPORT) $(R)/report.html
$(REPORT) $(R)/report.html &: pipeline/report/stage.py pipeline/report/cases.py pipeline/report/html.py \
           params/paper_values.toml params/paper_case.toml $(COMMON) \
           $$(filter-out $(REPORT) $(R)/report.html,$$(ALL_TARGETS)) | $(ENV)
	$(PY) -m pipeline.report.stage report --results $(R) --paper params/paper_values.toml -o $(REPORT)

report: $(REPORT) ## results/report.md and report.html (self-contained): the paper's numbers beside ours, every figure
.PHONY: report

ALL_TARGETS += $(REPORT) $(R)/report.html
