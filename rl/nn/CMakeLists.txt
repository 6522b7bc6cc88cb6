# rl/nn: small dense networks on Eigen (layers, losses, optimisers, checkpoints).
add_library(lookahead_rl_nn
  src/layers.cpp
  src/mlp.cpp
  src/losses.cpp
  src/optimizers.cpp
  src/serialization.cpp
)
add_library(lookahead::rl_nn ALIAS lookahead_rl_nn)
set_target_properties(lookahead_rl_nn PROPERTIES EXPORT_NAME rl_nn OUTPUT_NAME lookahead_rl_nn)
target_include_directories(lookahead_rl_nn PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(lookahead_rl_nn PUBLIC lookahead::dynamics Eigen3::Eigen)
target_compile_features(lookahead_rl_nn PUBLIC cxx_std_20)
lookahead_project_options(lookahead_rl_nn)

install(TARGETS lookahead_rl_nn EXPORT lookaheadTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
