# rbc_common: the shared physics and data of both tools.
add_library(rbc_common
  src/mesh.cpp
  src/convex_hull_cgal.cpp
  src/measures.cpp
  src/shape_measures.cpp
  src/config.cpp
  src/config_tool.cpp
  src/io.cpp
  src/h5.cpp
  src/membrane_file.cpp
  src/vtk_writer.cpp
  src/membrane/shapes.cpp
  src/membrane/stretching.cpp
  src/membrane/wlc_pow.cpp
  src/membrane/viscosity.cpp
  src/membrane/bending_published.cpp
  src/membrane/bending_helfrich.cpp
  src/membrane/area_local.cpp
  src/membrane/area_global.cpp
  src/membrane/volume.cpp
  src/membrane/membrane.cpp
  src/sph/neighbours.cpp
  ${CMAKE_BINARY_DIR}/generated/version.cpp)
add_dependencies(rbc_common rbc_version)  # generated/version.cpp refreshed at every build
target_include_directories(rbc_common PUBLIC include)
target_link_libraries(rbc_common
  PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX
  PRIVATE CGAL::CGAL tomlplusplus::tomlplusplus CLI11::CLI11 ${VTK_LIBRARIES})
target_include_directories(rbc_common PUBLIC ${HDF5_C_INCLUDE_DIRS} ${HDF5_INCLUDE_DIRS})
target_link_libraries(rbc_common PUBLIC ${HDF5_C_LIBRARIES})
vtk_module_autoinit(TARGETS rbc_common MODULES ${VTK_LIBRARIES})
