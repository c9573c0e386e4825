# ---- S7: optical-tweezers stretching, force-extension curves (included by the Makefile) ----
# One directory per K_S factor in $(RESULTS)/s7-<preset>/ks_<factor>/: shapegen's rest shape
# with K_S = factor x S7_KS_BASE (the other moduli as the preset), then the stretch tool on it;
# then the report (s7.py, here): s7.csv, s7.md, s7_diameters.png.
#   make -C pipelines s7-quick | s7     [S7_KS_FACTORS="1 5 10 20"] [S7_FORCE_MAX=200] [S7_STEPS=10] [-j N]
S7_DIR := $(CURDIR)/s7
# the factors scale K_S (seed) or the WLC-POW springs' mu0 (MEMBRANE=physiological: S7_MU0_BASE)
S7_KS_FACTORS ?= $(if $(MEMBRANE_SET),0.5 1,1 5 10 20)
S7_MU0_BASE   ?= 6.3e-6
$(eval $(call canon_list,S7_KS_FACTORS))
S7_KS_BASE    ?= 1e-6
S7_FORCE_MAX  ?= 200
S7_STEPS      ?= 10
S7_CONTACT    ?= 2.0
STRETCH := $(BUILD)/stretch/stretch
S7PY := $(PYTHON) $(S7_DIR)/s7.py

# $(1): preset (quick | paper), $(2): shapegen config, $(3): K_S factor
define s7_case
$(RESULTS)/s7-$(1)/ks_$(3)/rbc.h5: $(2) | $(SHAPEGEN)
	mkdir -p $$(@D) && $(SHAPEGEN) $(2) --set output.dir=$$(@D) $(if $(MEMBRANE_SET),$(MEMBRANE_SET) --set membrane.mu0=$$$$($(PYTHON) -c 'print(repr(float("$(3)") * float("$(S7_MU0_BASE)")))'),--set membrane.K_S=$$$$($(PYTHON) -c 'print(repr(float("$(3)") * float("$(S7_KS_BASE)")))')) >$$(@D)/shapegen.log
$(RESULTS)/s7-$(1)/ks_$(3)/stretch.csv: $(RESULTS)/s7-$(1)/ks_$(3)/rbc.h5 | $(STRETCH)
	$(STRETCH) --set input.membrane=$$< --set output.dir=$$(@D) --set load.force_max=$(S7_FORCE_MAX) \
	  --set load.steps=$(S7_STEPS) --set load.contact_diameter=$(S7_CONTACT)
endef
# $(1): preset
define s7_report
$(RESULTS)/s7-$(1)/s7.md: $(foreach f,$(S7_KS_FACTORS),$(RESULTS)/s7-$(1)/ks_$(f)/stretch.csv) $(S7_DIR)/s7.py
	$(S7PY) --study $(RESULTS)/s7-$(1) --factors "$(S7_KS_FACTORS)" --preset $(1)
endef
$(foreach f,$(S7_KS_FACTORS),$(eval $(call s7_case,quick,$(S0_DIR)/s0_quick.toml,$(f)))\
  $(eval $(call s7_case,paper,$(S0_DIR)/s0_paper.toml,$(f))))
$(eval $(call s7_report,quick))
$(eval $(call s7_report,paper))
$(STRETCH): | build ;
.PHONY: s7 s7-quick
s7-quick: build $(RESULTS)/s7-quick/s7.md
s7: build $(RESULTS)/s7-paper/s7.md
