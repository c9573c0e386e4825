add_library(flowsolver_lib
  geometry.cpp
  gmsh_surface.cpp
  isolated_call.cpp
  surface_query_cgal.cpp
  seeding.cpp
  sph_solver.cpp
  viscous_bound.cpp
  viscous_substeps.cpp
  cells.cpp
  membrane_contact.cpp
  wall_distance.cpp
  steady_state.cpp
  wall_penalty.cpp
  cell_monitor.cpp
  scene.cpp
  runner.cpp
  checkpoint.cpp
  run_size.cpp)
target_include_directories(flowsolver_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(flowsolver_lib PUBLIC rbc_common PRIVATE Gmsh::gmsh CGAL::CGAL)

add_executable(flowsolver main.cpp)
target_link_libraries(flowsolver PRIVATE flowsolver_lib CLI11::CLI11)

# The SPH pair loop and the viscosity sub-steps need no CGAL: undo CGAL's -frounding-math (it
# keeps GCC from vectorising the loop, and makes nearbyint a library call) and let sqrt skip
# errno. Source options come after the target's on the command line.
set_source_files_properties(sph_solver.cpp viscous_substeps.cpp PROPERTIES COMPILE_OPTIONS "-fno-rounding-math;-fno-math-errno")
