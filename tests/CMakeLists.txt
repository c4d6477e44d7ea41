# GTest and Ipopt (PkgConfig::IPOPT) are found with the other dependencies (cmake/Dependencies.cmake).
include(GoogleTest)

# Unit and integration tests, one executable per src/ folder (tests/ mirrors src/).
# CTest runs every test in its own process, which rebuilds a suite's SetUpTestSuite fixture each
# time. A suite S named in FILE_FIXTURE_SUITES has its expensive work (e.g. a planned grid) done
# once per run instead: the test suite SSetup, one CTest test S_setup (FIXTURES_SETUP), writes it
# to files in the directory UAVSEC_FIXTURE_DIR names, and every test of S (FIXTURES_REQUIRED)
# reads them there, or copies them to change them (tests/support/file_fixture.h). S_setup passes only if gtest reports a passed test and no failure. A suite in
# SHARED_FIXTURE_SUITES (a cheap fixture its tests share in memory) runs as one CTest test instead,
# in one process, passing only if gtest reports a passed test and no failure.
function(uavsec_test name)
  cmake_parse_arguments(ARG "OPENMP" "" "FILE_FIXTURE_SUITES;SHARED_FIXTURE_SUITES" ${ARGN})
  add_executable(${name} ${ARG_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE uavsec GTest::gtest_main uavsec_warnings uavsec_sanitizers)
  # One precompiled header for the test executables, built by the first: they compile with the
  # same flags, except OPENMP ones (OpenMP in the test code), whose _OPENMP changes Eigen's headers.
  get_property(pch_owner GLOBAL PROPERTY UAVSEC_TEST_PCH_OWNER)
  if(ARG_OPENMP)
    target_link_libraries(${name} PRIVATE OpenMP::OpenMP_CXX)
    uavsec_precompile_headers(${name} <gtest/gtest.h>)
  elseif(NOT UAVSEC_PRECOMPILE_HEADERS)
  elseif(pch_owner)
    target_precompile_headers(${name} REUSE_FROM ${pch_owner})
  else()
    uavsec_precompile_headers(${name} <gtest/gtest.h>)
    set_property(GLOBAL PROPERTY UAVSEC_TEST_PCH_OWNER ${name})
  endif()
  # Test code is compiled for a short build, not for speed: the library and the CLI it checks keep
  # the build's optimization. -O0 under the sanitizers, which see the most there.
  if(UAVSEC_ENABLE_SANITIZERS)
    target_compile_options(${name} PRIVATE -O0)
  else()
    target_compile_options(${name} PRIVATE -O1)
  endif()
  # src/: the tests of the internal headers (plan/exact_rates.h, plan/trajectory_losses.h,
  # parallel.h).
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/src)
  target_compile_definitions(${name} PRIVATE
    UAVSEC_CLI="$<TARGET_FILE:uavsec_cli>"
    UAVSEC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(${name} uavsec_cli)
  set(excluded "")
  foreach(suite IN LISTS ARG_FILE_FIXTURE_SUITES)
    set(dir "${CMAKE_CURRENT_BINARY_DIR}/fixtures/${suite}")
    add_test(NAME ${suite}_setup COMMAND ${name} --gtest_filter=${suite}Setup.*)
    # COST: ctest -j starts the longest tests first, so they do not end the run alone.
    set_tests_properties(${suite}_setup PROPERTIES TIMEOUT 1800 COST 900
      FIXTURES_SETUP ${suite}Files ENVIRONMENT "UAVSEC_FIXTURE_DIR=${dir}"
      PASS_REGULAR_EXPRESSION "\\[  PASSED  \\] [1-9]" FAIL_REGULAR_EXPRESSION "\\[  FAILED  \\]")
    gtest_discover_tests(${name} TEST_FILTER "${suite}.*" DISCOVERY_TIMEOUT 60
      PROPERTIES TIMEOUT 900 FIXTURES_REQUIRED ${suite}Files ENVIRONMENT "UAVSEC_FIXTURE_DIR=${dir}")
    list(APPEND excluded "${suite}.*" "${suite}Setup.*")
  endforeach()
  foreach(suite IN LISTS ARG_SHARED_FIXTURE_SUITES)
    add_test(NAME ${suite} COMMAND ${name} --gtest_filter=${suite}.*)
    set_tests_properties(${suite} PROPERTIES TIMEOUT 900
      PASS_REGULAR_EXPRESSION "\\[  PASSED  \\] [1-9]" FAIL_REGULAR_EXPRESSION "\\[  FAILED  \\]")
    list(APPEND excluded "${suite}.*")
  endforeach()
  if(excluded)
    list(JOIN excluded ":" excluded)
    gtest_discover_tests(${name} TEST_FILTER "-${excluded}" DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)
  endif()
endfunction()

uavsec_test(model_test
  model/expint_test.cc
  model/rates_test.cc
  model/fading_test.cc
  model/energy_test.cc
  model/scenario_test.cc
  model/feasibility_test.cc
  model/truth_test.cc)

uavsec_test(cli_test
  cli/scenario_cli_test.cc
  cli/plan_cli_test.cc
  cli/evaluate_cli_test.cc
  cli/campaign_cli_test.cc
  cli/campaign_integrity_cli_test.cc
  cli/campaign_status_cli_test.cc
  cli/campaign_truth_cli_test.cc
  cli/campaign_base_cli_test.cc
  cli/campaign_designs_cli_test.cc
  cli/integrity_cli_test.cc
  cli/environment_cli_test.cc
  cli/input_cli_test.cc
  cli/golden_cli_test.cc
  cli/info_cli_test.cc
  cli/progress_cli_test.cc
  cli/help_cli_test.cc
  cli/odd_text_cli_test.cc
  FILE_FIXTURE_SUITES CampaignCli CampaignTruthCli CampaignDesignsCli
  SHARED_FIXTURE_SUITES InfoFiles ProgressCli)
target_link_libraries(cli_test PRIVATE nlohmann_json::nlohmann_json)

# The commands' progress reporter (apps/progress.cc), in process with a fake clock.
uavsec_test(progress_test
  cli/progress_test.cc)
target_link_libraries(progress_test PRIVATE uavsec_cli_support)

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

# The bash completion's commands are the CLI's, and it completes each command's options.
add_test(NAME cli_completion
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/completion_test.sh $<TARGET_FILE:uavsec_cli>
                 ${PROJECT_SOURCE_DIR})

# scripts/build as an unprivileged user: finds the dependencies without apt (CMake only), lists
# what is missing; configures a copy of the tree (Release build only: it tests no compiled code).
if(NOT UAVSEC_ENABLE_SANITIZERS)
  add_test(NAME nonroot_build
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/scripts/nonroot_build_test.sh ${PROJECT_SOURCE_DIR})
  set_tests_properties(nonroot_build PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77)
endif()

# The sanitizer run's skip list (scripts/select-sanitizer-tests) names tests this build has.
add_test(NAME sanitizer_skip_list
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/support/sanitizer_skip_test.sh ${PROJECT_SOURCE_DIR}
                 ${PROJECT_BINARY_DIR})

# docs/formats.md's format tables are the declared ones (uavsec info --formats).
add_test(NAME InfoFormatsDoc
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/io/formats_doc_test.sh $<TARGET_FILE:uavsec_cli>
                 ${PROJECT_SOURCE_DIR})

# Each declared output name is a string literal in one source file (issue 26); the names whose
# readers and checks still type them are listed in output_names_pending.txt, which may only shrink.
# No function of src/ or apps/ is longer than 100 lines (a brace-following scanner over the
# clang-formatted sources).
add_test(NAME function_length
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/structure/function_length.py
                 ${PROJECT_SOURCE_DIR} 100)
add_test(NAME OutputNames
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/structure/output_names.py
                 $<TARGET_FILE:uavsec_cli> ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CURRENT_SOURCE_DIR}/structure/output_names_pending.txt)

