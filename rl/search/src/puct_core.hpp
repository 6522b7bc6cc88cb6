#pragma once
// Internal: one pUCT search over a PriorTree with its own generator, split
// into the steps a driver calls — start (fresh or reused root, root noise),
// then per simulation select() / the model call / finish_*(), then result().
// Puct drives one core with one model call per simulation; BatchedPuct drives
// B cores and evaluates their leaves in one batched call. Both therefore make
// the same random draws in the same order, so their results are identical.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/random.hpp>
#include <lookahead/rl/search/puct.hpp>
#include <lookahead/rl/search/sampling.hpp>

#include "prior_tree.hpp"

namespace lookahead::search::detail {

class PuctCore {
 public:
  explicit PuctCore(const PuctOptions& options) : options_(options), rng_(options.seed) {}

  const PuctOptions& options() const { return options_; }
  PriorTree& tree() { return tree_; }
  const PriorTree& tree() const { return tree_; }

  /// A new tree from the root's (checked) inference; `num_outcomes` is the
  /// model's num_chance_outcomes() (0: a deterministic model).
  void start_fresh(int num_actions, const Inference& root, int num_outcomes = 0) {
    if (root.chance) throw make_error("pUCT: the root inference is a chance node");
    tree_.reset(root, num_actions, options_.max_tree_depth, options_.discount,
                options_.min_max_range,
                1 + static_cast<std::size_t>(options_.simulations + 1) *
                        static_cast<std::size_t>(std::max(num_actions, num_outcomes)),
                num_outcomes);
    root_model_value_ = root.value;
    root_prior_ = root.prior;
    start_root();
  }
  /// Continues the tree advance() kept; the root's children get new noise.
  void start_reused() {
    root_model_value_ = tree_.node(0).raw_value;
    start_root();
  }
  /// Keeps root child `action`'s subtree for start_reused(); false if it cannot.
  bool advance(int action) { return tree_.advance(action); }
  /// The root has children to search.
  bool searchable() const { return !tree_.empty() && tree_.node(0).first_child >= 0; }

  /// Selection; true when the leaf needs the model (tree().leaf_parent_state(), leaf_action()).
  bool select() {
    tree_.select_leaf([this](int n) { return select_child(n); });
    return tree_.leaf_needs_model();
  }
  /// Expansion with the model's (checked) answer and backup; returns the leaf value.
  double finish_expanded(const Inference& inference) {
    const double v = tree_.expand_leaf(inference);
    tree_.backup(v);
    return v;
  }
  /// Backup of an already evaluated leaf; returns the leaf value.
  double finish_revisited() {
    const double v = tree_.revisited_leaf_value();
    tree_.backup(v);
    return v;
  }

  SearchResult result() {
    SearchResult result;
    const int b = tree_.num_actions();
    result.visit_counts.assign(static_cast<std::size_t>(b), 0);
    result.q_values.assign(static_cast<std::size_t>(b), 0.0);
    result.root_prior = root_prior_;
    result.nodes = tree_.size();
    if (!searchable()) return result;  // terminal root: nothing to search
    const PriorNode& root = tree_.node(0);
    result.simulations = options_.simulations;
    result.max_depth = tree_.max_depth();
    result.root_value = root.visits > 0 ? root.value() : root_model_value_;
    for (int a = 0; a < b; ++a) {
      const PriorNode& c = tree_.child(0, a);
      result.visit_counts[static_cast<std::size_t>(a)] = c.visits;
      if (c.visits > 0) result.q_values[static_cast<std::size_t>(a)] = tree_.q(c);
    }
    result.policy = visit_distribution(result.visit_counts, 1.0);
    result.action = select_action(result.visit_counts, options_.temperature, rng_);
    return result;
  }

 private:
  void start_root() {
    const int b = tree_.num_actions();
    // A terminal root keeps the model's prior: it has no children.
    if (!searchable()) return;
    root_prior_.resize(static_cast<std::size_t>(b));
    for (int a = 0; a < b; ++a) root_prior_[static_cast<std::size_t>(a)] = tree_.child(0, a).prior;
    if (options_.dirichlet_fraction > 0) {
      noise_.resize(static_cast<std::size_t>(b));
      sample_dirichlet(options_.dirichlet_alpha, noise_, rng_);
      const double f = options_.dirichlet_fraction;
      for (int a = 0; a < b; ++a) {
        PriorNode& c = tree_.child(0, a);
        c.prior = (1.0 - f) * c.prior + f * noise_[static_cast<std::size_t>(a)];
        root_prior_[static_cast<std::size_t>(a)] = c.prior;
      }
    }
  }

  int select_child(int node) {
    const PriorNode& n = tree_.node(node);
    const MinMaxStats& mm = tree_.min_max();
    double unvisited = 0.0;
    if (options_.unvisited_value == UnvisitedValue::ParentMean && n.visits > 0)
      unvisited = mm.normalize(n.value());
    int best = 0;
    double best_score = -std::numeric_limits<double>::infinity();
    int ties = 0;
    for (int a = 0; a < tree_.num_actions(); ++a) {
      const PriorNode& c = tree_.child(node, a);
      const double q = c.visits > 0 ? mm.normalize(tree_.q(c)) : unvisited;
      const double score = puct_score(q, c.prior, n.visits, c.visits, options_.c1, options_.c2);
      if (score > best_score) {
        best_score = score;
        best = a;
        ties = 1;
      } else if (score == best_score && rng_.below(static_cast<std::uint64_t>(++ties)) == 0) {
        best = a;  // reservoir choice among exact ties (e.g. the first simulation)
      }
    }
    return best;
  }

  PuctOptions options_;
  Rng rng_;
  PriorTree tree_;
  std::vector<double> noise_;
  std::vector<double> root_prior_;
  double root_model_value_ = 0.0;
};

}  // namespace lookahead::search::detail
