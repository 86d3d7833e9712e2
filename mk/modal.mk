# Stage modal (paper §2.1, §3, eq 1-3, Figs 9-10): axisymmetric Fourier-harmonic
# modes of the free wheelset (production), the free wheel and the clamped wheel;
# mode files, ParaView file and summary in one recipe; each figure its own rule.

MODAL_IN     := $(R)/mesh/wheelset_section.msh $(R)/mesh/wheel_section.msh geometry/wheel.toml \
                params/materials.toml
MODAL_ARGS   := --wheelset $(R)/mesh/wheelset_section.msh --wheel $(R)/mesh/wheel_section.msh \
                --geometry geometry/wheel.toml
MODAL_OUT    := $(R)/modal/modes.npz $(R)/modal/modes_free_wheel.npz $(R)/modal/modes_clamped.npz \
                $(R)/modal/modes_section.vtu $(R)/modal/summary.json
MODAL_FIGS   := $(FIG)/fig09_axial_modes.png $(FIG)/fig10_mobility.png

# (the members of a grouped rule are listed for .PRECIOUS, see the Makefile)
GROUPED += $(MODAL_OUT)
$(MODAL_OUT) &: $(MODAL_IN) $(SRC.modal.run) | $(ENV)
	nice $(PIPE) modal run $(MODAL_ARGS) --out $(R)/modal

$(FIG)/fig09_axial_modes.png: $(R)/modal/modes.npz $(SRC.modal.fig09) | $(ENV) ## Fig 9: axial modes (m, 0) of wheel 1
	$(PIPE) modal fig09 --modes $< --out $@

$(FIG)/fig10_mobility.png: $(R)/modal/modes.npz $(SRC.modal.fig10) | $(ENV) ## Fig 10: contact-point mobility
	$(PIPE) modal fig10 --modes $< --out $@

modal: $(R)/modal/summary.json $(MODAL_FIGS) ## bare wheel(set) modes to 6 kHz, Figs 9-10
.PHONY: modal

# h- and p-refinement of (0,0), (2,0), (3,0), (4,0) of the free wheelset (meshes built beside the output)
$(R)/modal/convergence_axisym.json: geometry/wheel.toml params/materials.toml \
  $(SRC.modal.convergence) | $(ENV) ## modal: axisymmetric h/p convergence study
	nice $(PIPE) modal convergence --geometry geometry/wheel.toml --out $@

$(FIG)/fig_conv_axisym.png: $(R)/modal/convergence_axisym.json $(SRC.modal.fig-conv-axisym) | $(ENV) ## the axisymmetric convergence figure
	$(PIPE) modal fig-conv-axisym --convergence $< --out $@

# Rewrites the calibration knobs of geometry/wheel.toml (a source file): run by hand
modal-calibrate: $(SRC.modal.calibrate) | $(ENV) ## REWRITES geometry/wheel.toml (web.thickness_hub_m, rim.depth_m) so (2,0), (3,0) of the free wheelset hit the paper's values (~1 min)
	nice $(PIPE) modal calibrate --geometry geometry/wheel.toml
.PHONY: modal-calibrate

# The same free wheelset to 10 kHz, for the squeal stage's mode-count study (make convergence)
KEEP += $(R)/modal/modes_10khz/modes.npz
$(R)/modal/modes_10khz/modes.npz: $(MODAL_IN) $(SRC.modal.run) | $(ENV)
	nice $(PIPE) modal run $(MODAL_ARGS) --f-max 10000 --out $(R)/modal/modes_10khz

ALL_TARGETS  += $(R)/modal/summary.json $(MODAL_FIGS)
CONV_TARGETS += $(R)/modal/convergence_axisym.json $(FIG)/fig_conv_axisym.png
