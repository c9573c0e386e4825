# ---- S6: the critical stenosis diameter (included by the Makefile) ----
# One run per (p_in, d_c) in $(RESULTS)/s6-<preset>/p_<p>/d_<d>/, then, per pressure, the
# bisection between the largest diameter not passed and the smallest passed (each step a real
# run, through the same launcher), then the report (s6.py, here):
#   make -C pipelines s6-quick | s6        [S6_PRESSURES="1000 500"] [S6_DIAMETERS="..."] [-j N]
#   make -C pipelines s6-quick LAUNCHER=slurm [SLURM_PARTITION=... SLURM_TIME=... ...]
# A run stopped half-way resumes from its checkpoint on the next make; a run that has its
# `done` stamp is not run again (delete the run directory to redo it). The runs do not depend
# on the solver binary or the membrane file (a rebuild, or shapegen rerun after a new commit,
# does not redo a sweep of hours); the report lists the versions that made them and flags a mix.
S6_DIR := $(CURDIR)/s6
S6_DIAMETERS ?= 8.4 7.6 6.8 6.0 5.2 4.4 3.6 2.8
S6_PRESSURES ?= 500 1000 1500 2000 2500
S6_TOL       ?= 0.1
# T_max at 1000 Pa (ms), scaled by 1000 / p_in: 4x the 1st RBC's unobstructed outlet time at
# the quick preset (0.6 ms at 1000 Pa: 37.8 um at the S2 speed, 64 um/ms), README "S6"
S6_TMAX      ?= 2.4
# corner radius (um); empty: R = d_i - d_c (SCENARIOS.md)
S6_R         ?=
# exponent b of the fit t = t_inf + a / (d_c - d*)^b: a number, or free
S6_FIT_B     ?= 1
# set S6_BISECT=0 to report the grid only
S6_BISECT    ?= 1
# sph.background_pressure (Pa) of every run; empty: p_in (README "S6": the tensile instability)
S6_PB        ?=
# further flowsolver keys for every run, e.g. S6_SET="run.vtk=false"
S6_SET       ?=
# an earlier report's times.csv (e.g. pipelines/s6/results/quick/times.csv): its rows count for the runs whose
# directories are not in this study (raw outputs gone), so the grid runs it covers are not run
# again; the report marks them (source column)
S6_PREVIOUS  ?=
# 1: count S6_PREVIOUS rows whatever version made them (default: only the rows of this version)
S6_PREVIOUS_ANY_VERSION ?=
LAUNCHER     ?= local
RUN_THREADS  ?= 2
# pressures bisected at once: 1 on the local shell, all under Slurm
S6_JOBS      ?= $(if $(filter slurm,$(LAUNCHER)),$(words $(S6_PRESSURES)),1)
# bisection levels per wave: each wave runs the 2^L - 1 midpoints of the next L levels at once
# (1: one run at a time; 3 on a cluster: the grid's 0.8 um bracket to 0.1 um in one wave of
# up to 7 runs instead of three waves of one, for about 7/3 the bisection's run time)
S6_BISECT_LEVELS ?= 1
export LAUNCHER RUN_THREADS SLURM_PARTITION SLURM_ACCOUNT SLURM_TIME SLURM_MEM SLURM_EXTRA SLURM_POLL

S6PY := $(PYTHON) $(S6_DIR)/s6.py

# The lists in canonical form, once (canon_list, Makefile): two spellings of one value would be
# two targets for one run directory
$(eval $(call canon_list,S6_PRESSURES))
$(eval $(call canon_list,S6_DIAMETERS))

# $(1): preset (quick | paper | smoke), $(2): membrane file (the bisection's runs need it even
# when S6_DIAMETERS is empty, e.g. a bisection from S6_PREVIOUS alone)
define s6_preset
S6_ARGS_$(1) = --study $(RESULTS)/s6-$(1) --scene $(S6_DIR)/s6_$(1).toml --membrane $(2) \
  --solver $(FLOWSOLVER) --tmax $(S6_TMAX) $(if $(S6_R),--corner-radius $(S6_R)) $(if $(S6_PB),--background-pressure $(S6_PB)) $(foreach s,$(S6_SET),--set $(s))
$(RESULTS)/s6-$(1)/critical_diameter.csv: $(foreach p,$(S6_PRESSURES),$(foreach d,$(S6_DIAMETERS),$(RESULTS)/s6-$(1)/p_$(p)/d_$(d)/done)) $(S6_DIR)/s6.py FORCE $(if $(filter 1,$(S6_BISECT)),| $(2) $(FLOWSOLVER))
	$(if $(filter 1,$(S6_BISECT)),$(S6PY) bisect $$(S6_ARGS_$(1)) --pressures "$(S6_PRESSURES)" --tol $(S6_TOL) --jobs $(S6_JOBS) --levels $(S6_BISECT_LEVELS) $(if $(S6_PREVIOUS),--previous $(abspath $(S6_PREVIOUS)) $(if $(filter 1,$(S6_PREVIOUS_ANY_VERSION)),--previous-any-version)))
	$(S6PY) report --study $(RESULTS)/s6-$(1) --pressures "$(S6_PRESSURES)" --tol $(S6_TOL) --preset $(1) --fit-b $(S6_FIT_B) $(if $(S6_PREVIOUS),--previous $(abspath $(S6_PREVIOUS)) $(if $(filter 1,$(S6_PREVIOUS_ANY_VERSION)),--previous-any-version))
endef
# $(1): preset, $(2): membrane file, $(3): p_in, $(4): d_c
define s6_run
$(RESULTS)/s6-$(1)/p_$(3)/d_$(4)/done: $(S6_DIR)/s6_$(1).toml | $(2) $(FLOWSOLVER)
	$(S6PY) run $$(S6_ARGS_$(1)) --pressure $(3) --diameter $(4) $(if $(S6_PREVIOUS),--previous $(abspath $(S6_PREVIOUS)) $(if $(filter 1,$(S6_PREVIOUS_ANY_VERSION)),--previous-any-version))
endef
S6_MEMBRANE_quick := $(RESULTS)/s0-quick/rbc.h5
S6_MEMBRANE_smoke := $(RESULTS)/s0-quick/rbc.h5
S6_MEMBRANE_paper := $(RESULTS)/s0/rbc.h5
$(foreach pr,quick paper smoke,$(eval $(call s6_preset,$(pr),$(S6_MEMBRANE_$(pr))))\
  $(foreach p,$(S6_PRESSURES),$(foreach d,$(S6_DIAMETERS),$(eval $(call s6_run,$(pr),$(S6_MEMBRANE_$(pr)),$(p),$(d))))))
.PHONY: s6 s6-quick s6-smoke FORCE
FORCE:
s6-quick: build $(RESULTS)/s6-quick/critical_diameter.csv
s6: build $(RESULTS)/s6-paper/critical_diameter.csv
s6-smoke: build $(RESULTS)/s6-smoke/critical_diameter.csv
