# Stage acoustic (issue E, paper §2.5, eq 11-12, Figs 14b, 15, 20): Rayleigh
# radiation of the field-side wheel faces, third-octave SPL at the 1 m point,
# SPL maps, and the shunted-vs-bare reduction maps.
#
# The baseline writes, in one recipe: its spectrum, maps and summary, the stage
# summary results/acoustic/summary.json (with the piston verification errors) and
# Figs 14b, 15. Shunt scenarios use the same `run` command (mk/scenarios.mk).
# Fig 20 compares the baseline with the multimode RL scenario (paper §4.2).

ACOUSTIC_DEPS  := pipeline/acoustic/stage.py pipeline/acoustic/bands.py params/acoustic.toml $(COMMON)
ACOUSTIC_MODES := $(R)/modal/modes.npz
ACOUSTIC_RESP  := $(R)/squeal/baseline/response.npz
FIG20_CASE     ?= case4_rl_multi

# The baseline acoustics and Fig 20 of each operating case are rules of mk/cases/chain.mk.
acoustic: $(R)/paper_case/acoustic/summary.json $(R)/acoustic/summary.json ## baseline SPL at 1 m and maps of both operating cases, Figs 14b, 15
.PHONY: acoustic

# make bench: 51 x 51 maps on both planes at both times, and the spectrum at the 1 m point
$(R)/bench/acoustic.json: $(ACOUSTIC_MODES) $(ACOUSTIC_RESP) $(ACOUSTIC_DEPS) | $(ENV) ## acoustic: map and spectrum wall times
	$(PY) -m pipeline.acoustic.stage bench --modes $(ACOUSTIC_MODES) --response $(ACOUSTIC_RESP) \
	  --params params/acoustic.toml --out $@

# make convergence: on-axis piston error against panel size (observed order)
$(R)/acoustic/convergence.json: $(ACOUSTIC_DEPS) | $(ENV) ## acoustic: piston error vs panel size, observed order
	nice $(PY) -m pipeline.acoustic.stage convergence --out $@

BENCH_TARGETS += $(R)/bench/acoustic.json
CONV_TARGETS  += $(R)/acoustic/convergence.json
