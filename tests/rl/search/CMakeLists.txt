lookahead_add_test(test_rl_search
  SOURCES
    test_sampling.cpp
    test_uct.cpp
    test_puct.cpp
    test_simulator.cpp
    test_gumbel.cpp
    test_depth_search.cpp
    test_search_statistics.cpp
  LIBS lookahead::rl_search)
