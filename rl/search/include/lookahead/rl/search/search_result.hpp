#pragma once
/// \file
/// What a tree search returns, the trace hook that shows its phases, and the
/// interface UCT and pUCT share so an episode runner can drive either.

#include <functional>
#include <string_view>
#include <utility>
#include <vector>

#include <lookahead/dynamics/environment.hpp>
#include <lookahead/rl/search/search_model.hpp>

namespace lookahead::search {

/// The statistics of one search from one root.
struct SearchResult {
  /// The chosen root action.
  int action = -1;
  /// The search's value of the root: the mean backed-up discounted return.
  double root_value = 0.0;
  /// N(root, a) for every action.
  std::vector<int> visit_counts;
  /// Q(root, a) = mean of r + γ·G through a; 0 for an unvisited action.
  std::vector<double> q_values;
  /// The root visit distribution N(a) / sum N (τ = 1): the policy target.
  std::vector<double> policy;
  /// The root prior the search used (after Dirichlet noise, for pUCT).
  std::vector<double> root_prior;
  /// Depth of the deepest node reached (the root is depth 0).
  int max_depth = 0;
  int simulations = 0;
  /// Nodes in the tree, the root included.
  int nodes = 0;
};

/// The shape of the last search's tree, for comparing the asymmetric tree of
/// UCT/pUCT with a full-width search of the same depth (O(b^d) nodes).
struct TreeShape {
  /// nodes_per_depth[d]: nodes at depth d that the model evaluated (the root
  /// is depth 0); its size is max_depth + 1.
  std::vector<int> nodes_per_depth;
  /// Visits summed over the nodes at each depth (same size).
  std::vector<long long> visits_per_depth;
  int nodes = 0;  ///< evaluated nodes, the root included
  int max_depth = 0;
  /// Nodes of the full-width tree of depth max_depth: sum_{i=0..d} b^i
  /// (saturates at the largest long long).
  long long full_width_nodes = 0;
  /// The depth a full-width tree with `nodes` nodes would reach: the largest
  /// d with sum_{i=0..d} b^i <= nodes.
  int full_width_depth = 0;
  /// The most visited root action and its share of the root's child visits.
  int best_action = -1;
  double best_action_visit_share = 0.0;
};

/// The four phases of a simulation, in the order they happen.
enum class Phase { Selection, Expansion, Simulation, Backup };
/// "selection", "expansion", "simulation", "backup".
std::string_view phase_name(Phase phase);

/// One phase of one simulation.
struct TraceEvent {
  Phase phase = Phase::Selection;
  int simulation = 0;  ///< 0-based
  /// Selection: the node selection stopped at; Expansion: the new node;
  /// Simulation: the evaluated leaf; Backup: the root.
  int node = 0;
  int depth = 0;       ///< depth of `node`
  int action = -1;     ///< Expansion: the action expanded; else -1
  double value = 0.0;  ///< Simulation: the leaf value; Backup: the return at the root
};

/// Called once per phase per simulation; empty means no tracing (no cost).
using TraceHook = std::function<void(const TraceEvent&)>;

/// A tree search over a SearchModel.
class TreeSearch {
 public:
  virtual ~TreeSearch() = default;
  virtual std::string_view name() const = 0;
  /// Searches from the acting environment (read-only: the model clones it).
  /// The default infers the root (infer_root) and calls run_fresh.
  virtual SearchResult search(SearchModel& model, const Environment& root);
  /// Searches from an observation alone (needs a model that accepts one).
  virtual SearchResult search_from_observation(SearchModel& model, const Vec& observation);
  void set_trace(TraceHook hook) { trace_ = std::move(hook); }
  /// Tells the search that `action` was taken at the root of its last
  /// search. A search that reuses its tree (pUCT with
  /// PuctOptions::reuse_tree) keeps that child's subtree as the root of the
  /// next search(), if the model confirms it is the state the next root is
  /// in (SearchModel::same_state). The default keeps nothing.
  virtual void advance(int /*action*/) {}
  /// The shape of the tree the last search built. The default (a search that
  /// keeps no tree) is an empty shape.
  virtual TreeShape tree_shape() const { return {}; }

 protected:
  /// Every search's prologue: begins a search on `model` and infers the root
  /// from `root` (or, when it is null, from `observation`) into
  /// root_inference(), checked (check_inference) and with at least one
  /// action. Returns the number of actions.
  int infer_root(SearchModel& model, const Environment* root, const Vec* observation);
  /// The search itself, from root_inference() as infer_root left it.
  virtual SearchResult run_fresh(SearchModel& model) = 0;
  const Inference& root_inference() const { return root_; }

  void trace(const TraceEvent& event) const {
    if (trace_) trace_(event);
  }
  bool tracing() const { return static_cast<bool>(trace_); }

 private:
  TraceHook trace_;
  Inference root_;
};

}  // namespace lookahead::search
