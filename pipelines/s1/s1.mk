# ---- S1: one RBC in linear shear flow, one run per shear stress (included by the Makefile) ----
# Each run writes $(RESULTS)/s1-<preset>/tau_<tau>/ and, when finished, a `done` stamp; a run
# stopped half-way (Ctrl-C, a killed job) resumes from its checkpoint on the next make. Then
# the summary (s1_summary.py): s1.csv, s1.md, s1.png.
#   make -C pipelines s1-quick | s1     [S1_TAUS="5 10"] [S1_STRAIN=3] [-j N]
S1_DIR := $(CURDIR)/s1
S1_TAUS   ?= 0.5 1 2 3 5 10
S1_STRAIN ?= 3
$(eval $(call canon_list,S1_TAUS))
# $(1): preset (quick | paper), $(2): membrane file
define s1_rule
$(RESULTS)/s1-$(1)/tau_%/done: $(S1_DIR)/s1_$(1).toml $(2) $(FLOWSOLVER) $(ROOT)/scripts/flow_run.sh | build
	$(ROOT)/scripts/flow_run.sh $(FLOWSOLVER) $$(@D) $$< $(2) --set channel.shear_stress=$$* --set run.end_strain=$(S1_STRAIN)
$(RESULTS)/s1-$(1)/s1.png: $(foreach t,$(S1_TAUS),$(RESULTS)/s1-$(1)/tau_$(t)/done) $(S1_DIR)/s1_summary.py
	$(PYTHON) $(S1_DIR)/s1_summary.py $(RESULTS)/s1-$(1)/s1 $(foreach t,$(S1_TAUS),$(RESULTS)/s1-$(1)/tau_$(t))
endef
$(eval $(call s1_rule,quick,$(RESULTS)/s0-quick/rbc.h5))
$(eval $(call s1_rule,paper,$(RESULTS)/s0/rbc.h5))
.PRECIOUS: $(RESULTS)/s1-quick/tau_%/done $(RESULTS)/s1-paper/tau_%/done
.PHONY: s1 s1-quick
s1-quick: build $(RESULTS)/s1-quick/s1.png
s1: build $(RESULTS)/s1-paper/s1.png
