# The commands' shared flag code and progress reporter, a library of their own so that the
# in-process tests (options_test, progress_test) link the objects the CLI runs.
add_library(uavsec_cli_support STATIC cli_common.cc progress.cc)
# src/: the commands use the library's internal headers too (campaign/, h5/, durable/).
target_include_directories(uavsec_cli_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(uavsec_cli_support PUBLIC uavsec Boost::program_options nlohmann_json::nlohmann_json
                      PRIVATE uavsec_warnings uavsec_sanitizers)
# One precompiled header for the support library and the commands, which compile with the same
# flags (OpenMP, which the library uses, only links).
uavsec_precompile_headers(uavsec_cli_support <boost/program_options.hpp> <nlohmann/json.hpp>)

add_executable(uavsec_cli main.cc cmd_scenario.cc cmd_plan.cc cmd_info.cc cmd_evaluate.cc cmd_campaign.cc cmd_design.cc)
set_target_properties(uavsec_cli PROPERTIES OUTPUT_NAME uavsec)
target_link_libraries(uavsec_cli PRIVATE uavsec_cli_support uavsec Boost::program_options nlohmann_json::nlohmann_json uavsec_warnings uavsec_sanitizers)
if(UAVSEC_PRECOMPILE_HEADERS)
  target_precompile_headers(uavsec_cli REUSE_FROM uavsec_cli_support)
endif()
