#pragma once
/// \file
/// Naive depth search: expand every action sequence to a fixed depth d through
/// the SearchModel and back up
///   V(s, k) = max_a [ r(s, a) + γ·V(s', k − 1) ],   V(s, 0) = the model's value,
/// with terminal states worth 0 and not expanded. Full width: without
/// terminals it makes exactly sum_{i=1..d} b^i model calls, the O(b^d) cost
/// that tree search avoids. An ε-random action is an option.

#include <cstdint>
#include <string_view>
#include <vector>

#include <lookahead/dynamics/random.hpp>
#include <lookahead/rl/search/search_model.hpp>
#include <lookahead/rl/search/search_result.hpp>

namespace lookahead::search {

struct DepthSearchOptions {
  /// d: plies expanded below the root (>= 1).
  int depth = 3;
  /// γ of the backed-up return, in [0, 1].
  double discount = 0.997;
  /// Probability of a uniformly random action instead of the best (in [0, 1]).
  double epsilon = 0.0;
  /// A search whose full-width call count sum_{i=1..d} b^i would exceed this
  /// throws Error instead of running for hours (>= 1).
  long long max_model_calls = 10'000'000;
  /// Seeds ε and tie-breaks between equally good actions.
  std::uint64_t seed = 0;
  /// Throws Error naming the bad field and its value.
  void validate() const;
};

/// Exhaustive fixed-depth search. SearchResult::q_values holds the backed-up
/// value of each root action, visit_counts the model calls made below (and
/// for) each root action, simulations the total model calls, and policy the
/// greedy distribution (ties split evenly).
class DepthSearch final : public TreeSearch {
 public:
  /// Throws Error for invalid options.
  explicit DepthSearch(DepthSearchOptions options = {});

  /// search() throws Error if the model's action count makes the search
  /// exceed max_model_calls.
  std::string_view name() const override { return "depth"; }
  /// The full-width tree of the last search (terminal states cut it short).
  TreeShape tree_shape() const override { return shape_; }
  const DepthSearchOptions& options() const { return options_; }
  /// recurrent_inference calls of the last search.
  long long model_calls() const { return calls_; }

 private:
  SearchResult run_fresh(SearchModel& model) override;
  // Best backed-up return below a non-terminal `state` at `level` with model value `value`.
  double best_below(SearchModel& model, StateHandle state, double value, int level);

  DepthSearchOptions options_;
  Rng rng_;
  int num_actions_ = 0;
  long long calls_ = 0;
  std::vector<Inference> scratch_;  // one per level, so recursion does not allocate
  std::vector<double> root_q_;
  std::vector<long long> root_calls_;
  TreeShape shape_;
};

}  // namespace lookahead::search
