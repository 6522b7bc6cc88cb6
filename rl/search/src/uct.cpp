#include <lookahead/rl/search/uct.hpp>

#include <cmath>
#include <limits>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/rl/search/sampling.hpp>

#include "tree_shape.hpp"

namespace lookahead::search {

void UctOptions::validate() const {
  if (simulations < 1) throw make_error("UctOptions: simulations = ", simulations, " must be >= 1");
  if (!std::isfinite(exploration) || exploration < 0)
    throw make_error("UctOptions: exploration = ", exploration, " must be >= 0 and finite");
  if (!std::isfinite(discount) || discount < 0 || discount > 1)
    throw make_error("UctOptions: discount = ", discount, " must be in [0, 1]");
  if (max_tree_depth < 1)
    throw make_error("UctOptions: max_tree_depth = ", max_tree_depth, " must be >= 1");
}

Uct::Uct(UctOptions options) : options_(options), rng_(options.seed) {
  options_.validate();
}

SearchResult Uct::run_fresh(SearchModel& model) {
  const Inference& top = root_inference();
  root_prior_ = top.prior;
  num_actions_ = model.num_actions();
  nodes_.clear();
  Node root;
  root.state = top.state;
  root.terminal = top.terminal;
  root.value = top.value;
  nodes_.push_back(root);
  max_depth_ = 0;
  if (!root.terminal)
    for (int s = 0; s < options_.simulations; ++s) simulate(model, s);

  SearchResult result;
  result.simulations = root.terminal ? 0 : options_.simulations;
  result.nodes = static_cast<int>(nodes_.size());
  result.max_depth = max_depth_;
  result.root_value = nodes_[0].q;
  result.visit_counts.assign(static_cast<std::size_t>(num_actions_), 0);
  result.q_values.assign(static_cast<std::size_t>(num_actions_), 0.0);
  result.root_prior = root_prior_;
  if (nodes_[0].first_child < 0) return result;  // terminal root: nothing to choose
  int best = -1;
  for (int a = 0; a < num_actions_; ++a) {
    const Node& child = nodes_[static_cast<std::size_t>(nodes_[0].first_child + a)];
    result.visit_counts[static_cast<std::size_t>(a)] = child.visits;
    result.q_values[static_cast<std::size_t>(a)] = child.q;
    // The most visited action is the robust choice; its Q breaks ties.
    if (best < 0 || child.visits > result.visit_counts[static_cast<std::size_t>(best)] ||
        (child.visits == result.visit_counts[static_cast<std::size_t>(best)] &&
         child.q > result.q_values[static_cast<std::size_t>(best)]))
      best = a;
  }
  result.action = best;
  result.policy = visit_distribution(result.visit_counts, 1.0);
  return result;
}

void Uct::allocate_children(int node) {
  // The pool may reallocate here, so the caller holds indices, not references.
  const int first = static_cast<int>(nodes_.size());
  nodes_.resize(nodes_.size() + static_cast<std::size_t>(num_actions_));
  nodes_[static_cast<std::size_t>(node)].first_child = first;
}

int Uct::pick_untried(const Node& node) {
  // A uniformly random untried action, so that no action is favoured by its
  // index while the tree is still shallow.
  const int untried = num_actions_ - node.expanded_children;
  int k = static_cast<int>(rng_.below(static_cast<std::uint64_t>(untried)));
  for (int a = 0; a < num_actions_; ++a)
    if (nodes_[static_cast<std::size_t>(node.first_child + a)].state < 0 && k-- == 0) return a;
  return -1;  // unreachable while expanded_children < num_actions_
}

int Uct::select_child(const Node& node) {
  const double log_n = std::log(static_cast<double>(node.visits));
  int best = 0;
  double best_score = -std::numeric_limits<double>::infinity();
  int ties = 0;
  for (int a = 0; a < num_actions_; ++a) {
    const Node& child = nodes_[static_cast<std::size_t>(node.first_child + a)];
    const double score =
        child.q + options_.exploration * std::sqrt(log_n / static_cast<double>(child.visits));
    if (score > best_score) {
      best_score = score;
      best = a;
      ties = 1;
    } else if (score == best_score && rng_.below(static_cast<std::uint64_t>(++ties)) == 0) {
      best = a;  // reservoir choice among exact ties
    }
  }
  return best;
}

void Uct::simulate(SearchModel& model, int simulation) {
  path_.clear();
  path_.push_back(0);
  int node = 0;
  int depth = 0;
  int expanded_action = -1;
  double leaf_value = 0.0;
  // Selection: descend through fully expanded nodes by UCB1.
  for (;;) {
    const Node& n = nodes_[static_cast<std::size_t>(node)];
    if (n.terminal) break;
    if (depth >= options_.max_tree_depth) break;
    if (n.first_child < 0 || n.expanded_children < num_actions_) {
      expanded_action = 0;  // marks "expand here"
      break;
    }
    node = n.first_child + select_child(n);
    ++depth;
    path_.push_back(node);
  }
  trace({Phase::Selection, simulation, node, depth, -1, 0.0});

  if (expanded_action >= 0) {
    // Expansion: one new child per simulation.
    if (nodes_[static_cast<std::size_t>(node)].first_child < 0) allocate_children(node);
    const Node& parent = nodes_[static_cast<std::size_t>(node)];
    expanded_action = pick_untried(parent);
    const int child = parent.first_child + expanded_action;
    model.recurrent_inference(parent.state, expanded_action, inference_);
    check_inference(model, inference_);
    ++nodes_[static_cast<std::size_t>(node)].expanded_children;
    Node& c = nodes_[static_cast<std::size_t>(child)];
    c.state = inference_.state;
    c.reward = inference_.reward;
    c.terminal = inference_.terminal;
    c.value = c.terminal ? 0.0 : inference_.value;
    node = child;
    ++depth;
    path_.push_back(node);
    trace({Phase::Expansion, simulation, node, depth, expanded_action, 0.0});
    // Simulation: the model's leaf value (random rollouts for a simulator).
    leaf_value = c.value;
  } else if (!nodes_[static_cast<std::size_t>(node)].terminal) {
    // At the depth cap the leaf is not expanded; its value from its own
    // expansion stands in for a new rollout.
    leaf_value = nodes_[static_cast<std::size_t>(node)].value;
  }
  if (depth > max_depth_) max_depth_ = depth;
  trace({Phase::Simulation, simulation, node, depth, -1, leaf_value});

  // Backup: G <- r + γ·G up the path, incremental means Q += (G - Q) / N.
  double g = leaf_value;
  for (std::size_t i = path_.size(); i-- > 1;) {
    Node& n = nodes_[static_cast<std::size_t>(path_[i])];
    g = n.reward + options_.discount * g;
    ++n.visits;
    n.q += (g - n.q) / n.visits;
  }
  Node& root = nodes_[0];
  ++root.visits;
  root.q += (g - root.q) / root.visits;
  trace({Phase::Backup, simulation, 0, 0, -1, g});
}

TreeShape Uct::tree_shape() const {
  return detail::shape_of_pool(nodes_, num_actions_, [](const Node& n) { return n.state >= 0; });
}

}  // namespace lookahead::search
