# ---- S4: bending stiffness (included by the Makefile) ----
# Five RBCs through d_c = 5.2 um at 500 Pa (s4_<preset>.toml), one run per factor of
# S4_FACTORS on the membrane's K_B, each in $(RESULTS)/s4-<preset>/kb_<f>/, until the 1st RBC's
# centre is S4_PAST um past the narrowest point or at S4_TMAX ms; and per factor a rest check
# with no flow for S4_REST_TIME ms in rest_kb_<f>/ (how far the cells move from the default rest
# shape when their K_B is not the one it was minimised with). Then the report (s4.py, here):
# s4.csv, s4_summary.csv, s4.md, s4_energy.png, s4_vs_kb.png, and with pvbatch (installed by
# scripts/install-deps.sh --with-paraview) s4_shapes.png, the shapes of every case at the times
# S4_FRAME_TIMES, rendered by scripts/render_cells.py.
#   make -C pipelines s4-quick | s4   [S4_FACTORS="0.1 1 10 20 30 40 50 100"] [S4_PAST=10] [S4_TMAX=3]
#                                     [S4_REST_TIME=0.05] [S4_FRAME_TIMES="0.1 0.3 0.5"] [-j N] [LAUNCHER=slurm]
S4_DIR := $(CURDIR)/s4
S4_FACTORS     ?= 0.1 1 10 20 30 40 50 100
$(eval $(call canon_list,S4_FACTORS))
S4_PAST        ?= 10
S4_TMAX        ?= 3
S4_REST_TIME   ?= 0.05
S4_FRAME_TIMES ?= 0.1 0.3 0.5
# further flowsolver keys for every run (flow and rest), e.g. S4_SET="run.vtk=false"
S4_SET         ?=
S4PY := $(PYTHON) $(S4_DIR)/s4.py
PVPATH := $(BUILD)/paraview-python/usr/lib/python3/dist-packages

# $(1): preset, $(2): membrane file, $(3): factor
define s4_run
$(RESULTS)/s4-$(1)/kb_$(3)/done: $(S4_DIR)/s4_$(1).toml | $(2) $(FLOWSOLVER)
	$$(call flow_job,s4,$(2),--set cells.kb_scale=$(3) --set run.stop_past_narrowest=$(S4_PAST) \
	  --set run.end_time=$(S4_TMAX) $(foreach s,$(S4_SET),--set $(s)))
$(RESULTS)/s4-$(1)/rest_kb_$(3)/done: $(S4_DIR)/s4_$(1).toml | $(2) $(FLOWSOLVER)
	$$(call flow_job,s4,$(2),--set cells.kb_scale=$(3) --set drive.inlet_pressure=0 \
	  --set run.stop_when=end_time --set run.end_time=$(S4_REST_TIME) --set run.vtk=false $(foreach s,$(S4_SET),--set $(s)))
endef
# $(1): preset
define s4_report
$(RESULTS)/s4-$(1)/s4.md: $(foreach f,$(S4_FACTORS),$(RESULTS)/s4-$(1)/kb_$(f)/done $(RESULTS)/s4-$(1)/rest_kb_$(f)/done) \
    $(S4_DIR)/s4.py $(ROOT)/scripts/runs.py $(ROOT)/scripts/render_cells.py | $(PVSTAMP)
	if command -v pvbatch >/dev/null && [[ -d $(PVPATH)/paraview ]]; then \
	  render() { PYTHONPATH=$(PVPATH)$${PYTHONPATH:+:$$PYTHONPATH} xvfb-run -a -s "-screen 0 1280x1024x24 -noreset" pvbatch \
	    $(ROOT)/scripts/render_cells.py $(RESULTS)/s4-$(1)/frames "$(S4_FRAME_TIMES)" \
	    $(foreach f,$(S4_FACTORS),$(RESULTS)/s4-$(1)/kb_$(f)); }; \
	  render || { echo "s4: render failed once; again" >&2; sleep 3; render; }; \
	else echo "s4: no pvbatch (scripts/install-deps.sh --with-paraview): s4_shapes.png is not made" >&2; fi
	$(S4PY) --study $(RESULTS)/s4-$(1) --factors "$(S4_FACTORS)" --past $(S4_PAST) --rest-time $(S4_REST_TIME) \
	  --frame-times "$(S4_FRAME_TIMES)" --preset $(1)
endef
S4_MEMBRANE_quick := $(RESULTS)/s0-quick/rbc.h5
S4_MEMBRANE_paper := $(RESULTS)/s0/rbc.h5
$(foreach pr,quick paper,$(eval $(call s4_report,$(pr)))\
  $(foreach f,$(S4_FACTORS),$(eval $(call s4_run,$(pr),$(S4_MEMBRANE_$(pr)),$(f)))))
.PHONY: s4 s4-quick
s4-quick: build $(RESULTS)/s4-quick/s4.md
s4: build $(RESULTS)/s4-paper/s4.md
