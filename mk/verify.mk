# `make verify`: the independent checks that no figure or table of `make all` reads and
# that cost the most, each with its tolerance:
#   - the full 3D model of the wheel against the axisymmetric one (mk/modal3d.mk): every
#     classified mode below MODAL3D_FMAX within VERIFY_TOL_3D, free and hub-clamped;
#   - the full-FE shunted receptance against the reduced modal model of the piezo stage:
#     the very stage of `make all` (same mesh, same modes), run again with the full-FE
#     check at VERIFY_FULL_FE_POINTS frequencies per mode, within VERIFY_TOL_DB; and Fig 7
#     drawn with it.
# `report verify` writes results/verify/summary.json only when every check passes (else
# failed.json, and make fails). `make test` runs this target on coarse meshes
# (tests/test_verify.py).

VERIFY_TOL_3D         ?= 0.005
VERIFY_TOL_DB         ?= 1.0
VERIFY_FULL_FE_POINTS ?= 3
VERIFY_PIEZO_OUT := $(R)/verify/piezo/coupling.npz $(R)/verify/piezo/response.npz \
                    $(R)/verify/piezo/tables.json $(R)/verify/piezo/summary.json

# (the members of a grouped rule are listed for .PRECIOUS, see the Makefile)
GROUPED += $(VERIFY_PIEZO_OUT)
$(VERIFY_PIEZO_OUT) &: $(PIEZO_PARAMS) $(SRC.piezo.run) | $(ENV)
	nice $(PIPE) piezo run $(PIEZO_MODEL) --full-fe-points $(VERIFY_FULL_FE_POINTS) \
	  --out $(R)/verify/piezo/coupling.npz

$(R)/verify/figures/fig07_shunted_response.png: $(R)/verify/piezo/response.npz \
    $(R)/verify/piezo/tables.json $(SRC.piezo.fig07) | $(ENV) ## Fig 7 with the full-FE check beside the reduced model
	$(PIPE) piezo fig07 --response $(R)/verify/piezo/response.npz \
	  --tables $(R)/verify/piezo/tables.json --out $@

$(R)/verify/summary.json: $(MODAL3D_OUT) $(R)/verify/piezo/summary.json $(SRC.report.verify) | $(ENV)
	$(PIPE) report verify --modal3d $(R)/modal3d/summary.json --piezo $(R)/verify/piezo/summary.json \
	  --tol-3d $(VERIFY_TOL_3D) --tol-db $(VERIFY_TOL_DB) --out $@

VERIFY_TARGETS += $(VERIFY_PIEZO_OUT) $(R)/verify/figures/fig07_shunted_response.png \
                  $(R)/verify/summary.json

verify: $(VERIFY_TARGETS) ## the 3D modal check and the full-FE piezo check, with verdicts in results/verify/summary.json (~9 min, 11 GB; not part of make all)
.PHONY: verify
