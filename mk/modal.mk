# Stage modal (issue 2, paper §2.1, §3, eq 1-3, Figs 9-10): axisymmetric
# Fourier-harmonic modes of the free wheelset (production), the free wheel and
# the clamped wheel; mode files, ParaView file and summary in one recipe.

MODAL_DEPS   := pipeline/modal/axisym.py pipeline/core/forms.py pipeline/core/linalg.py geometry/wheel.toml $(COMMON)
MODAL_MESHES := $(R)/mesh/wheelset_section.msh $(R)/mesh/wheel_section.msh
MODAL_OUT    := $(R)/modal/modes.npz $(R)/modal/modes_free_wheel.npz $(R)/modal/modes_clamped.npz \
                $(R)/modal/modes_section.vtu $(R)/modal/summary.json
MODAL_FIGS   := $(FIG)/fig09_axial_modes.png $(FIG)/fig10_mobility.png

# (the members of a grouped rule are listed for .PRECIOUS, see the Makefile)
GROUPED += $(MODAL_OUT)
$(MODAL_OUT) &: $(MODAL_MESHES) $(MODAL_DEPS) | $(ENV)
	nice $(PY) -m pipeline.modal.axisym run --wheelset $(R)/mesh/wheelset_section.msh \
	  --wheel $(R)/mesh/wheel_section.msh --geometry geometry/wheel.toml --out-dir $(R)/modal

# (the members of a grouped rule are listed for .PRECIOUS, see the Makefile)
GROUPED += $(MODAL_FIGS)
$(MODAL_FIGS) &: $(R)/modal/modes.npz pipeline/modal/axisym.py $(COMMON) | $(ENV)
	$(PY) -m pipeline.modal.axisym figures --modes $< --fig9 $(FIG)/fig09_axial_modes.png \
	  --fig10 $(FIG)/fig10_mobility.png

modal: $(R)/modal/summary.json $(MODAL_FIGS) ## bare wheel(set) modes to 6 kHz, Figs 9-10
.PHONY: modal

# h- and p-refinement of (0,0), (2,0), (3,0), (4,0) of the free wheelset (meshes built in /tmp)
# (the members of a grouped rule are listed for .PRECIOUS, see the Makefile)
GROUPED += $(R)/modal/convergence_axisym.json $(FIG)/fig_conv_axisym.png
$(R)/modal/convergence_axisym.json $(FIG)/fig_conv_axisym.png &: pipeline/modal/axisym.py pipeline/core/forms.py \
  geometry/wheel.py geometry/wheel.toml $(COMMON) | $(ENV) ## modal: axisymmetric h/p convergence study
	nice $(PY) -m pipeline.modal.axisym convergence --geometry geometry/wheel.toml \
	  --out $(R)/modal/convergence_axisym.json --fig $(FIG)/fig_conv_axisym.png

# Rewrites the calibration knobs of geometry/wheel.toml (a source file): run by hand
modal-calibrate: | $(ENV) ## REWRITES geometry/wheel.toml (web.thickness_hub_m, rim.depth_m) so (2,0), (3,0) of the free wheelset hit 363/972 Hz (~1 min)
	nice $(PY) -m pipeline.modal.axisym calibrate --geometry geometry/wheel.toml
.PHONY: modal-calibrate

# The same free wheelset to 10 kHz, for the squeal stage's mode-count study (make convergence)
$(R)/modal/modes_10khz/modes.npz: $(MODAL_MESHES) $(MODAL_DEPS) | $(ENV)
	nice $(PY) -m pipeline.modal.axisym run --wheelset $(R)/mesh/wheelset_section.msh \
	  --wheel $(R)/mesh/wheel_section.msh --geometry geometry/wheel.toml --f-max 10000 \
	  --out-dir $(R)/modal/modes_10khz

ALL_TARGETS  += $(R)/modal/summary.json $(MODAL_FIGS)
CONV_TARGETS += $(R)/modal/convergence_axisym.json
