find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
add_executable(lookahead main.cpp cli_util.cpp plot.cpp rollout_command.cpp mpc_command.cpp
  experiment_command.cpp)
target_link_libraries(lookahead PRIVATE lookahead::mpc CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_definitions(lookahead PRIVATE LOOKAHEAD_VERSION="${PROJECT_VERSION}")
lookahead_project_options(lookahead)
install(TARGETS lookahead EXPORT lookaheadTargets RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
