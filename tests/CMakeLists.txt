include(GoogleTest)

# Unit and regression tests of common/ and shapegen.
add_executable(rbc_tests
  test_mesh.cpp
  test_membrane_terms.cpp
  test_membrane_set.cpp
  test_io.cpp
  test_membrane_write.cpp
  test_shape_measures.cpp)
target_link_libraries(rbc_tests PRIVATE rbc_common shapegen_lib GTest::gtest_main hdf5::hdf5)
gtest_discover_tests(rbc_tests PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)

# Validation: rest shape (slow: several full minimisations).
add_executable(rbc_validation_tests test_rest_shape.cpp)
target_link_libraries(rbc_validation_tests PRIVATE rbc_common shapegen_lib GTest::gtest_main)
gtest_discover_tests(rbc_validation_tests PROPERTIES LABELS validation DISCOVERY_TIMEOUT 60)

add_test(NAME shapegen_bad_input COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/shapegen_errors.sh $<TARGET_FILE:shapegen>)
set_tests_properties(shapegen_bad_input PROPERTIES LABELS cli)
# Issue #34: shapegen rerun with the same cells keeps its membrane file (bytes, time stamp).
add_test(NAME shapegen_keeps_unchanged COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/shapegen_keep.sh $<TARGET_FILE:shapegen>)
set_tests_properties(shapegen_keeps_unchanged PROPERTIES LABELS cli)
# ... and through make: a stopped `make -C pipelines s2-quick`, shapegen made newer, make again:
# the membrane kept, the run resumed (~35 s, one thread).
add_test(NAME s2_quick_resume COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/s2_quick_resume.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR})
set_tests_properties(s2_quick_resume PROPERTIES LABELS "cli;study" TIMEOUT 300)

# SPH and flowsolver.
add_executable(flow_tests test_sph.cpp test_membrane_contact.cpp test_wall_penalty.cpp test_viscous_substeps.cpp)
target_link_libraries(flow_tests PRIVATE flowsolver_lib GTest::gtest_main)
gtest_discover_tests(flow_tests PROPERTIES LABELS flow DISCOVERY_TIMEOUT 60)
add_executable(flowsolver_tests test_flow.cpp)
target_link_libraries(flowsolver_tests PRIVATE flowsolver_lib GTest::gtest_main)
gtest_discover_tests(flowsolver_tests PROPERTIES LABELS flow DISCOVERY_TIMEOUT 60)
add_test(NAME flowsolver_bad_input COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/flowsolver_errors.sh $<TARGET_FILE:flowsolver>)
set_tests_properties(flowsolver_bad_input PROPERTIES LABELS cli)
add_executable(cell_volume_tests test_cell_volume.cpp)
target_link_libraries(cell_volume_tests PRIVATE flowsolver_lib shapegen_lib GTest::gtest_main)
target_compile_definitions(cell_volume_tests PRIVATE RBC_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
# S2 at the quick preset (label long: 40 minutes beside the rest of the suite on 2 cores, so
# `make -C pipelines test` leaves it out; `make -C pipelines test-long` runs it).
gtest_discover_tests(cell_volume_tests TEST_FILTER "CellVolumeS2.*:CellBlockedLong.*" PROPERTIES LABELS long TIMEOUT 5400
                     DISCOVERY_TIMEOUT 60)
# Two-thread runs of several minutes: PROCESSORS 2 keeps ctest -j 2 from starting another test
# beside them (4 threads on 2 cores made the stenosis test 8x slower in CI: 1500 s against
# 177 s alone).
gtest_discover_tests(cell_volume_tests TEST_FILTER "-CellVolumeS2.*:CellBlockedLong.*" PROPERTIES LABELS cells COST 5000 PROCESSORS 2
                     DISCOVERY_TIMEOUT 60)
add_executable(cells_tests test_cells.cpp test_scene.cpp test_steady_state.cpp)
target_link_libraries(cells_tests PRIVATE flowsolver_lib shapegen_lib GTest::gtest_main)
gtest_discover_tests(cells_tests PROPERTIES LABELS cells DISCOVERY_TIMEOUT 60)
add_test(NAME paraview_opens_run COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/paraview/pvbatch_test.sh
         $<TARGET_FILE:shapegen> $<TARGET_FILE:flowsolver> ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR})
