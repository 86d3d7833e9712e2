# Squeal regimes (`squeal regimes`, pipeline/squeal/regimes.py): the linearised squeal
# system over the friction slope at Table 1's state x the lateral rail model (head roll,
# bending only, rigid) x the shunt state (none; each scenario by the paper's added damping
# and with its circuits as states). Which root grows fastest, who leads it (wheel or
# rail), where squeal stops; the as-printed and the paper case marked. Fig 24.
#
# (This file is read before mk/scenarios.mk: paths are spelled out here.)

REGIMES_SCEN := case1_rl_2_0 case2_rl_3_0 case3_r_2_0 case4_rl_multi
REGIMES_BASE := $(R)/modal/modes.npz $(R)/track/statespace.npz params/curving.toml \
                params/paper_case.toml
REGIMES_IN   := $(REGIMES_BASE) $(REGIMES_SCEN:%=$(R)/scenarios/%.json) \
                $(REGIMES_SCEN:%=$(R)/coupled/%/wheel_ss.npz)
REGIMES_ARGS := --modes $(R)/modal/modes.npz --track $(R)/track/statespace.npz \
                --params params/curving.toml --operating-point params/paper_case.toml
# one part per shunt group: none (no shunt) first, then each scenario (added damping and
# circuits as states), so that editing one scenario recomputes only its group; each part
# in one process (make runs the parts and the other recipes side by side)
REGIMES_PARTS := $(foreach g,none $(REGIMES_SCEN),$(R)/regimes/parts/$(g).json)

$(R)/regimes/parts/none.json: $(REGIMES_BASE) $(SRC.squeal.regimes-part) | $(ENV)
	nice $(PIPE) squeal regimes-part $(REGIMES_ARGS) --workers 1 --out $@
KEEP += $(R)/regimes/parts/%.json
$(R)/regimes/parts/%.json: $(REGIMES_BASE) $(R)/scenarios/%.json $(R)/coupled/%/wheel_ss.npz \
    $(SRC.squeal.regimes-part) | $(ENV)
	nice $(PIPE) squeal regimes-part $(REGIMES_ARGS) --workers 1 --scenario $* --results $(R) \
	  --out $@

# (the members of a grouped rule are listed for .PRECIOUS, see the Makefile)
GROUPED += $(R)/regimes/map.json $(R)/regimes/summary.json
$(R)/regimes/map.json $(R)/regimes/summary.json &: $(REGIMES_PARTS) $(R)/modal/modes.npz \
    params/curving.toml params/paper_case.toml $(SRC.squeal.regimes) | $(ENV)
	$(PIPE) squeal regimes --modes $(R)/modal/modes.npz --params params/curving.toml \
	  --operating-point params/paper_case.toml --parts $(REGIMES_PARTS) --out $(R)/regimes

$(FIG)/fig24_squeal_regimes.png: $(R)/regimes/map.json $(SRC.squeal.fig24) | $(ENV)
	$(PIPE) squeal fig24 --map $< --out $@

regimes: $(R)/regimes/summary.json $(FIG)/fig24_squeal_regimes.png ## squeal regime map (linear, ~1 min): slope x rail model x shunt state, Fig 24
.PHONY: regimes

# make bench: the whole map, timed
$(R)/bench/regimes.json: $(REGIMES_IN) $(SRC.squeal.regimes) | $(ENV) ## regimes: wall time of the whole map
	nice $(PIPE) squeal regimes $(REGIMES_ARGS) --results $(R) --scenarios $(REGIMES_SCEN) \
	  --out $(R)/bench/regimes_run --bench $@

ALL_TARGETS   += $(R)/regimes/summary.json $(FIG)/fig24_squeal_regimes.png
BENCH_TARGETS += $(R)/bench/regimes.json
