# rl/muzero: MuZero's three networks, the trajectory replay buffer and unrolled training.
lookahead_add_module(rl_muzero
  SOURCES
  src/networks.cpp
  src/search_engine.cpp
  src/replay_buffer.cpp
  src/training.cpp
  src/agent.cpp
  src/selfplay.cpp
  src/trainer.cpp
  src/trainer_evaluation.cpp
  src/trainer_reanalyse.cpp
  src/trainer_diagnostics.cpp
  src/checkpoint.cpp
  src/config.cpp
  PUBLIC lookahead::rl_nn lookahead::rl_search
)
