# ---- S2: the stenosed capillary (included by the Makefile) ----
# Plasma alone (s2_plasma_<preset>.toml: $(RESULTS)/s2-plasma, s2-plasma-quick), and five RBCs
# at the quick preset (s2_quick.toml: $(RESULTS)/s2-quick) until the 1st RBC's centre reaches
# the narrowest point, with cells.png (scripts/plot_cells.py).
#   make -C pipelines s2-quick | s2-plasma | s2-plasma-quick
S2_DIR := $(CURDIR)/s2

# ---- plasma-only flow (flowsolver) ----
# $(1): output dir, $(2): scene file
define flow_rule
$(1)/flow.h5: $(2) $(FLOWSOLVER) | build
	$(FLOWSOLVER) $(2) --set run.output_dir=$(1)
endef
$(eval $(call flow_rule,$(RESULTS)/s2-plasma,$(S2_DIR)/s2_plasma_paper.toml))
$(eval $(call flow_rule,$(RESULTS)/s2-plasma-quick,$(S2_DIR)/s2_plasma_quick.toml))

# ---- five RBCs through the stenosed capillary ----
# Through flow_run.sh (its `done` stamp when finished): a run stopped half-way (Ctrl-C, a killed
# job) resumes from its checkpoint on the next make. As the other studies' runs, it does not
# depend on the solver binary (a rebuild discards no run), and rbc.h5 changes only with its cells.
$(RESULTS)/s2-quick/done: $(S2_DIR)/s2_quick.toml $(RESULTS)/s0-quick/rbc.h5 | build $(FLOWSOLVER)
	$(ROOT)/scripts/flow_run.sh $(FLOWSOLVER) $(@D) $< $(RESULTS)/s0-quick/rbc.h5
$(RESULTS)/s2-quick/cells.png: $(RESULTS)/s2-quick/done $(ROOT)/scripts/plot_cells.py
	$(PYTHON) $(ROOT)/scripts/plot_cells.py $(<D) $@

.PHONY: s2-plasma s2-plasma-quick s2-quick
s2-plasma: build $(RESULTS)/s2-plasma/flow.h5
s2-plasma-quick: build $(RESULTS)/s2-plasma-quick/flow.h5
s2-quick: build $(RESULTS)/s2-quick/cells.png
