# Stage track (issue C, paper §2.2, eq 4-5, Figs 1, 2, 11, Tables 3-4): UIC60
# section properties by FE, the infinite periodic track (vertical Timoshenko
# beam; lateral head/web/foot multiple-beam model) on discrete pads, sleepers
# and ballast, its receptances at the railhead, and the state space of the
# contact-point receptance consumed by the squeal stage.
#
# The periodic solver does many small dense solves: OpenBLAS runs single-
# threaded inside the stage (pipeline.core.parallel.openblas_threads).

TRACK_DEPS := pipeline/track/stage.py pipeline/track/section.py geometry/rail.py geometry/rail_uic60.toml \
              params/track.toml $(COMMON)
TRACK_OUT  := $(R)/track/statespace.npz $(R)/track/receptance.npz $(R)/track/summary.json
TRACK_FIGS := $(FIG)/fig01_rail_section.png $(FIG)/fig11_track_mobility.png

# (the members of a grouped rule are listed for .PRECIOUS, see the Makefile)
GROUPED += $(TRACK_OUT) $(TRACK_FIGS)
$(TRACK_OUT) $(TRACK_FIGS) &: $(TRACK_DEPS) | $(ENV)
	nice $(PY) -m pipeline.track.stage --track params/track.toml --profile geometry/rail_uic60.toml \
	  --out $(R)/track --figures $(FIG)

track: $(TRACK_OUT) $(TRACK_FIGS) ## rail section, track receptances and state space, Figs 1, 11
.PHONY: track

# make bench: section properties, the response at 500 frequencies and the fit, each timed
$(R)/bench/track.json: $(TRACK_DEPS) | $(ENV) ## track: section, response and fit wall times
	$(PY) -m pipeline.track.stage --track params/track.toml --profile geometry/rail_uic60.toml \
	  --out $(R)/bench/track_run --no-figures --bench $@

ALL_TARGETS   += $(TRACK_OUT) $(TRACK_FIGS)
BENCH_TARGETS += $(R)/bench/track.json