# Every relative link and cited repository path of README.md and docs/*.md exists.
add_test(NAME docs_links
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/docs/docs_links_test.py ${PROJECT_SOURCE_DIR})

# Random bit flips and truncations of every kind of uavsec file: each command refuses (exit 3) or
# gives exactly the intact file's result. The sanitizer build runs fewer flips. The trials are
# split over shards (FuzzCorruption/0, ...), separate tests that CTest runs in parallel; together
# they run exactly the trials of one unsharded run.
if(UAVSEC_ENABLE_SANITIZERS)
  set(UAVSEC_FUZZ_FLIPS 30)
  set(UAVSEC_FUZZ_SHARDS 1)
else()
  set(UAVSEC_FUZZ_FLIPS 1000)
  set(UAVSEC_FUZZ_SHARDS 4)
endif()
math(EXPR last_shard "${UAVSEC_FUZZ_SHARDS} - 1")
foreach(shard RANGE ${last_shard})
  add_test(NAME FuzzCorruption/${shard}
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/io/fuzz_corruption.py
                   $<TARGET_FILE:uavsec_cli> ${UAVSEC_FUZZ_FLIPS} 20261212
                   ${shard}/${UAVSEC_FUZZ_SHARDS})
  # COST: ctest -j starts the longest tests first, so they do not end the run alone.
  set_tests_properties(FuzzCorruption/${shard} PROPERTIES TIMEOUT 600 COST 1000)
endforeach()

uavsec_test(plan_test
  plan/power_test.cc
  plan/trajectory_test.cc
  plan/planner_test.cc
  plan/exact_test.cc
  plan/trajectory_losses_test.cc
  plan/ipopt_reference.cc
  plan/algorithm_test.cc
  plan/accel_test.cc
  plan/robust_test.cc
  FILE_FIXTURE_SUITES PaperGrid)
