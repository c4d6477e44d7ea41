# Benchmarks: built by default, never run as tests (timings flake on shared machines).
add_executable(plan_probe plan_probe.cc)
target_link_libraries(plan_probe PRIVATE uavsec)
