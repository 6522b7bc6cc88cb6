#pragma once
/// \file
/// Gumbel MuZero root search (Danihelka, Guez, Schrittwieser & Silver 2022,
/// "Policy improvement by planning with Gumbel"). At the root: Gumbel-top-m
/// sampling of the actions to consider, sequential halving of the simulation
/// budget over them, and the final action argmax of g + logits + σ(q̂) among
/// the survivors. The policy target is softmax(logits + σ(completed Q)), where
/// unvisited actions take the mixed value and σ(q̂) = (c_visit + max_b N(b))
/// · c_scale · q̂. Below the root, either the paper's deterministic selection
/// argmax_a π'(a) − N(a)/(1 + Σ_b N(b)) with π' the same improved policy of
/// that node, or MuZero's pUCT score.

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

/// How actions below the root are chosen.
enum class GumbelInterior {
  Deterministic,  ///< argmax π'(a) − N(a)/(1 + ΣN): visits track the improved policy (paper)
  Puct            ///< MuZero's pUCT score with c1, c2 (no noise)
};

struct GumbelOptions {
  /// Simulations per search (>= 1). The method is meant for small budgets.
  int simulations = 16;
  /// m: root actions sampled without replacement by Gumbel-top-m (>= 1);
  /// capped by the number of actions with a positive prior.
  int max_considered_actions = 16;
  /// γ of the backups, in [0, 1].
  double discount = 0.997;
  /// c_visit and c_scale of σ (both > 0); the paper's values. (mctx defaults
  /// c_scale to 0.1, which trusts the search's Q less against the prior.)
  double c_visit = 50.0;
  double c_scale = 1.0;
  /// Multiplies the Gumbel noise (>= 0). 0 makes the search deterministic
  /// given the model: the top-m prior actions, and no sampling in the action.
  double gumbel_scale = 1.0;
  GumbelInterior interior = GumbelInterior::Deterministic;
  /// q̂ from the min-max range of the whole tree (false, as MuZero's pUCT),
  /// or of each node's own completed Q (true, as DeepMind's mctx): per node,
  /// small local differences in long undiscounted episodes still move π'.
  bool per_node_normalization = false;
  /// Floor of the whole tree's min-max denominator (>= 0, finite; 0 = plain
  /// min-max): see MinMaxStats::set_min_range.
  double min_max_range = 0.0;
  /// pUCT constants, used only with GumbelInterior::Puct (both > 0).
  double c1 = 1.25;
  double c2 = 19652.0;
  /// Nodes deeper than this are evaluated but not given children (>= 1).
  int max_tree_depth = 1000;
  /// Seeds the Gumbel noise.
  std::uint64_t seed = 0;
  /// Throws Error naming the bad field and its value.
  void validate() const;
};

/// The root action each simulation must visit under sequential halving with
/// `considered` (>= 1) actions and `simulations` (>= 1): entry s is the visit
/// count the chosen action must have before simulation s. Phases number
/// ceil(log2(considered)); each phase gives every remaining action
/// max(1, floor(n / (phases · remaining))) visits, then halves the remaining
/// actions (never below 2); the budget left after the last phase keeps
/// alternating between the final two. With one action the entries are 0, 1, 2...
/// Throws Error for arguments < 1.
std::vector<int> sequential_halving_schedule(int considered, int simulations);

/// σ(q̂) = (c_visit + max_visits) · c_scale · q̂.
double gumbel_sigma(double q_normalized, int max_visits, double c_visit, double c_scale);

/// The paper's mixed value of a node (its eq. 33): with v̂ the model's value
/// and π its prior,
///   v_mix = (v̂ + ΣN / Σ_{b visited} π(b) · Σ_{b visited} π(b) q(b)) / (1 + ΣN);
/// v̂ alone when no child is visited. `prior`, `visits` and `q` have one entry
/// per action; q of unvisited actions is ignored.
double mixed_value(double raw_value, std::span<const double> prior, std::span<const int> visits,
                   std::span<const double> q);

/// What the last Gumbel search did at its root, one entry per action where
/// a vector is indexed by action.
struct GumbelRootStats {
  std::vector<double> logits;  ///< log prior (-inf for a zero prior)
  std::vector<double> gumbel;  ///< g(a), scaled by gumbel_scale
  /// The sampled actions, best g + logits first.
  std::vector<int> considered;
  /// The considered actions with the most visits, among which the action is chosen.
  std::vector<int> survivors;
  /// q(a) = r + γ·V for visited actions, the mixed value for the others.
  std::vector<double> completed_q;
  /// σ(q̂(a)) of the completed Q, q̂ its min-max normalisation.
  std::vector<double> sigma;
  double mixed_value = 0.0;
  /// The halving schedule the root followed.
  std::vector<int> schedule;
};

