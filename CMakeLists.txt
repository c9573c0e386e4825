cmake_minimum_required(VERSION 3.20)
project(rbcflow VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(RBC_BUILD_TESTS "Build the GoogleTest suite" ON)
option(RBC_BUILD_BENCH "Build the benchmarks" ON)

add_compile_options(-Wall -Wextra)
# Built and run on the same machine (pipelines, CI): tune for it. Turn off for portable binaries.
option(RBC_NATIVE "Compile with -march=native" ON)
if(RBC_NATIVE)
  add_compile_options(-march=native)
endif()

# AddressSanitizer + UndefinedBehaviorSanitizer build (make -C pipelines test-sanitize): every
# finding stops the program (no recovery), so a test fails on it.
option(RBC_SANITIZE "Build with -fsanitize=address,undefined" OFF)
if(RBC_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

# libFuzzer targets (fuzz/, clang only; make -C pipelines fuzz)
option(RBC_FUZZ "Build the libFuzzer targets (clang)" OFF)
if(RBC_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

# ---- dependencies (Debian packages; see scripts/install-deps.sh) ----
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(NLopt CONFIG REQUIRED)
find_package(CGAL CONFIG REQUIRED)
set(HDF5_PREFER_PARALLEL OFF)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(VTK 9 REQUIRED COMPONENTS CommonCore CommonDataModel IOXML)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
include(cmake/Gmsh.cmake)

# ---- version string recorded in every output ----
# `git describe` of the tree at every build (cmake/version.cmake), not only at configure time.
find_package(Git QUIET)
set(RBC_VERSION_ARGS -DSRC=${CMAKE_SOURCE_DIR}/common/src/version.cpp.in -DDST=${CMAKE_BINARY_DIR}/generated/version.cpp
    -DROOT=${CMAKE_SOURCE_DIR} -DGIT_EXECUTABLE=${GIT_EXECUTABLE} -DPROJECT_VERSION=${PROJECT_VERSION})
execute_process(COMMAND ${CMAKE_COMMAND} ${RBC_VERSION_ARGS} -P ${CMAKE_SOURCE_DIR}/cmake/version.cmake)
add_custom_target(rbc_version COMMAND ${CMAKE_COMMAND} ${RBC_VERSION_ARGS} -P ${CMAKE_SOURCE_DIR}/cmake/version.cmake
                  BYPRODUCTS ${CMAKE_BINARY_DIR}/generated/version.cpp
                  COMMENT "version string from git describe")

add_subdirectory(common)
add_subdirectory(shapegen)
add_subdirectory(flowsolver)
add_subdirectory(stretch)

if(RBC_BUILD_TESTS)
  enable_testing()
  find_package(GTest CONFIG REQUIRED)
  add_subdirectory(tests)
endif()
if(RBC_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(RBC_FUZZ)
  add_subdirectory(fuzz)
endif()
