# Stage squeal (paper §2.3-2.4, eq 2-10, Figs 4, 13, 14a, Table 1): the wheel/rail
# contact and the transient squeal model (the loop of Fig 4), `python -m pipeline squeal`.
#
# The baseline (no shunts) writes the response (modal q, q̇, q̈ for the acoustics), its
# summary and linear analysis and the stage summary <case root>/squeal/summary.json;
# Figs 13 and 14a are drawn from those files by their own rules. The shunt scenarios
# reuse `squeal run` with --added-damping or --wheel-ss; all of these are per operating
# case (mk/cases/squeal.mk, evaluated by mk/cases/chain.mk).

SQUEAL_IN     := $(R)/modal/modes.npz $(R)/track/statespace.npz params/curving.toml
SQUEAL_ARGS   := --modes $(R)/modal/modes.npz --track $(R)/track/statespace.npz --params params/curving.toml

squeal: $(R)/paper_case/squeal/summary.json $(R)/squeal/summary.json ## baseline squeal transients (0.8 s) of the paper case and as printed, Figs 13, 14a
.PHONY: squeal

# make bench: production integrator vs scipy solve_ivp over the same window
$(R)/bench/squeal.json: $(SQUEAL_IN) $(SRC.squeal.bench) | $(ENV) ## squeal: sim s per wall s, speed-up vs solve_ivp
	nice $(PIPE_RUN) squeal bench $(SQUEAL_ARGS) --out $@

# make convergence: time-step halving, and wheel modes retained to 6 kHz vs 10 kHz
#   (the 10 kHz modal file gives the "high" model; its modes below 6 kHz the "low" one)
$(R)/squeal/convergence.json: $(R)/modal/modes_10khz/modes.npz $(R)/track/statespace.npz \
  params/curving.toml $(SRC.squeal.convergence) | $(ENV) ## squeal: dt halving and mode-count study
	nice $(PIPE) squeal convergence --modes $(R)/modal/modes_10khz/modes.npz \
	  --track $(R)/track/statespace.npz --params params/curving.toml --out $@

BENCH_TARGETS += $(R)/bench/squeal.json
CONV_TARGETS  += $(R)/squeal/convergence.json

# Sensitivity study (`squeal sensitivity`): low wheelset modes in/out, rail loss factor,
# sign of gamma2, Hertz law, phi3 = 0, rigid rail; short transients; and the opt-in creep
# relaxation of the lateral force, L = 0.25a-4a (longer transients). Fig 14c draws it.
# The rail loss-factor variants run the track stage on a copy of params/track.toml with
# rail.loss_factor = ETA; with a lossy rail the 40-pole vertical fit is not passive, so
# the copy uses 36 vertical poles.
SQUEAL_SENS     := $(R)/squeal/sensitivity
SQUEAL_SENS_ETA := 0.01 0.02

KEEP += $(SQUEAL_SENS)/track_eta%/statespace.npz
$(SQUEAL_SENS)/track_eta%/statespace.npz: params/track.toml geometry/rail_uic60.toml \
  $(SRC.track.run) | $(ENV)
	mkdir -p $(SQUEAL_SENS)
	sed -e 's/^loss_factor = [0-9.e-]*/loss_factor = $*/' -e 's/^n_poles_vertical = [0-9]*/n_poles_vertical = 36/' \
	  params/track.toml > $(SQUEAL_SENS)/track_eta$*.toml
	nice $(PIPE) track run --track $(SQUEAL_SENS)/track_eta$*.toml --profile geometry/rail_uic60.toml \
	  --out $(SQUEAL_SENS)/track_eta$*

$(R)/squeal/sensitivity.json: $(SQUEAL_IN) $(SRC.squeal.sensitivity) \
  $(foreach e,$(SQUEAL_SENS_ETA),$(SQUEAL_SENS)/track_eta$(e)/statespace.npz) | $(ENV)
	nice $(PIPE) squeal sensitivity $(SQUEAL_ARGS) --out $@ --t-end-s 0.5 \
	  $(foreach e,$(SQUEAL_SENS_ETA),--track-variant $(e)=$(SQUEAL_SENS)/track_eta$(e)/statespace.npz)

KEEP += $(FIG)/fig14c_squeal_sensitivity.png
$(FIG)/fig14c_squeal_sensitivity.png: $(R)/squeal/sensitivity.json $(SRC.squeal.fig14c) | $(ENV)
	$(PIPE) squeal fig14c --sensitivity $< --out $@

squeal-sensitivity: $(R)/squeal/sensitivity.json $(FIG)/fig14c_squeal_sensitivity.png ## squeal: sensitivity table (low modes, rail loss, gamma2 sign, Hertz, rigid rail, creep relaxation)
.PHONY: squeal-sensitivity
CONV_TARGETS  += $(R)/squeal/sensitivity.json
