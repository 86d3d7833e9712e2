# Stage squeal (issue D, paper §2.3-2.4, eq 2-10, Figs 4, 13, 14a, Table 1): the
# wheel/rail contact and the transient squeal model (the loop of Fig 4).
#
# The baseline (no shunts) writes, in one recipe: the response (modal q, q̇, q̈ for
# the acoustics), its summary and linear analysis, the stage summary
# <case root>/squeal/summary.json, and Figs 13 and 14a. The shunt scenarios reuse the
# same command with --added-damping or --wheel-ss; all of these are per operating
# case (mk/cases/chain.mk).

SQUEAL_DEPS   := pipeline/squeal/stage.py pipeline/squeal/contact.py pipeline/squeal/operating_point.py params/curving.toml $(COMMON)
SQUEAL_IN     := $(R)/modal/modes.npz $(R)/track/statespace.npz
SQUEAL_ARGS   := --modes $(R)/modal/modes.npz --track $(R)/track/statespace.npz --params params/curving.toml

# The baseline transient of each operating case (as printed and the paper case) is a
# rule of mk/cases/chain.mk.
squeal: $(R)/paper_case/squeal/summary.json $(R)/squeal/summary.json ## baseline squeal transients (0.8 s) of the paper case and as printed, Figs 13, 14a
.PHONY: squeal

# make bench: production integrator vs scipy solve_ivp over the same window
$(R)/bench/squeal.json: $(SQUEAL_IN) $(SQUEAL_DEPS) | $(ENV) ## squeal: sim s per wall s, speed-up vs solve_ivp
	nice $(PY) -m pipeline.squeal.stage bench $(SQUEAL_ARGS) -o $@

# make convergence: time-step halving, and wheel modes retained to 6 kHz vs 10 kHz
#   (the 10 kHz modal file gives the "high" model; its modes below 6 kHz the "low" one)
$(R)/squeal/convergence.json: $(R)/modal/modes_10khz/modes.npz $(R)/track/statespace.npz \
  $(SQUEAL_DEPS) | $(ENV) ## squeal: dt halving and mode-count study
	nice $(PY) -m pipeline.squeal.stage convergence --modes $(R)/modal/modes_10khz/modes.npz \
	  --track $(R)/track/statespace.npz --params params/curving.toml -o $@

BENCH_TARGETS += $(R)/bench/squeal.json
CONV_TARGETS  += $(R)/squeal/convergence.json

# Sensitivity study (pipeline.squeal.stage sensitivity; D2): low wheelset modes in/out, rail
# loss factor, sign of gamma2, Hertz law, phi3 = 0, rigid rail; short transients; and (D3)
# the opt-in creep relaxation of the lateral force, L = 0.25a-4a (longer transients).
# The rail loss-factor variants run the track stage (read-only use of C's code) on a
# copy of params/track.toml with rail.loss_factor = ETA; with a lossy rail the
# 40-pole vertical fit is not passive, so the copy uses 36 vertical poles (measured:
# both 0.01 and 0.02 pass with 36).
SQUEAL_SENS     := $(R)/squeal/sensitivity
SQUEAL_SENS_ETA := 0.01 0.02
TRACK_DEPS_RO   := pipeline/track/stage.py pipeline/track/section.py geometry/rail.py geometry/rail_uic60.toml params/track.toml

$(SQUEAL_SENS)/track_eta%/statespace.npz: $(TRACK_DEPS_RO) $(COMMON) | $(ENV)
	mkdir -p $(SQUEAL_SENS)
	sed -e 's/^loss_factor = [0-9.e-]*/loss_factor = $*/' -e 's/^n_poles_vertical = [0-9]*/n_poles_vertical = 36/' \
	  params/track.toml > $(SQUEAL_SENS)/track_eta$*.toml
	nice $(PY) -m pipeline.track.stage --track $(SQUEAL_SENS)/track_eta$*.toml --profile geometry/rail_uic60.toml \
	  --out $(SQUEAL_SENS)/track_eta$* --no-figures

# (the members of a grouped rule are listed for .PRECIOUS, see the Makefile)
GROUPED += $(R)/squeal/sensitivity.json $(FIG)/fig14c_squeal_sensitivity.png
$(R)/squeal/sensitivity.json $(FIG)/fig14c_squeal_sensitivity.png &: $(SQUEAL_IN) $(SQUEAL_DEPS) \
  $(foreach e,$(SQUEAL_SENS_ETA),$(SQUEAL_SENS)/track_eta$(e)/statespace.npz) | $(ENV)
	nice $(PY) -m pipeline.squeal.stage sensitivity $(SQUEAL_ARGS) -o $(R)/squeal/sensitivity.json --t-end-s 0.5 \
	  $(foreach e,$(SQUEAL_SENS_ETA),--track-variant $(e)=$(SQUEAL_SENS)/track_eta$(e)/statespace.npz) \
	  --fig $(FIG)/fig14c_squeal_sensitivity.png

squeal-sensitivity: $(R)/squeal/sensitivity.json $(FIG)/fig14c_squeal_sensitivity.png ## squeal: sensitivity table (low modes, rail loss, gamma2 sign, Hertz, rigid rail, creep relaxation)
.PHONY: squeal-sensitivity
CONV_TARGETS  += $(R)/squeal/sensitivity.json