namespace detail {
class PriorTree;
struct BatchBuffers;
}  // namespace detail

/// Gumbel MuZero search over any SearchModel. SearchResult::policy holds the
/// improved policy softmax(logits + σ(completed Q)) (the training target),
/// not the visit distribution; root_prior is the model's prior (no Dirichlet
/// noise: the Gumbel draw is the exploration). The tree (shared with Puct)
/// is a flat node pool; it is not reused between moves, because sequential
/// halving's schedule assumes a root without visits.
class GumbelSearch final : public TreeSearch {
 public:
  /// Throws Error for invalid options.
  explicit GumbelSearch(GumbelOptions options = {});
  ~GumbelSearch() override;
  GumbelSearch(GumbelSearch&&) noexcept;
  GumbelSearch& operator=(GumbelSearch&&) noexcept;

  std::string_view name() const override { return "gumbel"; }
  TreeShape tree_shape() const override;
  const GumbelOptions& options() const { return options_; }
  /// The root of the last search.
  const GumbelRootStats& root_stats() const { return stats_; }
  const MinMaxStats& min_max() const;

 private:
  friend class BatchedGumbel;
  SearchResult run_fresh(SearchModel& model) override;
  // The steps of one search, which run_fresh and BatchedGumbel drive in the
  // same order (so both make the same draws): start() from the root's
  // checked inference (false for a terminal root: nothing to search), then
  // per simulation select(s) (true when the leaf needs the model) and
  // expand() with the model's checked answer or revisit(), then finish().
  bool start(const Inference& top, int num_actions);
  bool select(int simulation);
  void expand(const Inference& inference, int simulation);
  void revisit(int simulation);
  void back_up(double value, int simulation);
  SearchResult finish();
  int select_root(int simulation);
  int select_deterministic(int node);
  int select_puct(int node);
  // Fills completed_ with node's completed Q and returns its mixed value.
  double complete_q(int node);
  // Fills improved_ with softmax(logits + σ(q̂)) over node's children from completed_.
  void improved_policy(int node);
  double root_score(int action) const;
  // q̂ of a completed Q of the node complete_q last filled.
  double normalized(double q) const;

  GumbelOptions options_;
  Rng rng_;
  int num_actions_ = 0;
  std::unique_ptr<detail::PriorTree> tree_;
  std::vector<double> completed_;  // per-node scratch, reused so selection does not allocate
  std::vector<double> improved_;
  std::vector<double> child_prior_;
  std::vector<int> child_visits_;
  std::vector<double> child_q_;
  double local_min_ = 0.0;  // range of completed_, for per-node normalisation
  double local_max_ = 0.0;
  GumbelRootStats stats_;
  Inference inference_;  // a leaf's recurrent inference
  SearchResult result_;  // the search under way (start to finish)
  double root_model_value_ = 0.0;
  bool searchable_ = false;
  int leaf_node_ = 0;  // the leaf select() reached, for the trace
  int leaf_depth_ = 0;
};

/// B Gumbel searches together: each simulation selects a leaf in every tree
/// and evaluates all leaves that need the model in one
/// SearchModel::recurrent_inference_batch call (the roots in one
/// initial_inference_batch). Tree i's result equals a GumbelSearch(options[i])
/// search with the same model answers (bit for bit when the model's batch
/// answers equal its single ones). Not traced.
class BatchedGumbel {
 public:
  /// One tree per entry; throws Error for an empty list or invalid options.
  explicit BatchedGumbel(std::vector<GumbelOptions> options);
  ~BatchedGumbel();
  BatchedGumbel(BatchedGumbel&&) noexcept;
  BatchedGumbel& operator=(BatchedGumbel&&) noexcept;

  int trees() const { return static_cast<int>(searches_.size()); }
  /// One search per root (roots.size() == trees(), Error otherwise).
  std::vector<SearchResult> search(SearchModel& model, std::span<const Environment* const> roots);
  std::vector<SearchResult> search_from_observations(SearchModel& model,
                                                     std::span<const Vec> observations);
  /// Tree i's root statistics of the last search.
  const GumbelRootStats& root_stats(int i) const;
  /// Model calls of the last search: batched calls and the leaves they held.
  long long batch_calls() const;
  long long batched_leaves() const;

 private:
  struct Steps;  // the searches' steps for the shared batched loop
  std::vector<SearchResult> run(SearchModel& model);

  std::vector<GumbelSearch> searches_;
  std::vector<char> live_;  // trees with a non-terminal root
  std::unique_ptr<detail::BatchBuffers> buffers_;
};

}  // namespace lookahead::search
