# Pipelines: every study from a clean machine. Never prompts; stops at the first failure.
# One folder per study, pipelines/sN/ (S0-S7): its make fragment sN.mk (included below), its
# configs sN_<preset>.toml, its analysis script and its committed result summaries results/<preset>/.
# This Makefile holds what they share: deps, build, the tests, flow_job, canon_list, demo.
#   make -C pipelines demo     install what is missing, build, run the main job (S0)
#   make -C pipelines test     install, build, run the test suite (ctest, all but the label long)
#   make -C pipelines test-long  the long tests (S2 quick with five cells; a cell blocked by a long 2.5 um section)
#   make -C pipelines s0       rest shape, paper preset (954 nodes)
#   make -C pipelines s0-quick rest shape, quick preset (600 nodes)
#   make -C pipelines s0-published   the published bending form, for comparison
#   make -C pipelines s2-plasma        plasma-only flow in the S2 capillary (paper, dp 0.4)
#   make -C pipelines s2-plasma-quick  the same at the quick preset (dp 0.5)
#   make -C pipelines s2-quick         S2, five RBCs, quick preset, until the 1st reaches the narrowest point
#   make -C pipelines s1-quick         S1, one RBC in shear flow, one run per shear stress (quick preset)
#   make -C pipelines s1               the same at the paper preset; S1_TAUS="5 10" picks the stresses,
#                                      S1_STRAIN the strain each run goes to, make -j N runs N at once
#   make -C pipelines s3-quick         S3, one RBC from three initial positions (pipelines/s3/s3.mk; S3_L1S, S3_PAST)
#   make -C pipelines s3               the same at the paper preset
#   make -C pipelines s4-quick         S4, bending stiffness: five RBCs per K_B factor, plus a rest check
#   make -C pipelines s4               (pipelines/s4/s4.mk; S4_FACTORS, S4_PAST, S4_TMAX, S4_FRAME_TIMES)
#   make -C pipelines s5-quick         S5, three RBCs through a straight narrow section; parachute or bullet
#   make -C pipelines s5               (pipelines/s5/s5.mk; S5_PAST, S5_FRAMES)
#   make -C pipelines s6-quick         S6, critical stenosis diameter: grid, bisection, fit (pipelines/s6/s6.mk;
#   make -C pipelines s6               S6_PRESSURES, S6_DIAMETERS, S6_TOL choose; LAUNCHER=slurm for a cluster)
#   make -C pipelines s7-quick         S7, optical-tweezers stretching: force-extension per K_S factor
#   make -C pipelines s7               (pipelines/s7/s7.mk; S7_KS_FACTORS, S7_FORCE_MAX, S7_STEPS)
#   make -C pipelines bench    benchmarks
SHELL := /bin/bash
.SHELLFLAGS := -euo pipefail -c
.DELETE_ON_ERROR:
.SUFFIXES:

ROOT    := $(abspath $(CURDIR)/..)
BUILD   ?= $(ROOT)/build
RESULTS ?= $(ROOT)/results
# The membrane parameter set of every study (docs/model/membrane.md): seed (the published model,
# the paper's studies) or physiological (a red cell). A physiological study runs in its own tree,
# $(RESULTS)/physiological/<study>-<preset>/, from its own rest shapes there (shapegen with
# membrane.model = physiological), so the two sets' results never mix.
MEMBRANE ?= seed
ifeq ($(filter seed physiological,$(MEMBRANE)),)
$(error MEMBRANE = "$(MEMBRANE)": expected seed or physiological)
endif
ifeq ($(MEMBRANE),physiological)
override RESULTS := $(RESULTS)/physiological
MEMBRANE_SET := --set membrane.model=physiological
endif
JOBS    ?= 2
PYTHON  := /usr/bin/python3
SHAPEGEN := $(BUILD)/shapegen/shapegen
FLOWSOLVER := $(BUILD)/flowsolver/flowsolver
STAMP   := $(BUILD)/.deps-ok
PVSTAMP := $(BUILD)/.deps-paraview-ok

