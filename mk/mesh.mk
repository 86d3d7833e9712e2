# Stage mesh: the wheel(set) meshes, their measured area/volume/mass, Fig 0.
# Each .msh is written together with its record <name>.json (same recipe).

MESH_GEOM := geometry/wheel.toml

KEEP += $(R)/mesh/wheel_section.msh $(R)/mesh/wheelset_section.msh $(R)/mesh/wheel_solid.msh
$(R)/mesh/wheel_section.msh: $(MESH_GEOM) params/materials.toml $(SRC.modal.mesh) | $(ENV) ## 2D meridional section of the free wheel (P2)
	$(PIPE) modal mesh --geometry $(MESH_GEOM) --kind section --out $@

$(R)/mesh/wheelset_section.msh: $(MESH_GEOM) params/materials.toml $(SRC.modal.mesh) | $(ENV) ## 2D section of the free wheelset (2 wheels + axle, P2)
	$(PIPE) modal mesh --geometry $(MESH_GEOM) --kind wheelset_section --out $@

# the 3D wheel of the verification (mk/modal3d.mk); SOLID_H (m) overrides its bulk element
# size (the coarse test of `make verify`); empty: geometry/wheel.toml's [mesh] solid sizes
SOLID_H ?=
$(R)/mesh/wheel_solid.msh: $(MESH_GEOM) params/materials.toml $(SRC.modal.mesh) | $(ENV) ## 3D free wheel (P2 tetrahedra), for make verify
	nice $(PIPE) modal mesh --geometry $(MESH_GEOM) --kind solid --out $@ $(if $(SOLID_H),--h $(SOLID_H))

$(R)/mesh/summary.json: $(R)/mesh/wheel_section.msh $(R)/mesh/wheelset_section.msh $(MESH_GEOM) params/materials.toml $(SRC.modal.mesh-summary) | $(ENV) ## mesh sizes, section area, wheel volume and mass
	$(PIPE) modal mesh-summary --geometry $(MESH_GEOM) --out $@

$(FIG)/fig00_wheel_section.png: $(MESH_GEOM) $(SRC.modal.fig00) | $(ENV) ## Fig 0: the wheel section with its named faces
	$(PIPE) modal fig00 --geometry $(MESH_GEOM) --out $@

ALL_TARGETS += $(R)/mesh/summary.json $(FIG)/fig00_wheel_section.png
