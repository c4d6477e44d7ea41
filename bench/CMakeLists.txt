# Benchmarks: built by default, never run as tests (timings flake on shared machines).
add_executable(plan_bench plan_bench.cc)
target_link_libraries(plan_bench PRIVATE uavsec uavsec_warnings benchmark::benchmark)
add_executable(sample_bench sample_bench.cc)
target_link_libraries(sample_bench PRIVATE uavsec uavsec_warnings benchmark::benchmark OpenMP::OpenMP_CXX)
# src/: sample_bench times the internal truth kernel (sample/truth_kernel.h).
target_include_directories(sample_bench PRIVATE ${PROJECT_SOURCE_DIR}/src)
