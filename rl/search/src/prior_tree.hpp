#pragma once
// Internal: the tree that pUCT and the Gumbel root search share. Flat
// storage: one pool of nodes, the children of a node contiguous at
// first_child + action and always after their parent (so one forward pass
// over the pool assigns depths), indices instead of pointers. A simulation is
// split in two halves around the model call — select_leaf() down to a node
// the model has not evaluated, then expand_leaf() with the model's answer and
// backup() — so a batched search can evaluate the leaves of many trees in one
// call. advance() keeps the subtree of one root child as the next root.
// After the pool has grown to a search's size, nothing here allocates.
//
// A stochastic model's afterstates are chance nodes (Stochastic MuZero):
// their children are the model's outcomes, chosen by the tree itself (the
// outcome with the largest σ(c) / (N(c) + 1), quasi-random sampling that
// keeps the visit shares close to σ) whatever rule the search applies at
// decision nodes; the edge into an afterstate carries no reward and no
// discount (Q(s, a) is the afterstate's value), the edge out of it the
// outcome's reward and γ. advance() does not keep an afterstate as a root.

#include <algorithm>
#include <cstddef>
#include <vector>

#include <lookahead/rl/search/min_max_stats.hpp>
#include <lookahead/rl/search/search_model.hpp>

namespace lookahead::search::detail {

struct PriorNode {
  StateHandle state = -1;  // -1 until the model has been asked about it
  int first_child = -1;    // children are contiguous: first_child + action
  int visits = 0;
  double value_sum = 0.0;  // sum of backed-up values of this node's state
  double reward = 0.0;     // reward of the edge into it
  double prior = 0.0;
  double raw_value = 0.0;  // the model's value of this state (v̂ of Gumbel's mixed value)
  bool terminal = false;
  bool chance = false;  // an afterstate: its children are outcomes
  double value() const { return visits > 0 ? value_sum / static_cast<double>(visits) : 0.0; }
};

class PriorTree {
 public:
  /// A new tree whose root the model evaluated as `root` (already checked).
  /// `capacity_hint` nodes are reserved so the first search does not grow
  /// the pool node by node. `min_range` is the min-max denominator's floor
  /// (MinMaxStats::set_min_range).
  void reset(const Inference& root, int num_actions, int max_tree_depth, double discount,
             double min_range, std::size_t capacity_hint, int num_outcomes = 0) {
    num_actions_ = num_actions;
    num_outcomes_ = num_outcomes;
    max_tree_depth_ = max_tree_depth;
    discount_ = discount;
    if (nodes_.capacity() < capacity_hint) nodes_.reserve(capacity_hint);
    nodes_.clear();
    nodes_.emplace_back();
    min_max_.reset();
    min_max_.set_min_range(min_range);
    max_depth_ = 0;
    expand(0, 0, root);
  }

  /// Keeps the subtree below root child `action` as the new root, copied
  /// breadth first to the front of the pool (children stay contiguous and
  /// after their parents; visit counts and value sums are kept), and
  /// recomputes the min-max range over the kept nodes. Returns false and
  /// empties the tree when that child was never evaluated.
  bool advance(int action);

  bool empty() const { return nodes_.empty(); }
  int num_actions() const { return num_actions_; }
  int size() const { return static_cast<int>(nodes_.size()); }
  PriorNode& node(int i) { return nodes_[static_cast<std::size_t>(i)]; }
  const PriorNode& node(int i) const { return nodes_[static_cast<std::size_t>(i)]; }
  const PriorNode& child(int parent, int action) const {
    return nodes_[static_cast<std::size_t>(node(parent).first_child + action)];
  }
  PriorNode& child(int parent, int action) {
    return nodes_[static_cast<std::size_t>(node(parent).first_child + action)];
  }
  const std::vector<PriorNode>& nodes() const { return nodes_; }
  MinMaxStats& min_max() { return min_max_; }
  const MinMaxStats& min_max() const { return min_max_; }
  int max_depth() const { return max_depth_; }
  double discount() const { return discount_; }
  /// Q of a visited child as its parent sees it: r + γ·V (V for an afterstate).
  double q(const PriorNode& n) const {
    return n.chance ? n.value() : n.reward + discount_ * n.value();
  }
  /// The children of `n`: outcomes for a chance node, else actions.
  int children(const PriorNode& n) const { return n.chance ? num_outcomes_ : num_actions_; }

