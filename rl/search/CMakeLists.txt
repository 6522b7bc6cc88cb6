# rl/search: tree searches over a SearchModel (UCT, pUCT/MuZero, Gumbel root, naive depth search, the prior alone) and the true-simulator model.
lookahead_add_module(rl_search
  SOURCES
  src/search_model.cpp
  src/simulator_model.cpp
  src/sampling.cpp
  src/search_result.cpp
  src/uct.cpp
  src/prior_tree.cpp
  src/puct.cpp
  src/episode.cpp
  src/gumbel.cpp
  src/depth_search.cpp
  src/prior_policy.cpp
  src/search_factory.cpp
  src/search_statistics.cpp
  src/pendulum_search.cpp
  PUBLIC lookahead::dynamics lookahead::solvers
)
