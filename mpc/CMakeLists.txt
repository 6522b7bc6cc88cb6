add_library(lookahead_mpc
  src/mpc_controller.cpp
  src/batch.cpp
  src/pendulum_mpc.cpp
  src/experiments.cpp
  src/learned_model.cpp
  src/terminal_value.cpp
)
add_library(lookahead::mpc ALIAS lookahead_mpc)
set_target_properties(lookahead_mpc PROPERTIES EXPORT_NAME mpc OUTPUT_NAME lookahead_mpc)
target_include_directories(lookahead_mpc PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
find_package(Threads REQUIRED)
target_link_libraries(lookahead_mpc PUBLIC lookahead::solvers Threads::Threads)
target_compile_features(lookahead_mpc PUBLIC cxx_std_20)
lookahead_project_options(lookahead_mpc)

install(TARGETS lookahead_mpc EXPORT lookaheadTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
