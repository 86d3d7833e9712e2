# Stage acoustic (paper §2.5, eq 11-12, Figs 14b, 15, 20): Rayleigh radiation of the
# field-side wheel faces, third-octave SPL at the 1 m point, SPL maps, and the
# shunted-vs-bare reduction maps.
#
# Per operating case (mk/cases/acoustic.mk): the baseline `acoustic run` writes its
# spectrum, maps and summary and the stage summary <root>/acoustic/summary.json (with
# the piston verification errors); `acoustic compare` the Fig 20 reduction maps; each
# figure (fig14b, fig15, fig20) is its own rule reading those files. Shunt scenarios
# use the same `run` action (mk/cases/acoustic.mk).

ACOUSTIC_PARAMS := params/acoustic.toml
ACOUSTIC_MODES  := $(R)/modal/modes.npz
ACOUSTIC_RESP   := $(R)/squeal/baseline/response.npz
FIG20_CASE      ?= case4_rl_multi

# The baseline acoustics and Fig 20 of each operating case are rules of mk/cases/acoustic.mk.
acoustic: $(R)/paper_case/acoustic/summary.json $(R)/acoustic/summary.json $(foreach f,fig14b_spl_third_octave fig15_spl_maps,$(FIG)/$(f).png $(FIG)/$(f)_as_printed.png) ## baseline SPL at 1 m and maps of both operating cases, Figs 14b, 15
.PHONY: acoustic

# make bench: 51 x 51 maps on both planes at both times, and the spectrum at the 1 m point
$(R)/bench/acoustic.json: $(ACOUSTIC_MODES) $(ACOUSTIC_RESP) $(ACOUSTIC_PARAMS) \
    $(SRC.acoustic.bench) | $(ENV) ## acoustic: map and spectrum wall times
	$(PIPE_RUN) acoustic bench --modes $(ACOUSTIC_MODES) --response $(ACOUSTIC_RESP) \
	  --params $(ACOUSTIC_PARAMS) --out $@

# make convergence: on-axis piston error against panel size (observed order)
$(R)/acoustic/convergence.json: $(SRC.acoustic.convergence) | $(ENV) ## acoustic: piston error vs panel size, observed order
	nice $(PIPE) acoustic convergence --out $@

BENCH_TARGETS += $(R)/bench/acoustic.json
CONV_TARGETS  += $(R)/acoustic/convergence.json
