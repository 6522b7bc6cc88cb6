# rl/search: tree searches over a SearchModel (UCT, pUCT/MuZero, Gumbel root, naive depth search, the prior alone) and the true-simulator model.
add_library(lookahead_rl_search
  src/search_model.cpp
  src/simulator_model.cpp
  src/sampling.cpp
  src/search_result.cpp
  src/uct.cpp
  src/puct.cpp
  src/episode.cpp
  src/gumbel.cpp
  src/depth_search.cpp
  src/prior_policy.cpp
  src/search_factory.cpp
  src/search_statistics.cpp
)
add_library(lookahead::rl_search ALIAS lookahead_rl_search)
set_target_properties(lookahead_rl_search PROPERTIES EXPORT_NAME rl_search OUTPUT_NAME lookahead_rl_search)
target_include_directories(lookahead_rl_search PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(lookahead_rl_search PUBLIC lookahead::dynamics)
target_compile_features(lookahead_rl_search PUBLIC cxx_std_20)
lookahead_project_options(lookahead_rl_search)

install(TARGETS lookahead_rl_search EXPORT lookaheadTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