# $(call canon_list,VAR): VAR's numbers in the canonical form their run directories are named by
# (scripts/canon.py: 6.80 -> 6.8, 1e3 -> 1000), once, so that two spellings of one value cannot
# be two make targets writing one directory; a duplicate or a bad value stops make here.
define canon_list
ifneq ($$(strip $$($(1))),)
override $(1) := $$(strip $$(shell $(PYTHON) $(ROOT)/scripts/canon.py --what $(1) $$($(1)) || echo CANON-FAILED))
ifneq ($$(filter CANON-FAILED,$$($(1))),)
$$(error $(1): see the message above)
endif
endif
endef

.PHONY: all demo test test-long test-sanitize fuzz deps build bench clean

all: demo

deps: $(STAMP)
$(STAMP): $(ROOT)/scripts/install-deps.sh
	$(ROOT)/scripts/install-deps.sh
	mkdir -p $(BUILD) && touch $@

# Always re-run the (incremental) build so sources edits are picked up.
build: deps
	cmake -S $(ROOT) -B $(BUILD) -DCMAKE_BUILD_TYPE=Release >/dev/null
	cmake --build $(BUILD) -j $(JOBS)

# The test suite also opens outputs in ParaView's pvbatch (installed here, not for the demo).
$(PVSTAMP): $(ROOT)/scripts/install-deps.sh
	$(ROOT)/scripts/install-deps.sh --with-paraview
	mkdir -p $(BUILD) && touch $@

test: build $(PVSTAMP)
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS) --timeout 1500 -LE long

# Sanitizers and fuzzing (issue #13), two clang builds: build-sanitize with AddressSanitizer +
# UndefinedBehaviorSanitizer (any finding fatal) for the sanitizer job, and build-fuzz with the
# same sanitizers plus libFuzzer's coverage hooks for the fuzz targets (the hooks make the SPH
# loops ~10x slower, too slow for the test suite).
SANBUILD ?= $(ROOT)/build-sanitize
FUZZBUILD ?= $(ROOT)/build-fuzz
CLANG_CMAKE = $(ROOT)/scripts/install-deps.sh --with-clang && cmake -S $(ROOT) -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang -DRBC_BUILD_BENCH=OFF -DRBC_NATIVE=OFF

# The sanitizer job: the unit tests (rbc_tests), the SPH tests (flow_tests) and the CLI
# bad-input, stretch and full-disk scripts on the instrumented programs.
test-sanitize: deps
	$(CLANG_CMAKE) -B $(SANBUILD) -DRBC_SANITIZE=ON >/dev/null
	cmake --build $(SANBUILD) -j $(JOBS) --target rbc_tests flow_tests shapegen flowsolver stretch
	export ASAN_OPTIONS=detect_leaks=0:halt_on_error=1 UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 && \
	  $(SANBUILD)/tests/rbc_tests --gtest_brief=1 && $(SANBUILD)/tests/flow_tests --gtest_brief=1 && \
	  $(ROOT)/tests/cli/shapegen_errors.sh $(SANBUILD)/shapegen/shapegen >/dev/null && \
	  $(ROOT)/tests/cli/flowsolver_errors.sh $(SANBUILD)/flowsolver/flowsolver >/dev/null && \
	  $(ROOT)/tests/cli/stretch_errors.sh $(SANBUILD)/stretch/stretch $(SANBUILD)/shapegen/shapegen >/dev/null && \
	  $(ROOT)/tests/cli/full_disk.sh $(SANBUILD)/shapegen/shapegen $(SANBUILD)/flowsolver/flowsolver >/dev/null && \
	  echo "test-sanitize: unit, SPH and CLI tests clean under ASan + UBSan"

