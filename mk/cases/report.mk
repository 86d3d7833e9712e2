# Per operating case, the scenario comparison: Figs 16-19, 21 and <root>/scenarios/summary.json.
#
# $(1) results root of the operating case, $(2) extra arguments of the squeal and sweep
# commands, $(3) figure-name suffix, $(4) extra prerequisites (the case file); evaluated
# once per case by mk/cases/chain.mk.
define CASE_REPORT
# comparison: Figs 16-19 (+ 21, coupled vs added damping) and <root>/scenarios/summary.json.
# One recipe writes them all; the figures hang off the summary (not a grouped target:
# GNU make 4.3's dry runs, -n/-q, do not propagate through `&:` rules).
$(1)/scenarios/summary.json: $(SCENARIOS:%=$(1)/squeal/%/response.npz) \
    $(SCENARIOS:%=$(1)/acoustic/%/spectrum_1m.npz) $(SHUNTED:%=$(1)/squeal_coupled/%/response.npz) \
    $(SHUNTED:%=$(1)/acoustic_coupled/%/spectrum_1m.npz) $(SC_COUPLED) \
    $(1)/acoustic/compare_$(FIG20_CASE).npz $(R)/modal/summary.json pipeline/report/stage.py pipeline/acoustic/bands.py \
    $(COMMON) | $(ENV)
	$(PY) -m pipeline.report.stage compare --results $(1) --modal-summary $(R)/modal/summary.json \
	  --coupled-results $(R) --figures $(FIG) --fig-suffix "$(3)" --scenarios $(SCENARIOS) \
	  --fig20 $(1)/acoustic/compare_$(FIG20_CASE).npz -o $$@

$(SC_FIG_NAMES:%=$(FIG)/%$(3).png): $(1)/scenarios/summary.json
	$$(SIDE_OUTPUT)

ALL_TARGETS += $(1)/scenarios/summary.json $(SC_FIG_NAMES:%=$(FIG)/%$(3).png)
endef
