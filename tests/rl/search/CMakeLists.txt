lookahead_add_test(test_rl_search
  SOURCES
    test_sampling.cpp
    test_uct.cpp
    test_puct.cpp
    test_simulator.cpp
    test_gumbel.cpp
    test_depth_search.cpp
    test_search_statistics.cpp
    test_prior_tree.cpp
    test_chance_nodes.cpp
    test_pendulum_inputs.cpp
  LIBS lookahead::rl_search)
# UCT holding CartPole for 500 steps on five seeds takes about 20 s in a
# release build, minutes under the sanitizers.
lookahead_add_test(test_rl_search_slow
  SOURCES test_uct_cartpole_slow.cpp
  LIBS lookahead::rl_search
  LABELS slow)
