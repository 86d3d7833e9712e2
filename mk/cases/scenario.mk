# Per shunt scenario, its runs of both operating cases, one process per kind of run
# (`<options> --then <options>`, pipeline/__main__.py):
#   transients  <c>/squeal/s/ (the paper's method: bare modes + added damping) and, for a
#               shunted scenario, <c>/squeal_coupled/s/ (the circuits as states)
#   acoustics   <c>/acoustic/s/spectrum_1m.npz, <c>/acoustic_coupled/s/spectrum_1m.npz
#   sweep parts <c>/sweep/curving/s.csv and, for a shunted scenario, <c>/sweep/detuning/s.csv
# for the two case roots <c> (results/ as printed, results/paper_case/). Each process
# starts Python, imports the stage and reads the modes and the track once instead of up
# to four times, which was about half of each short run; an edit of a scenario, the
# patches or the wheel reruns every one of these runs anyway. The price: a change to one
# case alone (params/paper_case.toml) reruns the other case's runs of the scenario too.
#
# The baseline's transient and acoustics also write each case's stage summaries and stay
# per case (mk/cases/squeal.mk, mk/cases/acoustic.mk); its sweep part is chained here.
# This file is read by mk/cases/chain.mk, after mk/*.mk and the case templates.

CASES                := as_printed paper_case
CASE_ROOT.as_printed := $(R)
CASE_ARGS.as_printed :=
CASE_ROOT.paper_case := $(PAPER_CASE_ROOT)
CASE_ARGS.paper_case := --operating-point $(PAPER_CASE)

# $(call option_sets,--then A --then B ...): "A --then B ...", the --then-separated sets
option_sets = $(wordlist 2,$(words $(1)),$(1))
# $(call shunted,s): non-empty when scenario s has circuits (a coupled wheel, a detuning part)
shunted = $(filter $(1),$(SHUNTED))

SC_RUN_ARGS := --modes $(MODES_NPZ) --track $(TRACK_SS) --params $(CURVING)

# $(call sc_responses,s): the response files of scenario s's transients, both cases
sc_responses = $(foreach c,$(CASES),$(CASE_ROOT.$(c))/squeal/$(1)/response.npz \
  $(if $(call shunted,$(1)),$(CASE_ROOT.$(c))/squeal_coupled/$(1)/response.npz))
# $(call sc_acoustic,response file): the folder of its acoustics
sc_acoustic = $(subst /squeal,/acoustic,$(patsubst %/,%,$(dir $(1))))

# $(1) scenario
define SCENARIO_RUNS
SC_TRANSIENTS.$(1) := $(call sc_responses,$(1)) $(patsubst %response.npz,%contact.npz,$(call sc_responses,$(1)))
SC_SPECTRA.$(1) := $(foreach r,$(call sc_responses,$(1)),$(call sc_acoustic,$(r))/spectrum_1m.npz)
SC_SWEEPS.$(1) := $(foreach c,$(CASES),$(CASE_ROOT.$(c))/sweep/curving/$(1).csv \
  $(if $(call shunted,$(1)),$(CASE_ROOT.$(c))/sweep/detuning/$(1).csv))
GROUPED += $$(SC_SWEEPS.$(1)) $(if $(call shunted,$(1)),$$(SC_TRANSIENTS.$(1)) $$(SC_SPECTRA.$(1)))

ifneq ($(call shunted,$(1)),)
# the transients
$$(SC_TRANSIENTS.$(1)) &: $(R)/scenarios/$(1).json $(R)/coupled/$(1)/wheel_ss.npz $(MODES_NPZ) \
    $(TRACK_SS) $(CURVING) $(PAPER_CASE) $$(SRC.squeal.run) | $(ENV)
	nice $(PIPE) squeal run $(call option_sets,$(foreach c,$(CASES),\
	  --then $(SC_RUN_ARGS) $(CASE_ARGS.$(c)) --added-damping $(R)/scenarios/$(1).json \
	    --out $(CASE_ROOT.$(c))/squeal/$(1) \
	  --then $(SC_RUN_ARGS) $(CASE_ARGS.$(c)) --wheel-ss $(R)/coupled/$(1)/wheel_ss.npz \
	    --out $(CASE_ROOT.$(c))/squeal_coupled/$(1)))

# their acoustics: third-octave SPL at the 1 m point (no maps: no figure or table reads a
# scenario's maps; Fig 20 computes its own from the responses)
$$(SC_SPECTRA.$(1)) &: $(call sc_responses,$(1)) $(ACOUSTIC_MODES) $(ACOUSTIC_PARAMS) \
    $$(SRC.acoustic.run) | $(ENV)
	nice $(PIPE) acoustic run $(call option_sets,$(foreach r,$(call sc_responses,$(1)),\
	  --then --modes $(ACOUSTIC_MODES) --response $(r) --params $(ACOUSTIC_PARAMS) --no-maps \
	    --out $(call sc_acoustic,$(r))))
endif

# the sweep parts (each runs its points serially, or on an existing Dask cluster with
# SWEEP_SCHEDULER, mk/scenarios.mk); a detuning part also reads the piezo coupling
$$(SC_SWEEPS.$(1)) &: $(R)/scenarios/$(1).json $(MODES_NPZ) $(TRACK_SS) $(CURVING) $(PAPER_CASE) \
    $(if $(call shunted,$(1)),$(FREE_WHEEL_NPZ) $(COUPLING_NPZ)) $$(SRC.squeal.sweep) | $(ENV)
	nice $(PIPE) squeal sweep $(call option_sets,$(foreach c,$(CASES),\
	  --then --study curving $(SC_RUN_ARGS) $(CASE_ARGS.$(c)) --scenarios $(R)/scenarios/$(1).json \
	    $$(SWEEP_FLAGS) --gamma $(SWEEP_GAMMA) --speed $(SWEEP_SPEED) \
	    --out $(CASE_ROOT.$(c))/sweep/curving/$(1).csv \
	  $(if $(call shunted,$(1)),--then --study detuning $(SC_RUN_ARGS) $(CASE_ARGS.$(c)) \
	    --coupling $(COUPLING_NPZ) --free-wheel $(FREE_WHEEL_NPZ) \
	    --scenarios $(R)/scenarios/$(1).json $$(SWEEP_FLAGS) \
	    --out $(CASE_ROOT.$(c))/sweep/detuning/$(1).csv)))
endef
