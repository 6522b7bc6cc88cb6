#pragma once
/// \file
/// UCT (Kocsis & Szepesvári 2006): the classic four phases per simulation —
/// selection by UCB1, expansion of one new child, simulation (the model's
/// leaf value: random rollouts for SimulatorModel), and backup of the
/// discounted return by incremental means.

#include <cstdint>
#include <string_view>
#include <vector>

#include <lookahead/dynamics/random.hpp>
#include <lookahead/rl/search/search_model.hpp>
#include <lookahead/rl/search/search_result.hpp>

namespace lookahead::search {

struct UctOptions {
  /// Simulations per search (>= 1).
  int simulations = 100;
  /// c in Q(s,a) + c·sqrt(ln N(s) / N(s,a)); sqrt(2) suits returns in [0, 1],
  /// scale it with the return range (>= 0).
  double exploration = 1.4142135623730951;
  /// γ of the backups, in [0, 1]; match the model's rollout discount.
  double discount = 1.0;
  /// Nodes deeper than this are evaluated, not expanded (>= 1).
  int max_tree_depth = 1000;
  /// Seeds the order untried actions are expanded in and tie-breaks.
  std::uint64_t seed = 0;
  /// Throws Error naming the bad field and its value.
  void validate() const;
};

/// UCT over any SearchModel. The node pool is kept between searches, so after
/// the first search the hot loop does not allocate (the model may).
class Uct final : public TreeSearch {
 public:
  /// Throws Error for invalid options.
  explicit Uct(UctOptions options = {});

  std::string_view name() const override { return "uct"; }
  /// Evaluated nodes per depth and the root's visit share of the last tree.
  TreeShape tree_shape() const override;
  const UctOptions& options() const { return options_; }

 private:
  struct Node {
    StateHandle state = -1;  // -1 until the edge into it has been expanded
    int first_child = -1;    // children are contiguous: first_child + action
    int visits = 0;
    int expanded_children = 0;
    double q = 0.0;  // incremental mean of reward + γ·G through the edge into it
    double reward = 0.0;
    double value = 0.0;  // the model's value of its state, from its expansion
    bool terminal = false;
  };

  SearchResult run_fresh(SearchModel& model) override;
  void simulate(SearchModel& model, int simulation);
  int select_child(const Node& node);
  int pick_untried(const Node& node);
  void allocate_children(int node);

  UctOptions options_;
  Rng rng_;
  int num_actions_ = 0;
  std::vector<Node> nodes_;
  std::vector<int> path_;
  Inference inference_;  // a leaf's recurrent inference
  std::vector<double> root_prior_;
  int max_depth_ = 0;
};

}  // namespace lookahead::search
