# Benchmarks: built by default, never run as tests (timings flake on shared machines).