# The tests that render take turns on the machine's X displays (xvfb-run -a picks the first free
# one; two starting at the same moment can pick the same).
set_tests_properties(paraview_opens_run PROPERTIES LABELS paraview RESOURCE_LOCK xvfb)
add_test(NAME full_disk COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/full_disk.sh $<TARGET_FILE:shapegen> $<TARGET_FILE:flowsolver>)
set_tests_properties(full_disk PROPERTIES LABELS cli)
add_test(NAME flow_run_continue COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/flow_run_continue.sh $<TARGET_FILE:flowsolver>
         $<TARGET_FILE:shapegen> ${CMAKE_SOURCE_DIR})
set_tests_properties(flow_run_continue PROPERTIES LABELS cli)
add_test(NAME ab_flowsolver COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/ab_flowsolver.sh $<TARGET_FILE:flowsolver> ${CMAKE_SOURCE_DIR})
set_tests_properties(ab_flowsolver PROPERTIES LABELS cli)
add_test(NAME s1_numerics COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/s1_numerics.sh $<TARGET_FILE:flowsolver> $<TARGET_FILE:shapegen> ${CMAKE_SOURCE_DIR})
set_tests_properties(s1_numerics PROPERTIES LABELS cli)
add_test(NAME kill9_resume COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/kill9.sh $<TARGET_FILE:flowsolver>)
set_tests_properties(kill9_resume PROPERTIES LABELS cli)
add_test(NAME flowsolver_signal_checkpoint COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/flowsolver_signal.sh $<TARGET_FILE:flowsolver>)
set_tests_properties(flowsolver_signal_checkpoint PROPERTIES LABELS cli)
add_executable(shear_tests test_shear.cpp)
target_link_libraries(shear_tests PRIVATE flowsolver_lib shapegen_lib GTest::gtest_main)
target_compile_definitions(shear_tests PRIVATE RBC_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
# S1 shear flow at the quick preset: 5 and 10 Pa to strain 3, two 2-thread runs (326 s on this
# machine with the vectorised pair loop, issue #12, 370 s in a clean-clone CI run; it had been
# label long while the coupled step cost 1.8x more and it timed out at 50 minutes beside the S2
# test). In the suite again, label cells: PROCESSORS 2 keeps ctest -j 2 from starting another
# test beside it, COST starts it first. (A list value such as "cells;slow" does not survive gtest_discover_tests' PROPERTIES:
# it set the label cells only, so each group has one label.)
gtest_discover_tests(shear_tests TEST_FILTER "ShearFlow.*" PROPERTIES LABELS cells COST 10000 PROCESSORS 2 TIMEOUT 2400
                     DISCOVERY_TIMEOUT 60)
gtest_discover_tests(shear_tests TEST_FILTER "-ShearFlow.*" PROPERTIES LABELS cells DISCOVERY_TIMEOUT 60)

# S6 pipeline (issue #11): the fit / bisection / report logic on synthetic data, a reduced
# sweep end to end through make (two 2-thread runs, ~6 minutes), and LAUNCHER=slurm on a
# one-node Slurm cluster started for the test (needs root; installs slurm-wlm and munge).
add_test(NAME s6_analysis COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/python/test_s6.py)
set_tests_properties(s6_analysis PROPERTIES LABELS "unit;reliability")
add_test(NAME s6_pipeline COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/s6_pipeline.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR})
set_tests_properties(s6_pipeline PROPERTIES LABELS study PROCESSORS 2 TIMEOUT 1500 COST 4000 RESOURCE_LOCK build_tree)
add_test(NAME s6_slurm COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/slurm/slurm_sweep.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR})
set_tests_properties(s6_slurm PROPERTIES LABELS slurm TIMEOUT 900 RESOURCE_LOCK build_tree SKIP_RETURN_CODE 77)

