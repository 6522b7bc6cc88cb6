#include <lookahead/rl/search/puct.hpp>

#include <cmath>
#include <limits>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/rl/search/sampling.hpp>

#include "tree_shape.hpp"

namespace lookahead::search {

void PuctOptions::validate() const {
  if (simulations < 1)
    throw make_error("PuctOptions: simulations = ", simulations, " must be >= 1");
  if (!std::isfinite(discount) || discount < 0 || discount > 1)
    throw make_error("PuctOptions: discount = ", discount, " must be in [0, 1]");
  if (!std::isfinite(c1) || c1 <= 0)
    throw make_error("PuctOptions: c1 = ", c1, " must be > 0 and finite");
  if (!std::isfinite(c2) || c2 <= 0)
    throw make_error("PuctOptions: c2 = ", c2, " must be > 0 and finite");
  if (!std::isfinite(dirichlet_alpha) || dirichlet_alpha <= 0)
    throw make_error("PuctOptions: dirichlet_alpha = ", dirichlet_alpha, " must be > 0 and finite");
  if (!std::isfinite(dirichlet_fraction) || dirichlet_fraction < 0 || dirichlet_fraction > 1)
    throw make_error("PuctOptions: dirichlet_fraction = ", dirichlet_fraction,
                     " must be in [0, 1]");
  if (!std::isfinite(temperature) || temperature < 0)
    throw make_error("PuctOptions: temperature = ", temperature, " must be >= 0 and finite");
  if (max_tree_depth < 1)
    throw make_error("PuctOptions: max_tree_depth = ", max_tree_depth, " must be >= 1");
}

double puct_score(double q_normalized, double prior, int parent_visits, int child_visits, double c1,
                  double c2) {
  const double n = static_cast<double>(parent_visits);
  const double pb_c = (c1 + std::log((n + c2 + 1.0) / c2)) * std::sqrt(n) / (1.0 + child_visits);
  return q_normalized + prior * pb_c;
}

Puct::Puct(PuctOptions options) : options_(options), rng_(options.seed) {
  options_.validate();
}

SearchResult Puct::search(SearchModel& model, const Environment& root) {
  model.begin_search();
  model.initial_inference(root, inference_);
  return run(model);
}

SearchResult Puct::search_from_observation(SearchModel& model, const Vec& observation) {
  model.begin_search();
  model.initial_inference_from_observation(observation, inference_);
  return run(model);
}

void Puct::expand(int node, int depth) {
  // Gives the node its children with the priors in inference_. The pool may
  // reallocate, so nothing holds a Node reference across this call.
  Node& n = nodes_[static_cast<std::size_t>(node)];
  n.state = inference_.state;
  n.reward = inference_.reward;
  n.terminal = inference_.terminal;
  if (n.terminal || depth >= options_.max_tree_depth) return;
  const int first = static_cast<int>(nodes_.size());
  nodes_[static_cast<std::size_t>(node)].first_child = first;
  nodes_.resize(nodes_.size() + static_cast<std::size_t>(num_actions_));
  for (int a = 0; a < num_actions_; ++a)
    nodes_[static_cast<std::size_t>(first + a)].prior =
        inference_.prior[static_cast<std::size_t>(a)];
}

SearchResult Puct::run(SearchModel& model) {
  check_inference(model, inference_);
  num_actions_ = model.num_actions();
  if (num_actions_ < 1) throw make_error(model.name(), ": num_actions() = ", num_actions_);
  nodes_.clear();
  nodes_.emplace_back();
  min_max_.reset();
  max_depth_ = 0;
  const double root_model_value = inference_.value;
  expand(0, 0);

  SearchResult result;
  result.visit_counts.assign(static_cast<std::size_t>(num_actions_), 0);
  result.q_values.assign(static_cast<std::size_t>(num_actions_), 0.0);
  result.root_prior = inference_.prior;
  if (nodes_[0].first_child < 0) {  // terminal root: nothing to search
    result.root_value = 0.0;
    result.nodes = 1;
    return result;
  }
  if (options_.dirichlet_fraction > 0) {
    noise_.resize(static_cast<std::size_t>(num_actions_));
    sample_dirichlet(options_.dirichlet_alpha, noise_, rng_);
    const double f = options_.dirichlet_fraction;
    for (int a = 0; a < num_actions_; ++a) {
      Node& child = nodes_[static_cast<std::size_t>(nodes_[0].first_child + a)];
      child.prior = (1.0 - f) * child.prior + f * noise_[static_cast<std::size_t>(a)];
      result.root_prior[static_cast<std::size_t>(a)] = child.prior;
    }
  }
  for (int s = 0; s < options_.simulations; ++s) simulate(model, s);

  const Node& root = nodes_[0];
  result.simulations = options_.simulations;
  result.nodes = static_cast<int>(nodes_.size());
  result.max_depth = max_depth_;
  result.root_value = root.visits > 0 ? root.value() : root_model_value;
  for (int a = 0; a < num_actions_; ++a) {
    const Node& child = nodes_[static_cast<std::size_t>(root.first_child + a)];
    result.visit_counts[static_cast<std::size_t>(a)] = child.visits;
    if (child.visits > 0)
      result.q_values[static_cast<std::size_t>(a)] =
          child.reward + options_.discount * child.value();
  }
  result.policy = visit_distribution(result.visit_counts, 1.0);
  result.action = select_action(result.visit_counts, options_.temperature, rng_);
  return result;
}

int Puct::select_child(int node) {
  const Node& n = nodes_[static_cast<std::size_t>(node)];
  double unvisited = 0.0;
  if (options_.unvisited_value == UnvisitedValue::ParentMean && n.visits > 0)
    unvisited = min_max_.normalize(n.value());
  int best = 0;
  double best_score = -std::numeric_limits<double>::infinity();
  int ties = 0;
  for (int a = 0; a < num_actions_; ++a) {
    const Node& child = nodes_[static_cast<std::size_t>(n.first_child + a)];
    const double q = child.visits > 0
                         ? min_max_.normalize(child.reward + options_.discount * child.value())
                         : unvisited;
    const double score =
        puct_score(q, child.prior, n.visits, child.visits, options_.c1, options_.c2);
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

void Puct::simulate(SearchModel& model, int simulation) {
  path_.clear();
  actions_.clear();
  path_.push_back(0);
  int node = 0;
  // Selection: down through nodes the model has already evaluated.
  while (nodes_[static_cast<std::size_t>(node)].first_child >= 0) {
    const int a = select_child(node);
    node = nodes_[static_cast<std::size_t>(node)].first_child + a;
    path_.push_back(node);
    actions_.push_back(a);
  }
  const int depth = static_cast<int>(path_.size()) - 1;
  if (depth > max_depth_) max_depth_ = depth;
  trace({Phase::Selection, simulation, node, depth, -1, 0.0});

  double value = 0.0;
  if (nodes_[static_cast<std::size_t>(node)].state < 0) {
    // Expansion: one model call evaluates the leaf and gives its priors.
    const int parent = path_[path_.size() - 2];
    model.recurrent_inference(nodes_[static_cast<std::size_t>(parent)].state, actions_.back(),
                              inference_);
    check_inference(model, inference_);
    expand(node, depth);
    value = inference_.terminal ? 0.0 : inference_.value;
    trace({Phase::Expansion, simulation, node, depth, actions_.back(), 0.0});
  } else if (!nodes_[static_cast<std::size_t>(node)].terminal) {
    // A leaf at the depth cap: its mean so far stands in for a new evaluation.
    value = nodes_[static_cast<std::size_t>(node)].value();
  }
  trace({Phase::Simulation, simulation, node, depth, -1, value});

  // Backup: each node on the path gets the return from its own state; its
  // Q as its parent sees it, r + γ·V, widens the tree's min-max range.
  for (std::size_t i = path_.size(); i-- > 0;) {
    Node& n = nodes_[static_cast<std::size_t>(path_[i])];
    n.value_sum += value;
    ++n.visits;
    min_max_.update(n.reward + options_.discount * n.value());
    value = n.reward + options_.discount * value;
  }
  trace({Phase::Backup, simulation, 0, 0, -1, nodes_[0].value()});
}

TreeShape Puct::tree_shape() const {
  return detail::shape_of_pool(nodes_, num_actions_, [](const Node& n) { return n.state >= 0; });
}

}  // namespace lookahead::search
