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

# ---- S1 by capillary number Ca and viscosity ratio lambda (issue #36) ----
#   make -C pipelines s1-ca-quick | s1-ca   S1_CA="0.1 0.3 1 3" S1_LAMBDA="0.2 5" [S1_STRAIN=60] [MEMBRANE=...]
# One run per (Ca, lambda) in $(RESULTS)/s1-<preset>/ca_<Ca>_lambda_<lambda>/: the shear stress
# tau = Ca mu / R and the cytoplasm's viscosity lambda x the plasma's (s1_case.py, from the
# membrane file and the scene), until tank-treading is steady (run.stop_when =
# tank_treading_steady), S1_STRAIN the cap. Then s1_summary.py: s1_ca.{csv,md,png} and
# s1_ca_ca.png (the measures against Ca, one curve per lambda).
S1_CA     ?= 0.1 0.3 1 3
S1_LAMBDA ?= 0.2 5
$(eval $(call canon_list,S1_CA))
$(eval $(call canon_list,S1_LAMBDA))
# $(1): preset, $(2): membrane file, $(3): Ca, $(4): lambda
define s1_ca_run
$(RESULTS)/s1-$(1)/ca_$(3)_lambda_$(4)/done: $(S1_DIR)/s1_$(1).toml $(2) $(FLOWSOLVER) $(ROOT)/scripts/flow_run.sh $(S1_DIR)/s1_case.py | build
	set -e; keys=$$$$($(PYTHON) $(S1_DIR)/s1_case.py $(2) $(S1_DIR)/s1_$(1).toml $(3) $(4)); \
	$(ROOT)/scripts/flow_run.sh $(FLOWSOLVER) $$(@D) $$< $(2) $$$$keys --set run.end_strain=$(S1_STRAIN) --set run.stop_when=tank_treading_steady
endef
define s1_ca_rule
$(foreach c,$(S1_CA),$(foreach l,$(S1_LAMBDA),$(eval $(call s1_ca_run,$(1),$(2),$(c),$(l)))))
$(RESULTS)/s1-$(1)/s1_ca.png: $(foreach c,$(S1_CA),$(foreach l,$(S1_LAMBDA),$(RESULTS)/s1-$(1)/ca_$(c)_lambda_$(l)/done)) $(S1_DIR)/s1_summary.py $(S1_DIR)/s1_case.py
	$(PYTHON) $(S1_DIR)/s1_summary.py $(RESULTS)/s1-$(1)/s1_ca $(foreach c,$(S1_CA),$(foreach l,$(S1_LAMBDA),$(RESULTS)/s1-$(1)/ca_$(c)_lambda_$(l)))
endef
$(eval $(call s1_ca_rule,quick,$(RESULTS)/s0-quick/rbc.h5))
$(eval $(call s1_ca_rule,paper,$(RESULTS)/s0/rbc.h5))
.PHONY: s1-ca s1-ca-quick
s1-ca-quick: build $(RESULTS)/s1-quick/s1_ca.png
s1-ca: build $(RESULTS)/s1-paper/s1_ca.png
.PRECIOUS: $(RESULTS)/s1-quick/tau_%/done $(RESULTS)/s1-paper/tau_%/done
.PHONY: s1 s1-quick
s1-quick: build $(RESULTS)/s1-quick/s1.png
s1: build $(RESULTS)/s1-paper/s1.png
