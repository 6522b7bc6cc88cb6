# rl/nn: small dense networks on Eigen (layers, losses, optimisers, checkpoints).
lookahead_add_module(rl_nn
  SOURCES
  src/layers.cpp
  src/mlp.cpp
  src/evaluator.cpp
  src/losses.cpp
  src/optimizers.cpp
  src/serialization.cpp
  src/binary_io.cpp
  PUBLIC lookahead::dynamics Eigen3::Eigen
)
