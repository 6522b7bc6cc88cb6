lookahead_add_test(test_rl_muzero
  SOURCES
    test_networks.cpp
    test_search_inference.cpp
    test_replay.cpp
    test_training.cpp
    test_agent.cpp
    test_trainer.cpp
    test_checkpoint.cpp
    test_reanalyse.cpp
    test_stochastic.cpp
    test_selfplay.cpp
  LIBS lookahead::rl_muzero)

# Learns CartPole for real (tens of seconds in Release): not for the sanitizer run.
lookahead_add_test(test_rl_muzero_learning
  SOURCES test_learning.cpp
  LIBS lookahead::rl_muzero
  LABELS slow)
