#pragma once
// Internal: the TreeShape of a node pool in which every node's children are
// contiguous at first_child and come after it in the pool (so one forward
// pass assigns depths).

#include <algorithm>
#include <limits>
#include <vector>

#include <lookahead/rl/search/search_result.hpp>

namespace lookahead::search::detail {

// sum_{i=0..depth} b^i, saturating instead of overflowing.
inline long long full_width_nodes(int b, int depth) {
  constexpr long long kMax = std::numeric_limits<long long>::max();
  long long total = 0;
  long long level = 1;
  for (int i = 0; i <= depth; ++i) {
    if (total > kMax - level) return kMax;
    total += level;
    if (i < depth) level = level > kMax / b ? kMax : level * b;
  }
  return total;
}

// children(n): how many children node n has at first_child (a chance node's
// outcomes may differ in number from the actions); full-width counts use
// num_actions.
template <class Node, class Evaluated, class Children>
TreeShape shape_of_pool(const std::vector<Node>& nodes, int num_actions, Evaluated evaluated,
                        Children children) {
  TreeShape shape;
  if (nodes.empty() || num_actions < 1) return shape;
  std::vector<int> depth(nodes.size(), 0);
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const Node& n = nodes[i];
    if (i != 0 && !evaluated(n)) continue;  // the root always counts
    const auto d = static_cast<std::size_t>(depth[i]);
    if (shape.nodes_per_depth.size() <= d) {
      shape.nodes_per_depth.resize(d + 1, 0);
      shape.visits_per_depth.resize(d + 1, 0);
    }
    ++shape.nodes_per_depth[d];
    shape.visits_per_depth[d] += n.visits;
    ++shape.nodes;
    if (n.first_child >= 0)
      for (int a = 0, count = children(n); a < count; ++a)
        depth[static_cast<std::size_t>(n.first_child + a)] = depth[i] + 1;
  }
  shape.max_depth = std::max(0, static_cast<int>(shape.nodes_per_depth.size()) - 1);
  shape.full_width_nodes = full_width_nodes(num_actions, shape.max_depth);
  while (full_width_nodes(num_actions, shape.full_width_depth + 1) <= shape.nodes)
    ++shape.full_width_depth;
  const Node& root = nodes[0];
  if (root.first_child >= 0) {
    long long total = 0;
    int best_visits = -1;
    for (int a = 0; a < num_actions; ++a) {
      const int v = nodes[static_cast<std::size_t>(root.first_child + a)].visits;
      total += v;
      if (v > best_visits) {
        best_visits = v;
        shape.best_action = a;
      }
    }
    if (total > 0) shape.best_action_visit_share = static_cast<double>(best_visits) / total;
  }
  return shape;
}

template <class Node, class Evaluated>
TreeShape shape_of_pool(const std::vector<Node>& nodes, int num_actions, Evaluated evaluated) {
  return shape_of_pool(nodes, num_actions, evaluated,
                       [num_actions](const Node&) { return num_actions; });
}

}  // namespace lookahead::search::detail
