#pragma once
/// \file
/// pUCT / MuZero search (Schrittwieser et al. 2020, appendix B): selection by
///   Q̄(s,a) + P(s,a)·sqrt(N(s))/(1 + N(s,a))·(c1 + log((N(s) + c2 + 1)/c2)),
/// Q̄ the min-max-normalised r + γ·V(child); one model call per simulation
/// expands the leaf with all its children's priors; backups of
/// reward + γ·value; Dirichlet noise on the root prior; the move drawn from
/// the root visit counts with a temperature.

#include <cstdint>
#include <string_view>
#include <vector>

#include <lookahead/dynamics/random.hpp>
#include <lookahead/rl/search/min_max_stats.hpp>
#include <lookahead/rl/search/search_model.hpp>
#include <lookahead/rl/search/search_result.hpp>

namespace lookahead::search {

/// What an unvisited child's Q̄ is taken to be during selection.
enum class UnvisitedValue {
  Zero,       ///< 0, the normalised minimum (MuZero): optimistic priors explore
  ParentMean  ///< the parent's normalised mean value: unvisited children neither win nor lose by
              ///< default
};

struct PuctOptions {
  /// Simulations per search (>= 1).
  int simulations = 50;
  /// γ of the backups, in [0, 1].
  double discount = 0.997;
  /// c1 and c2 of the exploration term (both > 0).
  double c1 = 1.25;
  double c2 = 19652.0;
  /// Dirichlet noise on the root prior: α > 0 and the mixing fraction in [0, 1]
  /// (0 turns the noise off). 0.3 / 0.25 as in MuZero's board games.
  double dirichlet_alpha = 0.3;
  double dirichlet_fraction = 0.25;
  UnvisitedValue unvisited_value = UnvisitedValue::Zero;
  /// τ of the move drawn from the root visit counts (>= 0; 0 is argmax).
  double temperature = 0.0;
  /// Nodes deeper than this are evaluated but not given children (>= 1).
  int max_tree_depth = 1000;
  /// Seeds the noise, the move draw and tie-breaks.
  std::uint64_t seed = 0;
  /// Throws Error naming the bad field and its value.
  void validate() const;
};

/// The pUCT score of a child with normalised value `q_normalized`, prior
/// `prior` and `child_visits`, under a parent with `parent_visits`.
double puct_score(double q_normalized, double prior, int parent_visits, int child_visits, double c1,
                  double c2);

/// MuZero's search over any SearchModel. The node pool is kept between
/// searches, so after the first search the hot loop does not allocate.
class Puct final : public TreeSearch {
 public:
  /// Throws Error for invalid options.
  explicit Puct(PuctOptions options = {});

  std::string_view name() const override { return "puct"; }
  SearchResult search(SearchModel& model, const Environment& root) override;
  SearchResult search_from_observation(SearchModel& model, const Vec& observation) override;
  /// Evaluated nodes per depth and the root's visit share of the last tree.
  TreeShape tree_shape() const override;
  const PuctOptions& options() const { return options_; }
  /// The value range of the last search's tree.
  const MinMaxStats& min_max() const { return min_max_; }

 private:
  struct Node {
    StateHandle state = -1;  // -1 until the model has been asked about it
    int first_child = -1;    // children are contiguous: first_child + action
    int visits = 0;
    double value_sum = 0.0;  // sum of backed-up values of this node's state
    double reward = 0.0;     // reward of the edge into it
    double prior = 0.0;
    bool terminal = false;
    double value() const { return visits > 0 ? value_sum / visits : 0.0; }
  };

  SearchResult run(SearchModel& model);
  void expand(int node, int depth);
  void simulate(SearchModel& model, int simulation);
  int select_child(int node);

  PuctOptions options_;
  Rng rng_;
  int num_actions_ = 0;
  std::vector<Node> nodes_;
  std::vector<int> path_;
  std::vector<int> actions_;
  std::vector<double> noise_;
  Inference inference_;
  MinMaxStats min_max_;
  int max_depth_ = 0;
};

}  // namespace lookahead::search
