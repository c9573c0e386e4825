# ---- S0: the rest shape (included by the Makefile) ----
# shapegen's rest shape and its profile plot, in $(RESULTS)/s0 (paper preset, s0_paper.toml),
# $(RESULTS)/s0-quick (s0_quick.toml) and $(RESULTS)/s0-published (the published bending form).
#   make -C pipelines s0 | s0-quick | s0-published
# The membrane files here are the inputs of S1-S6 (and s0_*.toml of S7's rest shapes).
S0_DIR := $(CURDIR)/s0

# shapegen runs when its config or binary is newer than the stamp rbc.h5.checked, which each run
# touches, or when rbc.h5 is missing; it replaces rbc.h5 only when the cells change (else the file
# keeps its bytes and time stamp, and shapegen's log says so), so a rebuilt shapegen (every commit
# relinks it) that makes the same cells leaves what depends on rbc.h5 up to date, and a stopped
# run resumes. Downstream rules depend on rbc.h5 itself.
# $(1): output dir, $(2): config file, $(3): extra overrides
define shapegen_rule
$(1)/rbc.h5.checked: $(2) $(SHAPEGEN) $$(if $$(wildcard $(1)/rbc.h5),,s0-membrane-missing) | build
	$(SHAPEGEN) $(2) --set output.dir=$(1) $(3)$(if $(MEMBRANE_SET), $(MEMBRANE_SET))
	touch $$@
$(1)/rbc.h5: $(1)/rbc.h5.checked ;
$(1)/rbc_profile.png: $(1)/rbc.h5 $(ROOT)/scripts/plot_profile.py
	$(PYTHON) $(ROOT)/scripts/plot_profile.py $(1)/rbc_profile.csv $(1)/rbc_energy.csv $$@
endef
$(eval $(call shapegen_rule,$(RESULTS)/s0,$(S0_DIR)/s0_paper.toml,))
$(eval $(call shapegen_rule,$(RESULTS)/s0-quick,$(S0_DIR)/s0_quick.toml,))
$(eval $(call shapegen_rule,$(RESULTS)/s0-published,$(S0_DIR)/s0_paper.toml,--set membrane.bending=published))

.PHONY: s0 s0-quick s0-published s0-membrane-missing
s0-membrane-missing: ;
s0: build $(RESULTS)/s0/rbc_profile.png
s0-quick: build $(RESULTS)/s0-quick/rbc_profile.png
s0-published: build $(RESULTS)/s0-published/rbc_profile.png
