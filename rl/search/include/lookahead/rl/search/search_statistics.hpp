#pragma once
/// \file
/// Measurements of a tree search: how the spread of the root value
/// over seeds falls as simulations grow (why many simulations, not one), and
/// the shape of a search's tree against a full-width search (asymmetric
/// growth; TreeSearch::tree_shape gives the shape itself).

#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include <lookahead/dynamics/environment.hpp>
#include <lookahead/rl/search/search_result.hpp>
#include <lookahead/rl/search/simulator_model.hpp>
#include <lookahead/rl/search/uct.hpp>

namespace lookahead::search {

/// The root value of one simulation count over several seeds.
struct ValueSpread {
  int simulations = 0;
  int seeds = 0;
  double mean = 0.0;
  /// Unbiased sample variance over the seeds (0 for one seed).
  double variance = 0.0;
  double std_dev = 0.0;
  /// Mean of the chosen action's share of the seeds that chose the most common action.
  double action_agreement = 0.0;
};

/// For each count in `simulation_counts` (each >= 1), calls
/// run(simulations, seed) for `seeds` (>= 1) seeds first_seed, first_seed + 1, ...
/// and summarises the root values (and how often the seeds agree on the
/// action). `run` builds its own search and model from the seed, so seeds are
/// independent. Throws Error for bad counts.
std::vector<ValueSpread> root_value_spread(
    const std::function<SearchResult(int simulations, std::uint64_t seed)>& run,
    std::span<const int> simulation_counts, int seeds, std::uint64_t first_seed = 0);

/// root_value_spread for UCT over a SimulatorModel from `root`: seed s sets
/// both the search's seed (uct.seed + s) and the rollouts' (model.seed + s).
std::vector<ValueSpread> uct_root_value_spread(const Environment& root, const UctOptions& uct,
                                               const SimulatorModelOptions& model,
                                               std::span<const int> simulation_counts, int seeds);

/// The TreeShape of the last search of `search` after running it once from
/// `root` (a convenience for experiments).
TreeShape measure_tree_shape(TreeSearch& search, SearchModel& model, const Environment& root);

}  // namespace lookahead::search
