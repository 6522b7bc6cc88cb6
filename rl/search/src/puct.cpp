#include <lookahead/rl/search/puct.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/rl/search/sampling.hpp>

#include "batched_driver.hpp"
#include "puct_core.hpp"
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
  if (!std::isfinite(min_max_range) || min_max_range < 0)
    throw make_error("PuctOptions: min_max_range = ", min_max_range, " must be >= 0 and finite");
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

Puct::Puct(PuctOptions options) : options_(options) {
  options_.validate();
  core_ = std::make_unique<detail::PuctCore>(options_);
}

Puct::~Puct() = default;
Puct::Puct(Puct&&) noexcept = default;
Puct& Puct::operator=(Puct&&) noexcept = default;

const MinMaxStats& Puct::min_max() const {
  return core_->tree().min_max();
}

SearchResult Puct::search(SearchModel& model, const Environment& root) {
  // A kept subtree is only valid for the model whose handles it holds, and
  // only if that model says its root is the state we are now in.
  const bool reuse = kept_ && kept_for_ == &model && core_->searchable() &&
                     model.same_state(core_->tree().node(0).state, root);
  kept_ = false;
  if (reuse) return run(model, true);
  infer_root(model, &root, nullptr);
  return run(model, false);
}

SearchResult Puct::search_from_observation(SearchModel& model, const Vec& observation) {
  // A learned model cannot confirm that an observation is the latent of a
  // kept node, so searches from observations always start afresh.
  kept_ = false;
  infer_root(model, nullptr, &observation);
  return run(model, false);
}

void Puct::advance(int action) {
  kept_ = options_.reuse_tree && core_->advance(action);
}

void Puct::reset_tree() {
  kept_ = false;
  core_->advance(-1);  // empties the tree
}

SearchResult Puct::run(SearchModel& model, bool reused) {
  last_reused_ = reused;
  if (reused) {
    core_->start_reused();
  } else {
    core_->start_fresh(model.num_actions(), root_inference(), model.num_chance_outcomes());
  }
  kept_for_ = &model;
  if (!core_->searchable()) return core_->result();
  detail::PriorTree& tree = core_->tree();
  for (int s = 0; s < options_.simulations; ++s) {
    double value = 0.0;
    if (core_->select()) {
      trace({Phase::Selection, s, tree.leaf(), tree.leaf_depth(), -1, 0.0});
      // Expansion: one model call evaluates the leaf and gives its priors.
      model.recurrent_inference(tree.leaf_parent_state(), tree.leaf_action(), inference_);
      check_inference(model, inference_);
      value = core_->finish_expanded(inference_);
      if (tracing()) {
        trace({Phase::Expansion, s, tree.leaf(), tree.leaf_depth(), tree.leaf_action(), 0.0});
        trace({Phase::Simulation, s, tree.leaf(), tree.leaf_depth(), -1, value});
      }
    } else {
      trace({Phase::Selection, s, tree.leaf(), tree.leaf_depth(), -1, 0.0});
      value = core_->finish_revisited();
      trace({Phase::Simulation, s, tree.leaf(), tree.leaf_depth(), -1, value});
    }
    trace({Phase::Backup, s, 0, 0, -1, tree.node(0).value()});
  }
  return core_->result();
}

TreeShape Puct::tree_shape() const {
  const detail::PriorTree& tree = core_->tree();
  return detail::shape_of_pool(
      tree.nodes(), tree.num_actions(), [](const detail::PriorNode& n) { return n.state >= 0; },
      [&tree](const detail::PriorNode& n) { return tree.children(n); });
}

BatchedPuct::BatchedPuct(std::vector<PuctOptions> options)
    : buffers_(std::make_unique<detail::BatchBuffers>()) {
  if (options.empty()) throw make_error("BatchedPuct: needs at least one tree, got 0 options");
  for (const PuctOptions& o : options) {
    o.validate();
    cores_.push_back(std::make_unique<detail::PuctCore>(o));
  }
}

BatchedPuct::~BatchedPuct() = default;
BatchedPuct::BatchedPuct(BatchedPuct&&) noexcept = default;
BatchedPuct& BatchedPuct::operator=(BatchedPuct&&) noexcept = default;

long long BatchedPuct::batch_calls() const {
  return buffers_->calls;
}

long long BatchedPuct::batched_leaves() const {
  return buffers_->leaves;
}

std::vector<SearchResult> BatchedPuct::search(SearchModel& model,
                                              std::span<const Environment* const> roots) {
  detail::infer_roots(model, roots, cores_.size(), *buffers_, "BatchedPuct", "roots");
  return run(model);
}

std::vector<SearchResult> BatchedPuct::search_from_observations(SearchModel& model,
                                                                std::span<const Vec> observations) {
  detail::infer_roots(model, observations, cores_.size(), *buffers_, "BatchedPuct", "observations");
  return run(model);
}

namespace {

// A PuctCore's steps for the shared batched loop.
struct PuctSteps {
  std::vector<std::unique_ptr<detail::PuctCore>>& cores;
  detail::PuctCore& at(std::size_t i) { return *cores[i]; }
  bool live(std::size_t i, int s) { return s < at(i).options().simulations && at(i).searchable(); }
  bool select(std::size_t i, int) { return at(i).select(); }
  StateHandle parent(std::size_t i) { return at(i).tree().leaf_parent_state(); }
  int action(std::size_t i) { return at(i).tree().leaf_action(); }
  void expand(std::size_t i, const Inference& inference, int) { at(i).finish_expanded(inference); }
  void revisit(std::size_t i, int) { at(i).finish_revisited(); }
};

}  // namespace

std::vector<SearchResult> BatchedPuct::run(SearchModel& model) {
  const int b = model.num_actions();
  if (b < 1) throw make_error(model.name(), ": num_actions() = ", b);
  int most = 0;
  for (std::size_t i = 0; i < cores_.size(); ++i) {
    check_inference(model, buffers_->inferences[i]);
    cores_[i]->start_fresh(b, buffers_->inferences[i], model.num_chance_outcomes());
    most = std::max(most, cores_[i]->options().simulations);
  }
  PuctSteps steps{cores_};
  detail::run_simulations(model, most, cores_.size(), steps, *buffers_);
  std::vector<SearchResult> results;
  results.reserve(cores_.size());
  for (const auto& c : cores_) results.push_back(c->result());
  return results;
}

}  // namespace lookahead::search
