lookahead_add_test(test_rl_nn
  SOURCES
    test_layers.cpp
    test_evaluator.cpp
    test_losses.cpp
    test_optimizers.cpp
    test_serialization.cpp
    test_binary_io.cpp
    test_allocations.cpp
  LIBS lookahead::rl_nn)
