lookahead_add_test(test_rl_tabular
  SOURCES
    test_tabular_mdp.cpp
    test_models.cpp
    test_learning.cpp
    test_exploration_shaping.cpp
    test_maze_learning.cpp
    test_confidence_planning.cpp
    test_time_aware.cpp
  LIBS lookahead::rl_tabular)
