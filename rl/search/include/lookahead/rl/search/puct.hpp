#pragma once
/// \file
/// pUCT / MuZero search (Schrittwieser et al. 2020, appendix B): selection by
///   Q̄(s,a) + P(s,a)·sqrt(N(s))/(1 + N(s,a))·(c1 + log((N(s) + c2 + 1)/c2)),
/// Q̄ the min-max-normalised r + γ·V(child); one model call per simulation
/// expands the leaf with all its children's priors; backups of
/// reward + γ·value; Dirichlet noise on the root prior; the move drawn from
/// the root visit counts with a temperature.

#include <cstdint>
#include <memory>
#include <span>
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
  /// Floor of the min-max normalisation's denominator (>= 0, finite; 0 =
  /// MuZero's plain min-max): see MinMaxStats::set_min_range.
  double min_max_range = 0.0;
  /// τ of the move drawn from the root visit counts (>= 0; 0 is argmax).
  double temperature = 0.0;
  /// Nodes deeper than this are evaluated but not given children (>= 1).
  int max_tree_depth = 1000;
  /// Seeds the noise, the move draw and tie-breaks.
  std::uint64_t seed = 0;
  /// After advance(a), the next search() starts from child a's subtree (its
  /// visits and values kept, fresh root noise) when the model confirms it is
  /// the new root's state (SearchModel::same_state); false always starts a
  /// new tree. The new simulations add to the kept ones.
  bool reuse_tree = false;
  /// Throws Error naming the bad field and its value.
  void validate() const;
};

/// The pUCT score of a child with normalised value `q_normalized`, prior
/// `prior` and `child_visits`, under a parent with `parent_visits`.
double puct_score(double q_normalized, double prior, int parent_visits, int child_visits, double c1,
                  double c2);

namespace detail {
class PuctCore;
struct BatchBuffers;
}  // namespace detail

/// MuZero's search over any SearchModel. The tree is a flat node pool kept
/// between searches, so after the first search the hot loop does not allocate.
class Puct final : public TreeSearch {
 public:
  /// Throws Error for invalid options.
  explicit Puct(PuctOptions options = {});
  ~Puct() override;
  Puct(Puct&&) noexcept;
  Puct& operator=(Puct&&) noexcept;

  std::string_view name() const override { return "puct"; }
  SearchResult search(SearchModel& model, const Environment& root) override;
  SearchResult search_from_observation(SearchModel& model, const Vec& observation) override;
  /// Keeps root child `action`'s subtree for the next search (reuse_tree).
  void advance(int action) override;
  /// Forgets the kept tree: the next search starts afresh.
  void reset_tree();
  /// True when the last search continued a kept tree.
  bool last_search_reused() const { return last_reused_; }
  /// Evaluated nodes per depth and the root's visit share of the last tree.
  TreeShape tree_shape() const override;
  const PuctOptions& options() const { return options_; }
  /// The value range of the last search's tree.
  const MinMaxStats& min_max() const;

 private:
  SearchResult run_fresh(SearchModel& model) override { return run(model, false); }
  SearchResult run(SearchModel& model, bool reused);

  PuctOptions options_;
  std::unique_ptr<detail::PuctCore> core_;
  Inference inference_;                    // a leaf's recurrent inference
  const SearchModel* kept_for_ = nullptr;  // the model the kept tree's handles belong to
  bool kept_ = false;
  bool last_reused_ = false;
};

/// B pUCT searches run together: every simulation selects a leaf in each
/// tree, evaluates all the leaves that need the model in one
/// recurrent_inference_batch call, and backs each up. Tree i uses
/// options[i] (e.g. its own seed), and its result is identical to that of a
/// Puct(options[i]) search from the same root over a deterministic model:
/// the same random draws happen in the same order. Trees are not reused.
class BatchedPuct {
 public:
  /// One tree per entry; throws Error for an empty list or invalid options.
  explicit BatchedPuct(std::vector<PuctOptions> options);
  ~BatchedPuct();
  BatchedPuct(BatchedPuct&&) noexcept;
  BatchedPuct& operator=(BatchedPuct&&) noexcept;

  int trees() const { return static_cast<int>(cores_.size()); }
  /// One search per root (roots.size() == trees(), Error otherwise).
  std::vector<SearchResult> search(SearchModel& model, std::span<const Environment* const> roots);
  std::vector<SearchResult> search_from_observations(SearchModel& model,
                                                     std::span<const Vec> observations);
  /// Model calls of the last search: batched calls and the leaves they held.
  long long batch_calls() const;
  long long batched_leaves() const;

 private:
  std::vector<SearchResult> run(SearchModel& model);

  std::vector<std::unique_ptr<detail::PuctCore>> cores_;
  std::unique_ptr<detail::BatchBuffers> buffers_;
};

}  // namespace lookahead::search
