# rl/tabular: tabular agents (Q-learning, Dyna-Q, prioritized sweeping) and the
# exact oracles they are checked against. Plans with solvers' tabular DP.
lookahead_add_module(rl_tabular
  SOURCES
  src/tabular_mdp.cpp
  src/q_table.cpp
  src/learned_model.cpp
  src/dyna_q.cpp
  src/prioritized_sweeping.cpp
  src/training.cpp
  src/exploration.cpp
  src/shaping.cpp
  src/dyna_runner.cpp
  src/time_aware.cpp
  PUBLIC lookahead::solvers lookahead::dynamics
)