# S7 stretching (issue #14): bead load, mesh shear modulus, force-extension limits.
add_executable(stretch_tests test_stretch.cpp)
target_link_libraries(stretch_tests PRIVATE stretch_lib GTest::gtest_main)
gtest_discover_tests(stretch_tests PROPERTIES LABELS validation DISCOVERY_TIMEOUT 60)
add_test(NAME stretch_bad_input COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/stretch_errors.sh $<TARGET_FILE:stretch> $<TARGET_FILE:shapegen>)
set_tests_properties(stretch_bad_input PROPERTIES LABELS cli)
# S3 (issue #10): the report on synthetic run directories.
add_test(NAME study_pipelines COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/study_pipelines.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR})
set_tests_properties(study_pipelines PROPERTIES LABELS study PROCESSORS 2 TIMEOUT 1500 COST 3000 RESOURCE_LOCK "build_tree;xvfb")
# Every study target resolves as before the move into pipelines/<study>/ (issue #34): make -n of
# each against tests/cli/make_targets.expected (seconds; no tools run).
add_test(NAME make_targets COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/make_targets.sh ${CMAKE_SOURCE_DIR})
set_tests_properties(make_targets PROPERTIES LABELS "study;cli" TIMEOUT 120)
add_test(NAME s4_analysis COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/python/test_s4.py)
set_tests_properties(s4_analysis PROPERTIES LABELS unit)
add_test(NAME s3_analysis COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/python/test_s3.py)
set_tests_properties(s3_analysis PROPERTIES LABELS unit)
# Issue #32 item 9: hostile inputs to the study scripts (s1_summary, s3, s4, s5, s7, compare_runs,
# plot_cells, plot_profile and runs.py): exit 2 with one line naming the file and item, no traceback,
# nothing written.
add_test(NAME study_scripts_bad_input COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/python/test_study_scripts.py)
set_tests_properties(study_scripts_bad_input PROPERTIES LABELS "unit;reliability" TIMEOUT 600)
add_test(NAME contact_coverage COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/python/test_contact_coverage.py)
set_tests_properties(contact_coverage PROPERTIES LABELS unit)
# Issue #10 (S4): the per-edge bending diagnostic scripts/bending_modes.py on exact small meshes.
add_test(NAME bending_modes COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/python/test_bending_modes.py)
set_tests_properties(bending_modes PROPERTIES LABELS unit)
# Issue #12: the pair-lane counts of bench/cluster_efficiency.py (lists and cluster-pair schemes).
add_test(NAME cluster_efficiency COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/python/test_cluster_efficiency.py)
set_tests_properties(cluster_efficiency PROPERTIES LABELS unit)

# Documentation (label docs): the MkDocs site builds with --strict (links, images, every page in
# the nav), and the configuration reference matches the tools' --help.
add_test(NAME docs_build COMMAND ${CMAKE_SOURCE_DIR}/scripts/docs_build.sh ${CMAKE_BINARY_DIR}/site)
set_tests_properties(docs_build PROPERTIES LABELS docs TIMEOUT 120)
add_test(NAME docs_config_reference COMMAND /usr/bin/python3 ${CMAKE_SOURCE_DIR}/scripts/gen_config_reference.py --check
         --shapegen $<TARGET_FILE:shapegen> --flowsolver $<TARGET_FILE:flowsolver> --stretch $<TARGET_FILE:stretch>
         --out ${CMAKE_SOURCE_DIR}/docs/guide/config-reference.md)
set_tests_properties(docs_config_reference PROPERTIES LABELS docs TIMEOUT 120)

# Reliability, second round: crashes, sizes, one writer per directory, a plain file size
# limit, paths, exit codes, --set values and checkpoint tables (tests/cli/reliability.sh).
add_test(NAME reliability_inputs COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/reliability.sh $<TARGET_FILE:shapegen>
         $<TARGET_FILE:flowsolver> $<TARGET_FILE:stretch>)
set_tests_properties(reliability_inputs PROPERTIES LABELS "cli;reliability")
add_test(NAME resume_outputs COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/resume_outputs.sh $<TARGET_FILE:flowsolver>
         $<TARGET_FILE:shapegen>)
set_tests_properties(resume_outputs PROPERTIES LABELS "cli;reliability")
# The physiological membrane set end to end (shapegen membrane.model = physiological, stretch at
# 0, 100, 200 pN: area and volume within 0.5 %).
add_test(NAME stretch_physiological COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/stretch_physiological.sh
         $<TARGET_FILE:shapegen> $<TARGET_FILE:stretch>)
set_tests_properties(stretch_physiological PROPERTIES LABELS cli)
# A run as a movie (make -C pipelines movie: pvbatch frames, ffmpeg MP4 and GIF) on a tiny run.
add_test(NAME movie_renders_run COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/paraview/movie_test.sh
         $<TARGET_FILE:shapegen> $<TARGET_FILE:flowsolver> ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR})
set_tests_properties(movie_renders_run PROPERTIES LABELS paraview RESOURCE_LOCK xvfb)
# Issue #31: the physiological set in flow (a straight tube, 0.2 ms): volume, area, wrong side
add_test(NAME physiological_tube COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/physiological_tube.sh
         $<TARGET_FILE:shapegen> $<TARGET_FILE:flowsolver> ${CMAKE_SOURCE_DIR})
set_tests_properties(physiological_tube PROPERTIES LABELS "cells;cli" PROCESSORS 2 COST 200 TIMEOUT 900)
