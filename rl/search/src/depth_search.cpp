#include <lookahead/rl/search/depth_search.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

#include <lookahead/dynamics/error.hpp>

#include "tree_shape.hpp"

namespace lookahead::search {

void DepthSearchOptions::validate() const {
  if (depth < 1) throw make_error("DepthSearchOptions: depth = ", depth, " must be >= 1");
  if (!std::isfinite(discount) || discount < 0 || discount > 1)
    throw make_error("DepthSearchOptions: discount = ", discount, " must be in [0, 1]");
  if (!std::isfinite(epsilon) || epsilon < 0 || epsilon > 1)
    throw make_error("DepthSearchOptions: epsilon = ", epsilon, " must be in [0, 1]");
  if (max_model_calls < 1)
    throw make_error("DepthSearchOptions: max_model_calls = ", max_model_calls, " must be >= 1");
}

DepthSearch::DepthSearch(DepthSearchOptions options) : options_(options), rng_(options.seed) {
  options_.validate();
}

double DepthSearch::best_below(SearchModel& model, StateHandle state, double value, int level) {
  if (level == options_.depth) return value;
  // scratch_[level + 1] holds the child; deeper calls use deeper slots, so
  // its reward survives the recursion below it.
  Inference& child = scratch_[static_cast<std::size_t>(level) + 1];
  double best = -std::numeric_limits<double>::infinity();
  for (int a = 0; a < num_actions_; ++a) {
    const long long calls_before = calls_;
    model.recurrent_inference(state, a, child);
    ++calls_;
    check_inference(model, child);
    ++shape_.nodes_per_depth[static_cast<std::size_t>(level) + 1];
    ++shape_.visits_per_depth[static_cast<std::size_t>(level) + 1];
    shape_.max_depth = std::max(shape_.max_depth, level + 1);
    const double reward = child.reward;
    const double below =
        child.terminal ? 0.0 : best_below(model, child.state, child.value, level + 1);
    const double q = reward + options_.discount * below;
    if (level == 0) {
      root_q_[static_cast<std::size_t>(a)] = q;
      root_calls_[static_cast<std::size_t>(a)] = calls_ - calls_before;
    }
    best = std::max(best, q);
  }
  return best;
}

SearchResult DepthSearch::run_fresh(SearchModel& model) {
  require_deterministic(model, "the naive depth search");
  // scratch_[level] holds a child at that level; the root is the base's.
  scratch_.resize(static_cast<std::size_t>(options_.depth) + 1);
  const Inference& root = root_inference();
  num_actions_ = model.num_actions();
  const long long full = detail::full_width_nodes(num_actions_, options_.depth) - 1;
  if (full > options_.max_model_calls)
    throw make_error("DepthSearch: depth ", options_.depth, " over ", num_actions_,
                     " actions needs ", full,
                     " model calls, more than max_model_calls = ", options_.max_model_calls);
  const auto b = static_cast<std::size_t>(num_actions_);
  calls_ = 0;
  root_q_.assign(b, 0.0);
  root_calls_.assign(b, 0);
  shape_ = {};
  shape_.nodes_per_depth.assign(static_cast<std::size_t>(options_.depth) + 1, 0);
  shape_.visits_per_depth.assign(static_cast<std::size_t>(options_.depth) + 1, 0);
  shape_.nodes_per_depth[0] = 1;
  shape_.visits_per_depth[0] = 1;

  SearchResult result;
  result.root_prior = root.prior;
  result.visit_counts.assign(b, 0);
  result.q_values.assign(b, 0.0);
  if (root.terminal) {
    shape_.nodes_per_depth.resize(1);
    shape_.visits_per_depth.resize(1);
    shape_.nodes = 1;
    result.nodes = 1;
    return result;
  }
  result.root_value = best_below(model, root.state, root.value, 0);

  // Drop the levels terminal states kept empty, then fill in the summary.
  shape_.nodes_per_depth.resize(static_cast<std::size_t>(shape_.max_depth) + 1);
  shape_.visits_per_depth.resize(static_cast<std::size_t>(shape_.max_depth) + 1);
  shape_.nodes = static_cast<int>(std::min<long long>(calls_ + 1, std::numeric_limits<int>::max()));
  shape_.full_width_nodes = detail::full_width_nodes(num_actions_, shape_.max_depth);
  shape_.full_width_depth = 0;
  while (detail::full_width_nodes(num_actions_, shape_.full_width_depth + 1) <= shape_.nodes)
    ++shape_.full_width_depth;

  // Greedy action, exact ties drawn uniformly (reservoir) so that no action
  // is favoured by its index; the policy splits them evenly.
  int best = 0;
  int ties = 0;
  for (int a = 0; a < num_actions_; ++a) {
    const auto i = static_cast<std::size_t>(a);
    result.q_values[i] = root_q_[i];
    result.visit_counts[i] =
        static_cast<int>(std::min<long long>(root_calls_[i], std::numeric_limits<int>::max()));
    if (root_q_[i] > root_q_[static_cast<std::size_t>(best)] || a == 0) {
      best = a;
      ties = 1;
    } else if (root_q_[i] == root_q_[static_cast<std::size_t>(best)] &&
               rng_.below(static_cast<std::uint64_t>(++ties)) == 0) {
      best = a;
    }
  }
  const double top = root_q_[static_cast<std::size_t>(best)];
  result.policy.assign(b, 0.0);
  int count = 0;
  for (std::size_t a = 0; a < b; ++a) count += root_q_[a] == top ? 1 : 0;
  for (std::size_t a = 0; a < b; ++a) result.policy[a] = root_q_[a] == top ? 1.0 / count : 0.0;
  result.action = best;
  if (options_.epsilon > 0 && rng_.uniform() < options_.epsilon)
    result.action = static_cast<int>(rng_.below(b));
  result.simulations =
      static_cast<int>(std::min<long long>(calls_, std::numeric_limits<int>::max()));
  result.nodes = shape_.nodes;
  result.max_depth = shape_.max_depth;
  shape_.best_action = result.action;
  shape_.best_action_visit_share =
      static_cast<double>(root_calls_[static_cast<std::size_t>(result.action)]) /
      static_cast<double>(calls_);
  return result;
}

}  // namespace lookahead::search
