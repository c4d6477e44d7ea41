find_package(GTest REQUIRED)
include(GoogleTest)

# Unit and integration tests, one executable per src/ folder (tests/ mirrors src/).
# CTest runs every test in its own process, which rebuilds a suite's SetUpTestSuite fixture each
# time; a suite named in SHARED_FIXTURE_SUITES (an expensive fixture, e.g. a planned grid) runs as
# one CTest test instead, in one process, so its fixture is computed once per run. It passes only if
# gtest reports at least one passed test and no failure.
function(uavsec_test name)
  cmake_parse_arguments(ARG "" "" "SHARED_FIXTURE_SUITES" ${ARGN})
  add_executable(${name} ${ARG_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE uavsec GTest::gtest_main uavsec_warnings uavsec_sanitizers)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    UAVSEC_CLI="$<TARGET_FILE:uavsec_cli>"
    UAVSEC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(${name} uavsec_cli)
  set(shared "")
  foreach(suite IN LISTS ARG_SHARED_FIXTURE_SUITES)
    add_test(NAME ${suite} COMMAND ${name} --gtest_filter=${suite}.*)
    set_tests_properties(${suite} PROPERTIES TIMEOUT 1800 COST 500
      PASS_REGULAR_EXPRESSION "\\[  PASSED  \\] [1-9]" FAIL_REGULAR_EXPRESSION "\\[  FAILED  \\]")
    list(APPEND shared "${suite}.*")
  endforeach()
  if(shared)
    list(JOIN shared ":" excluded)
    gtest_discover_tests(${name} TEST_FILTER "-${excluded}" DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)
  endif()
endfunction()

uavsec_test(model_test
  model/expint_test.cc
  model/rates_test.cc
  model/energy_test.cc
  model/scenario_test.cc
  model/feasibility_test.cc)

uavsec_test(cli_test
  cli/scenario_cli_test.cc
  cli/plan_cli_test.cc
  cli/evaluate_cli_test.cc
  cli/campaign_cli_test.cc
  cli/campaign_integrity_cli_test.cc
  cli/integrity_cli_test.cc
  cli/input_cli_test.cc)

# CLI smoke tests.
add_test(NAME cli_help COMMAND uavsec_cli --help)
add_test(NAME cli_version COMMAND uavsec_cli --version)
set_tests_properties(cli_version PROPERTIES PASS_REGULAR_EXPRESSION "uavsec ${PROJECT_VERSION}")
add_test(NAME cli_scenario_show COMMAND uavsec_cli scenario show ${PROJECT_SOURCE_DIR}/data/scenarios/paper.ini)
set_tests_properties(cli_scenario_show PROPERTIES PASS_REGULAR_EXPRESSION "n_slots += 200")
# The version agrees in CMakeLists.txt, --version, CHANGELOG.md and CITATION.cff.
add_test(NAME release_metadata
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/release_metadata_test.sh $<TARGET_FILE:uavsec_cli>
                 ${PROJECT_SOURCE_DIR})

# Random bit flips and truncations of every kind of uavsec file: each command refuses (exit 3) or
# gives exactly the intact file's result. The sanitizer build runs fewer flips.
if(UAVSEC_ENABLE_SANITIZERS)
  set(UAVSEC_FUZZ_FLIPS 30)
else()
  set(UAVSEC_FUZZ_FLIPS 1000)
endif()
add_test(NAME FuzzCorruption
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/io/fuzz_corruption.py
                 $<TARGET_FILE:uavsec_cli> ${UAVSEC_FUZZ_FLIPS})
# COST: ctest -j starts the longest tests first, so they do not end the run alone.
set_tests_properties(FuzzCorruption PROPERTIES TIMEOUT 600 COST 1000)

find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
uavsec_test(plan_test
  plan/power_test.cc
  plan/trajectory_test.cc
  plan/planner_test.cc
  plan/exact_test.cc
  plan/ipopt_reference.cc
  SHARED_FIXTURE_SUITES PaperGrid)
# exact_test.cc differentiates the internal plan/exact_rates.h in Ceres Jets.
target_link_libraries(plan_test PRIVATE PkgConfig::IPOPT Ceres::ceres)

uavsec_test(sample_test
  sample/random_test.cc
  sample/kernel_test.cc
  sample/evaluate_test.cc
  sample/evaluate_coverage_test.cc
  sample/evaluate_memory_test.cc
  sample/evaluate_audit_test.cc
  sample/statistics_test.cc)

# The kernel's logarithms are vectorized in every instruction-set build (reads the disassembly;
# the sanitizer build instruments the kernel and is not the one whose code matters).
if(NOT UAVSEC_ENABLE_SANITIZERS)
  add_test(NAME kernel_vectorized
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sample/kernel_vectorized.sh $<TARGET_FILE:uavsec>)
endif()

uavsec_test(campaign_test
  campaign/campaign_test.cc
  campaign/compare_test.cc)

uavsec_test(parallel_test
  parallel_test.cc)
target_link_libraries(parallel_test PRIVATE OpenMP::OpenMP_CXX)

# A real one-node Slurm cluster runs the smoke campaign as a job array (Release build only: it
# tests the integration, and the sanitizer build would only slow it down).
if(NOT UAVSEC_ENABLE_SANITIZERS)
  add_test(NAME slurm_job_array
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm/slurm_array_test.sh $<TARGET_FILE:uavsec_cli>
                   ${PROJECT_SOURCE_DIR})
  set_tests_properties(slurm_job_array PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE)
endif()

# The Python analysis (analysis/uavsec_analysis) under pytest: the figures and the reader on the
# committed fixture and on campaigns this build runs (Release build only), the README's tables, and
# the package installed into a virtual environment.
if(NOT UAVSEC_ENABLE_SANITIZERS)
  set(UAVSEC_PYTEST /usr/bin/python3 -m pytest -q -p no:cacheprovider)
  set(UAVSEC_PYTEST_ENV "UAVSEC_CLI=$<TARGET_FILE:uavsec_cli>;MPLBACKEND=Agg;PYTHONDONTWRITEBYTECODE=1")
  # Each test's own --basetemp (pytest empties it first): parallel runs never share temporary files.
  foreach(name figures tables package)
    set(files ${PROJECT_SOURCE_DIR}/analysis/tests/test_${name}.py)
    if(name STREQUAL "figures")
      list(APPEND files ${PROJECT_SOURCE_DIR}/analysis/tests/test_reader.py)
    endif()
    add_test(NAME analysis_${name} COMMAND ${UAVSEC_PYTEST} --basetemp=${CMAKE_CURRENT_BINARY_DIR}/pytest_${name}
                                           ${files})
  endforeach()
  set_tests_properties(analysis_figures analysis_tables analysis_package PROPERTIES
                       ENVIRONMENT "${UAVSEC_PYTEST_ENV}" TIMEOUT 300)
  set_tests_properties(analysis_figures PROPERTIES COST 400)
endif()

# The installed package: a project outside the tree finds it, plans and evaluates a design
# (Release build only: installed sanitizer objects would need the sanitizer runtime downstream).
if(NOT UAVSEC_ENABLE_SANITIZERS)
  add_test(NAME downstream_package
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/downstream/downstream_test.sh ${PROJECT_BINARY_DIR}
                   ${PROJECT_SOURCE_DIR})
  set_tests_properties(downstream_package PROPERTIES TIMEOUT 300)
endif()
