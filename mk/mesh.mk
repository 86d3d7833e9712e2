# Stage mesh: the wheel(set) meshes, their measured area/volume/mass, Fig 0.
# Each .msh is written together with its record <name>.json (same recipe).

MESH_DEPS := geometry/wheel.toml geometry/wheel.py geometry/__init__.py pipeline/modal/mesh.py $(COMMON)
MESH_GEOM := geometry/wheel.toml

$(R)/mesh/wheel_section.msh: $(MESH_DEPS) | $(ENV) ## 2D meridional section of the free wheel (P2)
	$(PY) -m pipeline.modal.mesh --geometry $(MESH_GEOM) --kind section --out $@

$(R)/mesh/wheelset_section.msh: $(MESH_DEPS) | $(ENV) ## 2D section of the free wheelset (2 wheels + axle, P2)
	$(PY) -m pipeline.modal.mesh --geometry $(MESH_GEOM) --kind wheelset_section --out $@

$(R)/mesh/wheel_solid.msh: $(MESH_DEPS) | $(ENV) ## 3D free wheel (P2 tetrahedra)
	nice $(PY) -m pipeline.modal.mesh --geometry $(MESH_GEOM) --kind solid --out $@

$(R)/mesh/summary.json: $(R)/mesh/wheel_section.msh $(R)/mesh/wheelset_section.msh \
                        $(R)/mesh/wheel_solid.msh $(MESH_DEPS) | $(ENV) ## mesh sizes, section area, wheel volume and mass
	$(PY) -m pipeline.modal.mesh --geometry $(MESH_GEOM) --kind summary --out $@

$(FIG)/fig00_wheel_section.png: $(MESH_DEPS) | $(ENV) ## Fig 0: the wheel section with its named faces
	$(PY) -m pipeline.modal.mesh --geometry $(MESH_GEOM) --kind figure --out $@

ALL_TARGETS += $(R)/mesh/summary.json $(FIG)/fig00_wheel_section.png
