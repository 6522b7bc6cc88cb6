find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(TOMLPP REQUIRED IMPORTED_TARGET tomlplusplus)
# The program's parts that unit tests exercise directly (not installed), with
# the configuration reader (dynamics) and the report's document renderers
# (lookahead::lab_report) they test.
add_library(lookahead_cli_support STATIC cli_util.cpp)
target_include_directories(lookahead_cli_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lookahead_cli_support PUBLIC lookahead::dynamics lookahead::lab_report
  PRIVATE nlohmann_json::nlohmann_json)
target_compile_definitions(lookahead_cli_support PRIVATE LOOKAHEAD_VERSION="${PROJECT_VERSION}")
lookahead_project_options(lookahead_cli_support)
add_executable(lookahead main.cpp cpu_guard.cpp rollout_command.cpp mpc_command.cpp
  experiment_command.cpp value_command.cpp report_command.cpp report_plan.cpp report_ranks.cpp
  sweep_command.cpp sweep_plan.cpp)
target_link_libraries(lookahead PRIVATE lookahead_cli_support lookahead::lab_all lookahead::lab_report
  lookahead::dist lookahead::mpc CLI11::CLI11
  nlohmann_json::nlohmann_json PkgConfig::TOMLPP)
# `dyna` and the Dyna-Q experiments need rl/tabular (LOOKAHEAD_BUILD_RL).
if(TARGET lookahead::rl_tabular)
  target_sources(lookahead PRIVATE dyna_command.cpp)
  target_link_libraries(lookahead PRIVATE lookahead::rl_tabular)
  target_compile_definitions(lookahead PRIVATE LOOKAHEAD_HAVE_RL_TABULAR)
endif()
if(TARGET lookahead::rl_search)
  target_sources(lookahead PRIVATE search_command.cpp)
  target_link_libraries(lookahead PRIVATE lookahead::rl_search)
  target_compile_definitions(lookahead PRIVATE LOOKAHEAD_HAVE_RL_SEARCH)
endif()
if(TARGET lookahead::rl_muzero)
  target_sources(lookahead PRIVATE muzero_command.cpp muzero_selfplay.cpp)
  target_link_libraries(lookahead PRIVATE lookahead::rl_muzero)
  target_compile_definitions(lookahead PRIVATE LOOKAHEAD_HAVE_RL_MUZERO)
endif()
target_compile_definitions(lookahead PRIVATE LOOKAHEAD_VERSION="${PROJECT_VERSION}")
lookahead_project_options(lookahead)
set_source_files_properties(cpu_guard.cpp PROPERTIES
  COMPILE_OPTIONS "$<$<BOOL:${LOOKAHEAD_MARCH_FLAGS}>:-march=x86-64>")
install(TARGETS lookahead EXPORT lookaheadTargets RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