  /// Selection: from the root through nodes that have children, choosing
  /// select(node) at each; stops at the first node without children.
  template <class Select>
  void select_leaf(Select&& select) {
    path_.clear();
    actions_.clear();
    path_.push_back(0);
    int n = 0;
    while (nodes_[static_cast<std::size_t>(n)].first_child >= 0) {
      const int a = nodes_[static_cast<std::size_t>(n)].chance ? select_outcome(n) : select(n);
      n = nodes_[static_cast<std::size_t>(n)].first_child + a;
      path_.push_back(n);
      actions_.push_back(a);
    }
    max_depth_ = std::max(max_depth_, leaf_depth());
  }
  int leaf() const { return path_.back(); }
  int leaf_depth() const { return static_cast<int>(path_.size()) - 1; }
  /// The leaf has never been evaluated: the model must be asked about
  /// (leaf_parent_state(), leaf_action()).
  bool leaf_needs_model() const { return nodes_[static_cast<std::size_t>(leaf())].state < 0; }
  StateHandle leaf_parent_state() const {
    return nodes_[static_cast<std::size_t>(path_[path_.size() - 2])].state;
  }
  int leaf_action() const { return actions_.back(); }

  /// Expansion: stores the model's answer for the leaf and gives it its
  /// children; returns the value to back up (0 for a terminal state).
  double expand_leaf(const Inference& inference) {
    expand(leaf(), leaf_depth(), inference);
    return inference.terminal ? 0.0 : inference.value;
  }
  /// The value to back up for an already evaluated leaf (terminal, or at the
  /// depth cap, where its mean so far stands in for a new evaluation).
  double revisited_leaf_value() const {
    const PriorNode& n = nodes_[static_cast<std::size_t>(leaf())];
    return n.terminal ? 0.0 : n.value();
  }

  /// Backup: each node on the path gets the return from its own state; its
  /// Q as its parent sees it, r + γ·V, widens the tree's min-max range.
  /// The range grows with the Q that decision nodes compare, so a decision
  /// node below a chance node does not add to it.
  void backup(double value) {
    for (std::size_t i = path_.size(); i-- > 0;) {
      PriorNode& n = nodes_[static_cast<std::size_t>(path_[i])];
      n.value_sum += value;
      ++n.visits;
      if (n.chance) {  // Q(s, a) = V(afterstate): the value goes up unchanged
        min_max_.update(n.value());
        continue;
      }
      if (i == 0 || !nodes_[static_cast<std::size_t>(path_[i - 1])].chance)
        min_max_.update(n.reward + discount_ * n.value());
      value = n.reward + discount_ * value;
    }
  }

 private:
  void expand(int node, int depth, const Inference& inference) {
    // The pool may reallocate, so nothing holds a node reference across this.
    PriorNode& n = nodes_[static_cast<std::size_t>(node)];
    n.state = inference.state;
    n.reward = inference.reward;
    n.terminal = inference.terminal;
    n.chance = inference.chance;
    n.raw_value = n.terminal ? 0.0 : inference.value;
    if (n.terminal || depth >= max_tree_depth_) return;
    const int count = children(n);
    const int first = static_cast<int>(nodes_.size());
    nodes_[static_cast<std::size_t>(node)].first_child = first;
    nodes_.resize(nodes_.size() + static_cast<std::size_t>(count));
    for (int a = 0; a < count; ++a)
      nodes_[static_cast<std::size_t>(first + a)].prior =
          inference.prior[static_cast<std::size_t>(a)];
  }

  // Quasi-random sampling at a chance node: argmax σ(c) / (N(c) + 1), the
  // first on ties (no random draw, so a search's draws do not depend on it).
  int select_outcome(int node) const {
    const int first = nodes_[static_cast<std::size_t>(node)].first_child;
    int best = 0;
    double best_score = -1.0;
    for (int c = 0; c < num_outcomes_; ++c) {
      const PriorNode& o = nodes_[static_cast<std::size_t>(first + c)];
      const double score = o.prior / (1.0 + static_cast<double>(o.visits));
      if (score > best_score) {
        best_score = score;
        best = c;
      }
    }
    return best;
  }

  int num_actions_ = 0;
  int num_outcomes_ = 0;
  int max_tree_depth_ = 1;
  double discount_ = 1.0;
  std::vector<PriorNode> nodes_;
  std::vector<PriorNode> scratch_;  // advance() copies into it, then swaps
  std::vector<int> queue_;          // advance(): old indices in breadth-first order
  std::vector<int> path_;
  std::vector<int> actions_;
  MinMaxStats min_max_;
  int max_depth_ = 0;
};

}  // namespace lookahead::search::detail
