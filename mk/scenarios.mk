# Shunt scenarios (paper §4.2): per scenario, the resolved circuits and the
# wheel + circuit state space (both independent of the operating point); the
# transients, acoustics, comparison and sweeps of each operating case are in
# mk/cases/ (chain.mk includes the rest).
#
# Chain of scenario s (params/scenarios/s.toml), per operating case root <c>:
#   s.toml (+ piezo/summary.json, coupling.npz)   -> scenarios/s.json
#   scenarios/s.json + modes + piezo/coupling.npz -> coupled/s/wheel_ss.npz
#   scenarios/s.json + modes + track + curving    -> <c>/squeal/s/response.npz, contact.npz
#   <c>/squeal/s/response.npz + modes             -> <c>/acoustic/s/spectrum_1m.npz
#   coupled/s/wheel_ss.npz + modes + track        -> <c>/squeal_coupled/s/response.npz, contact.npz
#   <c>/squeal_coupled/s/response.npz + modes     -> <c>/acoustic_coupled/s/spectrum_1m.npz
#   the contact.npz and spectra of all of them    -> Figs 16-19, 21; <c>/scenarios/summary.json
# Editing one scenario file reruns only its chain (then the comparisons and report). The
# transients, acoustics and sweep parts of a scenario are made for both cases at once, one
# process per kind (mk/cases/scenario.mk).

SCENARIOS := baseline case1_rl_2_0 case2_rl_3_0 case3_r_2_0 case4_rl_multi
SHUNTED   := $(filter-out baseline,$(SCENARIOS))

SC_RESOLVED  := $(SCENARIOS:%=$(R)/scenarios/%.json)
SC_COUPLED   := $(SHUNTED:%=$(R)/coupled/%/wheel_ss.npz)
SC_FIG_NAMES := fig16_rl_single_mode_spl_velocity fig17_rl_single_mode_spectrum \
                fig18_r_and_multimode_spl_velocity fig19_r_and_multimode_spectrum \
                fig21_coupled_vs_added_damping

# Upstream results and parameter files this file and the case templates consume (rules of the other stage files).
MODES_NPZ     := $(R)/modal/modes.npz
PIEZO_SUMM    := $(R)/piezo/summary.json
COUPLING_NPZ  := $(R)/piezo/coupling.npz
TRACK_SS      := $(R)/track/statespace.npz
CURVING       := params/curving.toml

# 1. resolve: per-circuit R, L (the piezo stage's shunt design) and this scenario's added
#    damping for the paper's method (zeta_added_<m>_<n>, from the reduced piezo model with
#    the scenario's circuits)
KEEP += $(R)/scenarios/%.json $(R)/coupled/%/wheel_ss.npz
$(R)/scenarios/%.json: params/scenarios/%.toml $(SRC.scenarios.resolve) | $(ENV)
	$(PIPE) scenarios resolve --scenario $< \
	  $(if $(filter $*,$(SHUNTED)),--piezo $(PIEZO_SUMM) --coupling $(COUPLING_NPZ)) --out $@
$(SHUNTED:%=$(R)/scenarios/%.json): $(PIEZO_SUMM) $(COUPLING_NPZ)

# 4. beyond the paper: wheel + circuits as one linear state space, no added damping
FREE_WHEEL_NPZ := $(R)/modal/modes_free_wheel.npz
$(R)/coupled/%/wheel_ss.npz: $(R)/scenarios/%.json $(MODES_NPZ) $(FREE_WHEEL_NPZ) $(COUPLING_NPZ) $(CURVING) \
    $(SRC.scenarios.coupled) | $(ENV)
	$(PIPE) scenarios coupled --modes $(MODES_NPZ) --coupling $(COUPLING_NPZ) --resolved $< \
	  --params $(CURVING) --free-wheel $(FREE_WHEEL_NPZ) --out $@

# 6. sweeps (pipeline.squeal.sweep), one part per scenario and study: each part runs
#    serially in its own make job (make's -j runs the parts side by side), or on an
#    existing Dask cluster with `make SWEEP_SCHEDULER=tcp://host:8786 sweep`; the numbers
#    do not depend on it.
SWEEP_SCHEDULER ?=
SWEEP_GAMMA ?= 2e-3:10e-3:9
SWEEP_SPEED ?= 5:20:4
SWEEP_FLAGS = $(if $(SWEEP_SCHEDULER),--scheduler $(SWEEP_SCHEDULER),--serial)

sweep: $(foreach c,$(R) $(R)/paper_case,$(c)/sweep/curving.csv $(c)/sweep/detuning.csv) ## parameter studies, one part per scenario (both operating cases): squeal map over creepage x speed, +-5 % L detuning
.PHONY: sweep

scenarios: $(R)/paper_case/scenarios/summary.json $(R)/scenarios/summary.json ## the baseline and the four shunt scenarios of both operating cases: Figs 16-19, 21
coupled: $(SC_COUPLED) ## fully coupled wheel + circuit state spaces, one per shunted scenario
.PHONY: scenarios coupled

# the resolved scenarios are results in their own right; named here, they are not
# intermediate files (the sweep parts name them only by pattern, and make deletes an
# intermediate file at the end of the run that made it)
ALL_TARGETS += $(SC_RESOLVED)