# Fuzzing: the libFuzzer targets of fuzz/, each run for FUZZ_SECONDS from a copy of its
# committed seed corpus (fuzz/corpus/<name>); a crash, a sanitizer finding or a failed check
# stops it with the input saved in build-fuzz/crash-*.
FUZZ_SECONDS ?= 60
FUZZ_TARGETS := config membrane checkpoint surface surface_file
fuzz: deps
	$(CLANG_CMAKE) -B $(FUZZBUILD) -DRBC_FUZZ=ON -DRBC_BUILD_TESTS=OFF >/dev/null
	cmake --build $(FUZZBUILD) -j $(JOBS) $(foreach t,$(FUZZ_TARGETS),--target fuzz_$(t))
	for t in $(FUZZ_TARGETS); do \
	  rm -rf $(FUZZBUILD)/corpus-$$t && cp -r $(ROOT)/fuzz/corpus/$$t $(FUZZBUILD)/corpus-$$t && \
	  (cd $(FUZZBUILD) && ASAN_OPTIONS=detect_leaks=0 ./fuzz/fuzz_$$t -max_total_time=$(FUZZ_SECONDS) -print_final_stats=1 \
	    corpus-$$t 2>&1 | grep -v '^#[0-9]' | tail -n 12; exit $${PIPESTATUS[0]}) || exit 1; \
	done

# A run as a movie (scripts/make_movie.sh: pvbatch renders every output, ffmpeg assembles an MP4
# and a GIF): make -C pipelines movie RUN=<run directory> [MOVIE=<output base>] [TITLE=<text>]
.PHONY: movie
movie: $(PVSTAMP)
	$(if $(RUN),,$(error movie: set RUN=<run directory>, e.g. RUN=$(RESULTS)/s2-quick))
	BUILD=$(BUILD) $(ROOT)/scripts/make_movie.sh $(RUN) $(or $(MOVIE),$(RUN)/movie) "$(or $(TITLE),$(notdir $(RUN)))"

# The tests too long for the suite (label long: S2 at the quick preset with five cells, and one
# cell blocked by a long 2.5 um section; about 11 and 26 minutes alone on 2 cores), one after the other.
test-long: build
	cd $(BUILD) && ctest --output-on-failure -L long

# The programs are made by `build`; a rule that needs one waits for it.
$(SHAPEGEN): | build ;
$(FLOWSOLVER): | build ;

# One study run, the recipe of a run's `done` stamp (the first prerequisite is its scene):
# flowsolver through flow_run.sh (resumes a stopped run) and launch_run.sh (LAUNCHER), its log
# in launch.log. $(1): the study (in the error), $(2): the membrane file, $(3): flowsolver options.
flow_job = mkdir -p $(@D) && $(ROOT)/scripts/launch_run.sh $(@D) $(ROOT)/scripts/flow_run.sh $(FLOWSOLVER) $(@D) \
  $< $(2) $(3) >>$(@D)/launch.log 2>&1 || { echo "$(1): run $(@D) failed; see $(@D)/launch.log" >&2; exit 1; }

# The studies, one folder each (pipelines/<study>/: its make fragment, configs, analysis script
# and committed results); s0 first (S7 uses its configs).
include $(foreach s,s0 s1 s2 s3 s4 s5 s6 s7,$(CURDIR)/$(s)/$(s).mk)

demo: s0 s2-quick
	@echo ""
	@echo "S0 rest shape done. Outputs in $(RESULTS)/s0/:"
	@echo "  rbc.h5           membrane file (input of flowsolver; schema in README.md)"
	@echo "  rbc.vtp          surface for ParaView (force_N, energy_density_J_per_m2, area_strain)"
	@echo "  rbc_energy.csv   energy history of the minimisation"
	@echo "  rbc_profile.csv  cross-section profile; rbc_profile.png its plot"
	@echo "Open in ParaView:  paraview $(RESULTS)/s0/rbc.vtp"
	@echo ""
	@echo "S2 (quick preset) until the 1st RBC reached the narrowest point. Outputs in $(RESULTS)/s2-quick/:"
	@echo "  cells.pvd        membranes over time (cell_id, velocity_m_per_s, force_N, energy_density_J_per_m2)"
	@echo "  particles.pvd    fluid particles (velocity, pressure, density, species)"
	@echo "  wall.vtp         capillary wall surface"
	@echo "  cells.csv, cells.h5, cell_events.csv   per-cell DI, velocity, energies, crossing times"
	@echo "  cells.png        DI and mean velocity of each RBC against time"
	@echo "Open in ParaView:  paraview $(RESULTS)/s2-quick/cells.pvd $(RESULTS)/s2-quick/wall.vtp"

bench: build
	$(BUILD)/bench/bench_membrane
	$(BUILD)/bench/bench_flow 300 0.4

clean:
	rm -rf $(RESULTS)
