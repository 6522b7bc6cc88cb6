find_package(Ceres REQUIRED)
lookahead_add_module(solvers
  SOURCES
  src/trajectory.cpp
  src/cost.cpp
  src/shooting_problem.cpp
  src/lqr.cpp
  src/box_qp.cpp
  src/box_ilqr.cpp
  src/box_ilqr_fixed.cpp
  src/nlopt_shooting.cpp
  src/solver_registry.cpp
  src/least_squares.cpp
  src/value_function.cpp
  src/pendulum_value_targets.cpp
  src/sampling.cpp
  src/ceres_shooting.cpp
  src/tabular_dp.cpp
  PUBLIC lookahead::dynamics
  PRIVATE NLopt::nlopt Ceres::ceres
)
