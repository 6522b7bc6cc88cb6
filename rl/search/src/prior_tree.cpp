#include "prior_tree.hpp"

#include <utility>

namespace lookahead::search::detail {

bool PriorTree::advance(int action) {
  if (nodes_.empty() || nodes_[0].first_child < 0 || action < 0 || action >= num_actions_) {
    nodes_.clear();
    return false;
  }
  const int kept = nodes_[0].first_child + action;
  // An afterstate is no root: which outcome happened is the environment's.
  if (nodes_[static_cast<std::size_t>(kept)].state < 0 ||
      nodes_[static_cast<std::size_t>(kept)].chance) {
    nodes_.clear();
    return false;
  }
  // Breadth first: queue_[i] is the old index of new node i, so every
  // parent is copied before its children and each family stays contiguous.
  scratch_.clear();
  queue_.clear();
  queue_.push_back(kept);
  scratch_.push_back(nodes_[static_cast<std::size_t>(kept)]);
  scratch_[0].reward = 0.0;  // a root has no edge into it, as after initial inference
  for (std::size_t i = 0; i < scratch_.size(); ++i) {
    const int old_first = nodes_[static_cast<std::size_t>(queue_[i])].first_child;
    if (old_first < 0) continue;
    scratch_[i].first_child = static_cast<int>(scratch_.size());
    const int count = children(scratch_[i]);
    for (int a = 0; a < count; ++a) {
      queue_.push_back(old_first + a);
      scratch_.push_back(nodes_[static_cast<std::size_t>(old_first + a)]);
    }
  }
  std::swap(nodes_, scratch_);
  min_max_.reset();
  for (const PriorNode& n : nodes_)
    if (n.visits > 0) min_max_.update(n.reward + discount_ * n.value());
  max_depth_ = 0;
  return true;
}

}  // namespace lookahead::search::detail
