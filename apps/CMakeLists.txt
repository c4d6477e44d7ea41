add_executable(uavsec_cli main.cc cli_common.cc progress.cc cmd_scenario.cc cmd_plan.cc cmd_info.cc cmd_evaluate.cc cmd_campaign.cc)
set_target_properties(uavsec_cli PROPERTIES OUTPUT_NAME uavsec)
target_link_libraries(uavsec_cli PRIVATE uavsec Boost::program_options nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX uavsec_warnings uavsec_sanitizers)
