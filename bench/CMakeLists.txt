find_package(benchmark REQUIRED)
add_executable(bench_membrane bench_membrane.cpp)
target_link_libraries(bench_membrane PRIVATE rbc_common shapegen_lib benchmark::benchmark)
