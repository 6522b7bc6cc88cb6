add_library(lookahead_solvers
  src/trajectory.cpp
  src/cost.cpp
  src/shooting_problem.cpp
  src/lqr.cpp
  src/box_qp.cpp
  src/box_ilqr.cpp
  src/nlopt_shooting.cpp
  src/solver_registry.cpp
  src/least_squares.cpp
  src/value_function.cpp
  src/sampling.cpp
  src/ceres_shooting.cpp
)
add_library(lookahead::solvers ALIAS lookahead_solvers)
set_target_properties(lookahead_solvers PROPERTIES EXPORT_NAME solvers OUTPUT_NAME lookahead_solvers)
target_include_directories(lookahead_solvers PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(lookahead_solvers PUBLIC lookahead::dynamics PRIVATE NLopt::nlopt)
find_package(Ceres REQUIRED)
target_link_libraries(lookahead_solvers PRIVATE Ceres::ceres)
target_compile_features(lookahead_solvers PUBLIC cxx_std_20)
lookahead_project_options(lookahead_solvers)

install(TARGETS lookahead_solvers EXPORT lookaheadTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
