find_package(Threads REQUIRED)
lookahead_add_module(mpc
  SOURCES
  src/mpc_controller.cpp
  src/batch.cpp
  src/pendulum_mpc.cpp
  src/learned_model.cpp
  src/terminal_value.cpp
  PUBLIC lookahead::solvers Threads::Threads
)
