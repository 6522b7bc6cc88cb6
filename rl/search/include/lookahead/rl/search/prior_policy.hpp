#pragma once
/// \file
/// Direct policy inference: act from the model's prior at the root alone, with
/// no search (one initial inference per move). The cheapest of the searchers,
/// and the baseline that shows what search adds to a trained policy.

#include <cstdint>
#include <string_view>

#include <lookahead/dynamics/random.hpp>
#include <lookahead/rl/search/search_model.hpp>
#include <lookahead/rl/search/search_result.hpp>

namespace lookahead::search {

struct PriorPolicyOptions {
  /// τ of the draw from prior^(1/τ): 0 is argmax (ties drawn uniformly), 1
  /// samples the prior itself (>= 0).
  double temperature = 0.0;
  /// Seeds the draw.
  std::uint64_t seed = 0;
  /// Throws Error naming the bad field and its value.
  void validate() const;
};

/// The prior as a TreeSearch, so an agent switches between it and the tree
/// searches by construction only. SearchResult: policy and root_prior are the
/// prior, root_value the model's value, simulations 0, nodes 1.
class PriorPolicy final : public TreeSearch {
 public:
  /// Throws Error for invalid options.
  explicit PriorPolicy(PriorPolicyOptions options = {});

  std::string_view name() const override { return "prior"; }
  TreeShape tree_shape() const override;
  const PriorPolicyOptions& options() const { return options_; }

 private:
  SearchResult run_fresh(SearchModel& model) override;

  PriorPolicyOptions options_;
  Rng rng_;
};

}  // namespace lookahead::search
