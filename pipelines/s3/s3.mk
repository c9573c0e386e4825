# ---- S3: effect of the initial position (included by the Makefile) ----
# One RBC in the S2 capillary per l1 of S3_L1S, one run directory each in
# $(RESULTS)/s3-<preset>/l1_<l1>/ (flowsolver's outputs, the resolved scene.toml, `done`),
# each run until the cell's centre is S3_PAST um past the narrowest point; then the report
# (s3.py, here): s3.csv, s3.md, s3_di.png.
#   make -C pipelines s3-quick | s3     [S3_L1S="3.4 11.4 19.4"] [S3_PAST=10] [-j N] [LAUNCHER=slurm]
# A run stopped half-way resumes from its checkpoint on the next make; the runs do not depend
# on the solver binary or the membrane file (a rebuild does not redo them; delete a run
# directory to redo it).
S3_DIR := $(CURDIR)/s3
S3_L1S  ?= 3.4 11.4 19.4
$(eval $(call canon_list,S3_L1S))
S3_PAST ?= 10
# further flowsolver keys for every run, e.g. S3_SET="run.vtk=false"
S3_SET  ?=
S3PY := $(PYTHON) $(S3_DIR)/s3.py

# $(1): preset, $(2): membrane file, $(3): l1
define s3_run
$(RESULTS)/s3-$(1)/l1_$(3)/done: $(S3_DIR)/s3_$(1).toml | $(2) $(FLOWSOLVER)
	$$(call flow_job,s3,$(2),--set cells.l1=$(3) --set run.stop_past_narrowest=$(S3_PAST) $(foreach s,$(S3_SET),--set $(s)))
endef
# $(1): preset
define s3_report
$(RESULTS)/s3-$(1)/s3.md: $(foreach l,$(S3_L1S),$(RESULTS)/s3-$(1)/l1_$(l)/done) $(S3_DIR)/s3.py
	$(S3PY) --study $(RESULTS)/s3-$(1) --l1s "$(S3_L1S)" --past $(S3_PAST) --preset $(1)
endef
S3_MEMBRANE_quick := $(RESULTS)/s0-quick/rbc.h5
S3_MEMBRANE_paper := $(RESULTS)/s0/rbc.h5
$(foreach pr,quick paper,$(eval $(call s3_report,$(pr)))\
  $(foreach l,$(S3_L1S),$(eval $(call s3_run,$(pr),$(S3_MEMBRANE_$(pr)),$(l)))))
.PHONY: s3 s3-quick
s3-quick: build $(RESULTS)/s3-quick/s3.md
s3: build $(RESULTS)/s3-paper/s3.md
