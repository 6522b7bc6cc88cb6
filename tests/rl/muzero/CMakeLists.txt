lookahead_add_test(test_rl_muzero
  SOURCES
    test_networks.cpp
    test_replay.cpp
    test_training.cpp
  LIBS lookahead::rl_muzero)
