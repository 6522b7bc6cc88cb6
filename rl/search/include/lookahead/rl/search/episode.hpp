#pragma once
/// \file
/// Closed-loop episodes: search from the current state, act, repeat.

#include <cstdint>
#include <vector>

#include <lookahead/dynamics/environment.hpp>
#include <lookahead/rl/search/search_model.hpp>
#include <lookahead/rl/search/search_result.hpp>

namespace lookahead::search {

struct EpisodeResult {
  int steps = 0;
  double total_reward = 0.0;  ///< undiscounted
  bool terminated = false;
  bool truncated = false;
  double mean_root_value = 0.0;
  int max_depth = 0;  ///< deepest node over all searches
  /// Wall time of each move's search, in seconds.
  std::vector<double> move_seconds;
  /// Simulations summed over the moves (SearchResult::simulations).
  long long simulations = 0;
};

/// Resets `env` with `seed` (then sets its state to `*init` when given),
/// then acts with `search` over `model` until the episode ends or
/// `max_steps` (>= 1) steps, telling the search each action taken
/// (TreeSearch::advance). Throws Error for max_steps < 1.
EpisodeResult run_episode(TreeSearch& search, SearchModel& model, Environment& env,
                          std::uint64_t seed, int max_steps, const Vec* init = nullptr);

}  // namespace lookahead::search
