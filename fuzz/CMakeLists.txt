# libFuzzer targets (issue #13), built with clang: cmake -DRBC_FUZZ=ON -DCMAKE_CXX_COMPILER=clang++
# (make -C pipelines fuzz does it). Every target links the same libraries the tools use,
# instrumented with -fsanitize=fuzzer-no-link,address,undefined (set in the top CMakeLists).
foreach(t fuzz_config fuzz_membrane)
  add_executable(${t} ${t}.cpp)
  target_link_libraries(${t} PRIVATE shapegen_lib)
  target_link_options(${t} PRIVATE -fsanitize=fuzzer)
endforeach()
