# ---- S5: RBCs through a narrow capillary (included by the Makefile) ----
# Three RBCs through a straight narrow section (s5_<preset>.toml), one run in
# $(RESULTS)/s5-<preset>/run/ (flowsolver's outputs, the resolved scene.toml, `done`), until
# the 1st RBC's centre has left the narrow section by S5_PAST um; then the report
# (s5.py, here): s5.csv, s5.md, s5_series.png (DI, mean velocity, rear depth against time)
# and s5_frames.png (a strip of side views, S5_FRAMES of them).
#   make -C pipelines s5-quick | s5     [S5_PAST=5] [S5_FRAMES=6] [S5_SET="key=value ..."] [LAUNCHER=slurm]
# A run stopped half-way resumes from its checkpoint on the next make; delete the run
# directory to redo it.
S5_DIR := $(CURDIR)/s5
S5_PAST   ?= 5
S5_FRAMES ?= 6
# further flowsolver keys, e.g. S5_SET="run.end_time=0.01" (the smoke test)
S5_SET    ?=
S5_NARROW_LENGTH := 21.2
# the stop rule measures from the section's centre
S5_STOP = $(shell awk 'BEGIN { print $(S5_NARROW_LENGTH) / 2 + $(S5_PAST) }')
S5PY := $(PYTHON) $(S5_DIR)/s5.py

# $(1): preset, $(2): membrane file
define s5_rules
$(RESULTS)/s5-$(1)/run/done: $(S5_DIR)/s5_$(1).toml | $(2) $(FLOWSOLVER)
	$$(call flow_job,s5,$(2),--set capillary.narrow_length=$(S5_NARROW_LENGTH) --set run.stop_past_narrowest=$(S5_STOP) \
	  $(foreach s,$(S5_SET),--set $(s)))
$(RESULTS)/s5-$(1)/s5.md: $(RESULTS)/s5-$(1)/run/done $(S5_DIR)/s5.py $(ROOT)/scripts/runs.py
	$(S5PY) --run $(RESULTS)/s5-$(1)/run --past $(S5_PAST) --frames $(S5_FRAMES) --preset $(1)
endef
$(eval $(call s5_rules,quick,$(RESULTS)/s0-quick/rbc.h5))
$(eval $(call s5_rules,paper,$(RESULTS)/s0/rbc.h5))
.PHONY: s5 s5-quick
s5-quick: build $(RESULTS)/s5-quick/s5.md
s5: build $(RESULTS)/s5-paper/s5.md
