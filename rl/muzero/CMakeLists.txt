# rl/muzero: MuZero's three networks, the trajectory replay buffer and unrolled training.
add_library(lookahead_rl_muzero
  src/networks.cpp
  src/replay_buffer.cpp
  src/training.cpp
)
add_library(lookahead::rl_muzero ALIAS lookahead_rl_muzero)
set_target_properties(lookahead_rl_muzero PROPERTIES EXPORT_NAME rl_muzero OUTPUT_NAME lookahead_rl_muzero)
target_include_directories(lookahead_rl_muzero PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(lookahead_rl_muzero PUBLIC lookahead::rl_nn lookahead::rl_search)
target_compile_features(lookahead_rl_muzero PUBLIC cxx_std_20)
lookahead_project_options(lookahead_rl_muzero)

install(TARGETS lookahead_rl_muzero EXPORT lookaheadTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
