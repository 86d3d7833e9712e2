# Per operating case, the acoustic stage: the baseline SPL and maps (Figs 14b, 15), Fig 20,
# and the acoustics of every scenario transient.
#
# $(1) results root of the operating case, $(2) extra arguments of the squeal and sweep
# commands, $(3) figure-name suffix, $(4) extra prerequisites (the case file); evaluated
# once per case by mk/cases/chain.mk.
define CASE_ACOUSTIC
# (the members of each grouped rule are listed for .PRECIOUS, see the Makefile)
GROUPED += $(1)/acoustic/baseline/spectrum_1m.npz \
  $(1)/acoustic/baseline/maps.npz $(1)/acoustic/baseline/summary.json $(1)/acoustic/summary.json \
  $(FIG)/fig14b_spl_third_octave$(3).png $(FIG)/fig15_spl_maps$(3).png \
  $(1)/acoustic/compare_$(FIG20_CASE).npz $(FIG)/fig20_spl_reduction_maps$(3).png

# baseline acoustics: spectrum, maps, the stage summary, Figs 14b and 15
$(1)/acoustic/baseline/spectrum_1m.npz $(1)/acoustic/baseline/maps.npz $(1)/acoustic/baseline/summary.json \
  $(1)/acoustic/summary.json $(FIG)/fig14b_spl_third_octave$(3).png $(FIG)/fig15_spl_maps$(3).png &: \
  $(ACOUSTIC_MODES) $(1)/squeal/baseline/response.npz $(ACOUSTIC_DEPS) | $(ENV)
	nice $(PY) -m pipeline.acoustic.stage run --modes $(ACOUSTIC_MODES) --response $(1)/squeal/baseline/response.npz \
	  --params params/acoustic.toml --out $(1)/acoustic/baseline --figures $(FIG) \
	  --summary $(1)/acoustic/summary.json --fig-suffix "$(3)"

# Fig 20: SPL reduction maps, baseline against $(FIG20_CASE) (RMS over the limit cycle)
$(1)/acoustic/compare_$(FIG20_CASE).npz $(FIG)/fig20_spl_reduction_maps$(3).png &: $(ACOUSTIC_MODES) \
  $(1)/squeal/baseline/response.npz $(1)/squeal/$(FIG20_CASE)/response.npz $(ACOUSTIC_DEPS) | $(ENV)
	nice $(PY) -m pipeline.acoustic.stage compare --modes $(ACOUSTIC_MODES) --base $(1)/squeal/baseline/response.npz \
	  --other $(1)/squeal/$(FIG20_CASE)/response.npz --params params/acoustic.toml \
	  --label "baseline - $(FIG20_CASE)" --out $(1)/acoustic/compare_$(FIG20_CASE).npz \
	  --figure $(FIG)/fig20_spl_reduction_maps$(3).png

# its acoustics: third-octave SPL at the 1 m point and the maps
$(1)/acoustic/%/spectrum_1m.npz: $(1)/squeal/%/response.npz $(MODES_NPZ) $(ACOUSTIC_PAR) $(ACOUSTIC_MODS) \
    $(COMMON) | $(ENV)
	nice $(PY) -m pipeline.acoustic.stage run --modes $(MODES_NPZ) --response $$< --params $(ACOUSTIC_PAR) \
	  --out $$(@D)

$(1)/acoustic_coupled/%/spectrum_1m.npz: $(1)/squeal_coupled/%/response.npz $(MODES_NPZ) $(ACOUSTIC_PAR) \
    $(ACOUSTIC_MODS) $(COMMON) | $(ENV)
	nice $(PY) -m pipeline.acoustic.stage run --modes $(MODES_NPZ) --response $$< --params $(ACOUSTIC_PAR) \
	  --out $$(@D)

ALL_TARGETS += $(1)/acoustic/summary.json $(FIG)/fig14b_spl_third_octave$(3).png \
  $(FIG)/fig15_spl_maps$(3).png $(FIG)/fig20_spl_reduction_maps$(3).png
endef