# Ceres: the loss-function tests include an internal header of plan/ that uses it.
target_link_libraries(plan_test PRIVATE PkgConfig::IPOPT Ceres::ceres)

uavsec_test(sample_test
  sample/random_test.cc
  sample/kernel_test.cc
  sample/evaluate_test.cc
  sample/evaluate_coverage_test.cc
  sample/evaluate_memory_test.cc
  sample/evaluate_audit_test.cc
  sample/statistics_test.cc
  sample/truth_test.cc
  sample/eve_positions_test.cc)

# The kernel's logarithms are vectorized in every instruction-set build (reads the disassembly;
# the sanitizer build instruments the kernel and is not the one whose code matters).
if(NOT UAVSEC_ENABLE_SANITIZERS)
  add_test(NAME kernel_vectorized
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sample/kernel_vectorized.sh $<TARGET_FILE:uavsec>)
endif()

# Imported designs: the readers of CSV, MAT (libmatio) and HDF5 files against files real writers
# make (h5py, GNU Octave), and SHA-256 against its standard's examples and sha256sum.
uavsec_test(io_test
  io/sha256_test.cc
  io/design_import_test.cc)

uavsec_test(campaign_test
  campaign/campaign_test.cc
  campaign/compare_test.cc)

# The internal headers of src/uavsec/ itself (parallel.h, text.h), and printable.h.
uavsec_test(internal_test
  parallel_test.cc
  text_test.cc
  OPENMP)

# The options tables through IsValid, campaign files and the commands' own flag code (compiled in
# from apps/), in process.
uavsec_test(options_test
  options_test.cc)
target_link_libraries(options_test PRIVATE uavsec_cli_support)

# A real one-node Slurm cluster runs the smoke campaign as a job array (Release build only: it
# tests the integration, and the sanitizer build would only slow it down).
if(NOT UAVSEC_ENABLE_SANITIZERS)
  add_test(NAME slurm_job_array
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm/slurm_array_test.sh $<TARGET_FILE:uavsec_cli>
                   ${PROJECT_SOURCE_DIR})
  # Mostly waiting on the scheduler: it runs beside other tests; the lock keeps its fixed ports
  # to one cluster at a time.
  set_tests_properties(slurm_job_array PROPERTIES TIMEOUT 600 RESOURCE_LOCK slurm_ports)
endif()

# The Python analysis (analysis/uavsec_analysis) under pytest: the figures and the reader on the
# committed fixture and on campaigns this build runs (Release build only), the tables of
# docs/results.md, and the package installed into a virtual environment.
if(NOT UAVSEC_ENABLE_SANITIZERS)
  set(UAVSEC_PYTEST /usr/bin/python3 -m pytest -q -p no:cacheprovider)
  set(UAVSEC_PYTEST_ENV "UAVSEC_CLI=$<TARGET_FILE:uavsec_cli>;MPLBACKEND=Agg;PYTHONDONTWRITEBYTECODE=1")
  # Each test's own --basetemp (pytest empties it first): parallel runs never share temporary files.
  foreach(name figures reader tables package xarray comparison designs seal robust)
    add_test(NAME analysis_${name} COMMAND ${UAVSEC_PYTEST} --basetemp=${CMAKE_CURRENT_BINARY_DIR}/pytest_${name}
                                           ${PROJECT_SOURCE_DIR}/analysis/tests/test_${name}.py)
  endforeach()
  set_tests_properties(analysis_figures analysis_reader analysis_tables analysis_package analysis_xarray
                       analysis_comparison analysis_designs analysis_seal analysis_robust
                       PROPERTIES
                       ENVIRONMENT "${UAVSEC_PYTEST_ENV}" TIMEOUT 300)
  # Renders every figure (PNG and PDF) of every conftest.py campaign: near 300 s on a busy 2-core
  # machine.
  set_tests_properties(analysis_figures PROPERTIES COST 400 TIMEOUT 900)
endif()

# The layers of the file code (durable/, h5/, io/, campaign/) include only downward, and only h5/
# includes hdf5.h.
add_test(NAME source_layering COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/layering_test.sh ${PROJECT_SOURCE_DIR})

# The installed package: a project outside the tree finds it, plans and evaluates a design
# (Release build only: installed sanitizer objects would need the sanitizer runtime downstream).
if(NOT UAVSEC_ENABLE_SANITIZERS)
  add_test(NAME downstream_package
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/downstream/downstream_test.sh ${PROJECT_BINARY_DIR}
                   ${PROJECT_SOURCE_DIR} ${PROJECT_VERSION})
  set_tests_properties(downstream_package PROPERTIES TIMEOUT 300)
endif()
