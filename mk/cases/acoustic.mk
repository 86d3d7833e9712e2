# Per operating case, the acoustic stage: the baseline SPL and maps, Fig 20's reduction
# maps, the acoustics of every scenario transient, and the inputs of Figs 14b, 15, 20
# (drawn from the files the solves write).
#
# $(1) results root of the operating case, $(2) extra arguments of the squeal and sweep
# commands, $(3) figure-name suffix, $(4) extra prerequisites (the case file); evaluated
# once per case by mk/cases/chain.mk.
define CASE_ACOUSTIC
# (the members of each grouped rule are listed for .PRECIOUS, see the Makefile)
GROUPED += $(1)/acoustic/baseline/spectrum_1m.npz \
  $(1)/acoustic/baseline/maps.npz $(1)/acoustic/baseline/summary.json $(1)/acoustic/summary.json

# baseline acoustics: spectrum, maps, the scenario summary and the stage summary
$(1)/acoustic/baseline/spectrum_1m.npz $(1)/acoustic/baseline/maps.npz $(1)/acoustic/baseline/summary.json \
  $(1)/acoustic/summary.json &: $(ACOUSTIC_MODES) $(1)/squeal/baseline/response.npz $(ACOUSTIC_PARAMS) \
  $(SRC.acoustic.run) | $(ENV)
	nice $(PIPE) acoustic run --modes $(ACOUSTIC_MODES) --response $(1)/squeal/baseline/response.npz \
	  --params $(ACOUSTIC_PARAMS) --out $(1)/acoustic/baseline --summary $(1)/acoustic/summary.json

# Fig 14b: third-octave SPL at the 1 m point (mode labels from the modes); Fig 15: SPL
# maps, near and far plane at two instants (their rules, one per figure for both cases:
# mk/cases/chain.mk)
FIG_IN.fig14b_spl_third_octave$(3) := $(1)/acoustic/baseline/spectrum_1m.npz $(ACOUSTIC_MODES)
FIG_ARGS.fig14b_spl_third_octave$(3) := --spectrum $(1)/acoustic/baseline/spectrum_1m.npz \
  --modes $(ACOUSTIC_MODES)
FIG_IN.fig15_spl_maps$(3) := $(1)/acoustic/baseline/maps.npz
FIG_ARGS.fig15_spl_maps$(3) := --maps $(1)/acoustic/baseline/maps.npz

# Fig 20's data: SPL reduction maps, baseline against $(FIG20_CASE) (RMS over the limit cycle)
$(1)/acoustic/compare_$(FIG20_CASE).npz: $(ACOUSTIC_MODES) $(1)/squeal/baseline/response.npz \
  $(1)/squeal/$(FIG20_CASE)/response.npz $(ACOUSTIC_PARAMS) $(SRC.acoustic.compare) | $(ENV)
	nice $(PIPE) acoustic compare --modes $(ACOUSTIC_MODES) --base $(1)/squeal/baseline/response.npz \
	  --other $(1)/squeal/$(FIG20_CASE)/response.npz --params $(ACOUSTIC_PARAMS) --out $$@

# Fig 20
FIG_IN.fig20_spl_reduction_maps$(3) := $(1)/acoustic/compare_$(FIG20_CASE).npz
FIG_ARGS.fig20_spl_reduction_maps$(3) := --maps $(1)/acoustic/compare_$(FIG20_CASE).npz \
  --label "baseline - $(FIG20_CASE)"

# each scenario's acoustics: mk/cases/scenario.mk (both cases in one process)
ALL_TARGETS += $(1)/acoustic/summary.json $(FIG)/fig14b_spl_third_octave$(3).png \
  $(FIG)/fig15_spl_maps$(3).png $(1)/acoustic/compare_$(FIG20_CASE).npz \
  $(FIG)/fig20_spl_reduction_maps$(3).png
endef
