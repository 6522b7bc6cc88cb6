lookahead_add_test(test_rl_search
  SOURCES
    test_sampling.cpp
    test_uct.cpp
    test_puct.cpp
    test_simulator.cpp
  LIBS lookahead::rl_search)
