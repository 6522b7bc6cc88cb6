add_library(lookahead_dynamics
  src/environment.cpp
  src/discrete_dynamics.cpp
  src/linear_dynamics.cpp
  src/dynamics_environment.cpp
  src/pendulum.cpp
  src/cartpole.cpp
  src/frozen_lake.cpp
  src/continuous_dynamics.cpp
  src/cvode_dynamics.cpp
  src/registry.cpp
  src/csv.cpp
  src/rollout.cpp
)
add_library(lookahead::dynamics ALIAS lookahead_dynamics)
set_target_properties(lookahead_dynamics PROPERTIES EXPORT_NAME dynamics OUTPUT_NAME lookahead_dynamics)
target_include_directories(lookahead_dynamics PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(lookahead_dynamics
  PUBLIC Eigen3::Eigen
  PRIVATE SUNDIALS::cvodes SUNDIALS::nvecserial SUNDIALS::sunmatrixdense SUNDIALS::sunlinsoldense)
target_compile_features(lookahead_dynamics PUBLIC cxx_std_20)
lookahead_project_options(lookahead_dynamics)

install(TARGETS lookahead_dynamics EXPORT lookaheadTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
