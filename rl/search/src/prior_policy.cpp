#include <lookahead/rl/search/prior_policy.hpp>

#include <cmath>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/rl/search/sampling.hpp>

namespace lookahead::search {

void PriorPolicyOptions::validate() const {
  if (!std::isfinite(temperature) || temperature < 0)
    throw make_error("PriorPolicyOptions: temperature = ", temperature, " must be >= 0 and finite");
}

PriorPolicy::PriorPolicy(PriorPolicyOptions options) : options_(options), rng_(options.seed) {
  options_.validate();
}

SearchResult PriorPolicy::run_fresh(SearchModel& model) {
  const Inference& top = root_inference();
  const auto b = static_cast<std::size_t>(model.num_actions());
  SearchResult result;
  result.root_value = top.value;
  result.visit_counts.assign(b, 0);
  result.q_values.assign(b, 0.0);
  result.policy = top.prior;
  result.root_prior = top.prior;
  result.nodes = 1;
  if (top.terminal) return result;
  const std::vector<double> p = tempered_distribution(top.prior, options_.temperature);
  result.action = sample_index(p, rng_);
  return result;
}

TreeShape PriorPolicy::tree_shape() const {
  TreeShape shape;
  shape.nodes_per_depth = {1};
  shape.visits_per_depth = {1};
  shape.nodes = 1;
  shape.full_width_nodes = 1;
  return shape;
}

}  // namespace lookahead::search
