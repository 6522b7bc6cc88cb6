lookahead_add_module(dynamics
  SOURCES
  src/environment.cpp
  src/discrete_dynamics.cpp
  src/linear_dynamics.cpp
  src/dynamics_environment.cpp
  src/pendulum.cpp
  src/cartpole.cpp
  src/frozen_lake.cpp
  src/maze.cpp
  src/continuous_dynamics.cpp
  src/cvode_dynamics.cpp
  src/registry.cpp
  src/csv.cpp
  src/statistics.cpp
  src/output_set.cpp
  src/rollout.cpp
  PUBLIC Eigen3::Eigen
  PRIVATE SUNDIALS::cvodes SUNDIALS::nvecserial SUNDIALS::sunmatrixdense SUNDIALS::sunlinsoldense
)
