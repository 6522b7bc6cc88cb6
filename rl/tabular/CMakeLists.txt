# rl/tabular: tabular agents (Q-learning, Dyna-Q, prioritized sweeping) and the
# exact oracles they are checked against. Depends on dynamics only.
add_library(lookahead_rl_tabular
  src/tabular_mdp.cpp
  src/q_table.cpp
  src/learned_model.cpp
  src/dyna_q.cpp
  src/prioritized_sweeping.cpp
  src/training.cpp
  src/exploration.cpp
  src/shaping.cpp
  src/dyna_runner.cpp
  src/dyna_experiments.cpp
)
add_library(lookahead::rl_tabular ALIAS lookahead_rl_tabular)
set_target_properties(lookahead_rl_tabular PROPERTIES EXPORT_NAME rl_tabular OUTPUT_NAME lookahead_rl_tabular)
target_include_directories(lookahead_rl_tabular PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(lookahead_rl_tabular PUBLIC lookahead::dynamics)
target_compile_features(lookahead_rl_tabular PUBLIC cxx_std_20)
lookahead_project_options(lookahead_rl_tabular)

install(TARGETS lookahead_rl_tabular EXPORT lookaheadTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
