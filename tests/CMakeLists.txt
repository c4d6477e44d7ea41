find_package(GTest REQUIRED)
include(GoogleTest)

# Unit and integration tests, one executable per src/ folder (tests/ mirrors src/).
function(uavsec_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE uavsec GTest::gtest_main uavsec_warnings uavsec_sanitizers)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    UAVSEC_CLI="$<TARGET_FILE:uavsec_cli>"
    UAVSEC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(${name} uavsec_cli)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)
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
  cli/campaign_cli_test.cc)

# CLI smoke tests.
add_test(NAME cli_help COMMAND uavsec_cli --help)
add_test(NAME cli_version COMMAND uavsec_cli --version)
set_tests_properties(cli_version PROPERTIES PASS_REGULAR_EXPRESSION "uavsec ${PROJECT_VERSION}")
add_test(NAME cli_scenario_show COMMAND uavsec_cli scenario show ${PROJECT_SOURCE_DIR}/data/scenarios/paper.ini)
set_tests_properties(cli_scenario_show PROPERTIES PASS_REGULAR_EXPRESSION "n_slots += 200")

find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
uavsec_test(plan_test
  plan/power_test.cc
  plan/trajectory_test.cc
  plan/planner_test.cc
  plan/exact_test.cc
  plan/ipopt_reference.cc)
target_link_libraries(plan_test PRIVATE PkgConfig::IPOPT)

uavsec_test(sample_test
  sample/random_test.cc
  sample/kernel_test.cc
  sample/evaluate_test.cc)

# The kernel's logarithms are vectorized in every instruction-set build (reads the disassembly;
# the sanitizer build instruments the kernel and is not the one whose code matters).
if(NOT UAVSEC_ENABLE_SANITIZERS)
  add_test(NAME kernel_vectorized
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sample/kernel_vectorized.sh $<TARGET_FILE:uavsec>)
endif()

uavsec_test(campaign_test
  campaign/campaign_test.cc)

# A real one-node Slurm cluster runs the smoke campaign as a job array (Release build only: it
# tests the integration, and the sanitizer build would only slow it down).
if(NOT UAVSEC_ENABLE_SANITIZERS)
  add_test(NAME slurm_job_array
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm/slurm_array_test.sh $<TARGET_FILE:uavsec_cli>
                   ${PROJECT_SOURCE_DIR})
  set_tests_properties(slurm_job_array PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE)
endif()

# The Python analysis on a smoke campaign written by this build (Release build only).
if(NOT UAVSEC_ENABLE_SANITIZERS)
  add_test(NAME analysis_figures COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/analysis/test_analysis.py)
  set_tests_properties(analysis_figures PROPERTIES ENVIRONMENT "UAVSEC_CLI=$<TARGET_FILE:uavsec_cli>;MPLBACKEND=Agg"
                                                   TIMEOUT 300)
endif()
