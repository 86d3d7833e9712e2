# Stage track (paper §2.2, eq 4-5, Figs 1, 11, Tables 3-4): UIC60 section
# properties by FE, the infinite periodic track (vertical Timoshenko beam;
# lateral head/web/foot multiple-beam model) on discrete pads, sleepers and
# ballast, its receptances at the railhead, and the state space of the
# contact-point receptance consumed by the squeal stage. The solve writes
# results only; each figure is its own rule reading them.

TRACK_IN   := params/track.toml geometry/rail_uic60.toml params/materials.toml
TRACK_ARGS := --track params/track.toml --profile geometry/rail_uic60.toml
TRACK_OUT  := $(R)/track/statespace.npz $(R)/track/receptance.npz $(R)/track/section.npz \
              $(R)/track/summary.json
TRACK_FIGS := $(FIG)/fig01_rail_section.png $(FIG)/fig11_track_mobility.png

# (the members of a grouped rule are listed for .PRECIOUS, see the Makefile)
GROUPED += $(TRACK_OUT)
$(TRACK_OUT) &: $(TRACK_IN) $(SRC.track.run) | $(ENV)
	nice $(PIPE) track run $(TRACK_ARGS) --out $(R)/track

$(FIG)/fig01_rail_section.png: $(R)/track/section.npz $(R)/track/summary.json $(SRC.track.fig01) | $(ENV)
	$(PIPE) track fig01 --section $(R)/track/section.npz --summary $(R)/track/summary.json --out $@

$(FIG)/fig11_track_mobility.png: $(R)/track/receptance.npz $(R)/track/summary.json $(SRC.track.fig11) | $(ENV)
	$(PIPE) track fig11 --receptance $(R)/track/receptance.npz --summary $(R)/track/summary.json --out $@

track: $(TRACK_OUT) $(TRACK_FIGS) ## rail section, track receptances and state space, Figs 1, 11
.PHONY: track

# make bench: section properties, the response at 500 frequencies and the fit, each timed
$(R)/bench/track.json: $(TRACK_IN) $(SRC.track.bench) | $(ENV) ## track: section, response and fit wall times
	nice $(PIPE_RUN) track bench $(TRACK_ARGS) --out $@

ALL_TARGETS   += $(TRACK_OUT) $(TRACK_FIGS)
BENCH_TARGETS += $(R)/bench/track.json
