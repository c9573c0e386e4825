# libFuzzer targets (issue #13), built with clang: cmake -DRBC_FUZZ=ON -DCMAKE_CXX_COMPILER=clang++
# (make -C pipelines fuzz does it). Every target links the same libraries the tools use,
# instrumented with -fsanitize=fuzzer-no-link,address,undefined (set in the top CMakeLists).
foreach(t fuzz_config fuzz_membrane)
  add_executable(${t} ${t}.cpp)
  target_link_libraries(${t} PRIVATE shapegen_lib)
  target_link_options(${t} PRIVATE -fsanitize=fuzzer)
endforeach()
# the checkpoint reader (a tiny plasma channel, no gmsh meshing), the wall-surface checks and
# queries, and a surface file through gmsh's readers: flowsolver's library
foreach(t fuzz_checkpoint fuzz_surface fuzz_surface_file)
  add_executable(${t} ${t}.cpp)
  target_link_libraries(${t} PRIVATE flowsolver_lib hdf5::hdf5)
  target_link_options(${t} PRIVATE -fsanitize=fuzzer)
endforeach()
