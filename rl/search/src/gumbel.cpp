#include <lookahead/rl/search/gumbel.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/rl/search/puct.hpp>
#include <lookahead/rl/search/sampling.hpp>

#include "batched_driver.hpp"
#include "prior_tree.hpp"
#include "tree_shape.hpp"

namespace lookahead::search {

namespace {

constexpr double kNegInf = -std::numeric_limits<double>::infinity();

void check_positive(const char* field, double value) {
  if (!std::isfinite(value) || value <= 0)
    throw make_error("GumbelOptions: ", field, " = ", value, " must be > 0 and finite");
}

// Softmax in place; -inf entries (zero priors) get probability 0.
void softmax_in_place(std::vector<double>& x) {
  const double top = *std::max_element(x.begin(), x.end());
  double sum = 0.0;
  for (double& v : x) {
    v = std::exp(v - top);
    sum += v;
  }
  for (double& v : x) v /= sum;
}

}  // namespace

void GumbelOptions::validate() const {
  if (simulations < 1)
    throw make_error("GumbelOptions: simulations = ", simulations, " must be >= 1");
  if (max_considered_actions < 1)
    throw make_error("GumbelOptions: max_considered_actions = ", max_considered_actions,
                     " must be >= 1");
  if (!std::isfinite(discount) || discount < 0 || discount > 1)
    throw make_error("GumbelOptions: discount = ", discount, " must be in [0, 1]");
  check_positive("c_visit", c_visit);
  check_positive("c_scale", c_scale);
  if (!std::isfinite(gumbel_scale) || gumbel_scale < 0)
    throw make_error("GumbelOptions: gumbel_scale = ", gumbel_scale, " must be >= 0 and finite");
  check_positive("c1", c1);
  check_positive("c2", c2);
  if (!std::isfinite(min_max_range) || min_max_range < 0)
    throw make_error("GumbelOptions: min_max_range = ", min_max_range, " must be >= 0 and finite");
  if (max_tree_depth < 1)
    throw make_error("GumbelOptions: max_tree_depth = ", max_tree_depth, " must be >= 1");
}

std::vector<int> sequential_halving_schedule(int considered, int simulations) {
  if (considered < 1)
    throw make_error("sequential_halving_schedule: considered = ", considered, " must be >= 1");
  if (simulations < 1)
    throw make_error("sequential_halving_schedule: simulations = ", simulations, " must be >= 1");
  std::vector<int> out;
  out.reserve(static_cast<std::size_t>(simulations));
  if (considered == 1) {
    for (int s = 0; s < simulations; ++s) out.push_back(s);
    return out;
  }
  int phases = 0;
  while ((1 << phases) < considered) ++phases;
  int remaining = considered;
  int visits = 0;
  while (static_cast<int>(out.size()) < simulations) {
    const int extra = std::max(1, simulations / (phases * remaining));
    for (int e = 0; e < extra; ++e)
      for (int r = 0; r < remaining; ++r) out.push_back(visits + e);
    visits += extra;
    remaining = std::max(2, remaining / 2);
  }
  out.resize(static_cast<std::size_t>(simulations));
  return out;
}

double gumbel_sigma(double q_normalized, int max_visits, double c_visit, double c_scale) {
  return (c_visit + static_cast<double>(max_visits)) * c_scale * q_normalized;
}

double mixed_value(double raw_value, std::span<const double> prior, std::span<const int> visits,
                   std::span<const double> q) {
  if (prior.size() != visits.size() || q.size() != visits.size())
    throw make_error("mixed_value: ", prior.size(), " priors, ", visits.size(), " visit counts, ",
                     q.size(), " q values");
  long long total_visits = 0;
  double visited_prior = 0.0;
  double weighted_q = 0.0;
  for (std::size_t a = 0; a < visits.size(); ++a) {
    if (visits[a] <= 0) continue;
    total_visits += visits[a];
    visited_prior += prior[a];
    weighted_q += prior[a] * q[a];
  }
  if (total_visits == 0) return raw_value;
  // A visited action with prior 0 leaves nothing to weight by; its mean Q
  // is then the only estimate besides v̂ (the paper's formula divides by 0).
  double q_estimate = 0.0;
  if (visited_prior > 0) {
    q_estimate = weighted_q / visited_prior;
  } else {
    long long n = 0;
    for (std::size_t a = 0; a < visits.size(); ++a)
      if (visits[a] > 0) {
        q_estimate += visits[a] * q[a];
        n += visits[a];
      }
    q_estimate /= static_cast<double>(n);
  }
  const double n = static_cast<double>(total_visits);
  return (raw_value + n * q_estimate) / (1.0 + n);
}

GumbelSearch::GumbelSearch(GumbelOptions options)
    : options_(options), rng_(options.seed), tree_(std::make_unique<detail::PriorTree>()) {
  options_.validate();
}

GumbelSearch::~GumbelSearch() = default;
GumbelSearch::GumbelSearch(GumbelSearch&&) noexcept = default;
GumbelSearch& GumbelSearch::operator=(GumbelSearch&&) noexcept = default;

const MinMaxStats& GumbelSearch::min_max() const {
  return tree_->min_max();
}

double GumbelSearch::complete_q(int node) {
  const detail::PriorNode& n = tree_->node(node);
  const auto b = static_cast<std::size_t>(num_actions_);
  child_prior_.resize(b);
  child_visits_.resize(b);
  child_q_.resize(b);
  for (std::size_t a = 0; a < b; ++a) {
    const detail::PriorNode& c = tree_->child(node, static_cast<int>(a));
    child_prior_[a] = c.prior;
    child_visits_[a] = c.visits;
    child_q_[a] = c.visits > 0 ? c.reward + options_.discount * c.value() : 0.0;
  }
  const double v_mix = mixed_value(n.raw_value, child_prior_, child_visits_, child_q_);
  completed_.resize(b);
  for (std::size_t a = 0; a < b; ++a) completed_[a] = child_visits_[a] > 0 ? child_q_[a] : v_mix;
  local_min_ = *std::min_element(completed_.begin(), completed_.end());
  local_max_ = *std::max_element(completed_.begin(), completed_.end());
  return v_mix;
}

double GumbelSearch::normalized(double q) const {
  if (!options_.per_node_normalization) return tree_->min_max().normalize(q);
  // Equal values (up to rounding) carry no preference, as in MinMaxStats.
  if (!(local_max_ - local_min_ > 1e-12)) return 0.0;
  return (q - local_min_) / (local_max_ - local_min_);
}

void GumbelSearch::improved_policy(int node) {
  int max_visits = 0;
  for (int a = 0; a < num_actions_; ++a)
    max_visits = std::max(max_visits, tree_->child(node, a).visits);
  improved_.resize(static_cast<std::size_t>(num_actions_));
  for (int a = 0; a < num_actions_; ++a) {
    const auto i = static_cast<std::size_t>(a);
    const double p = tree_->child(node, a).prior;
    const double logit = p > 0 ? std::log(p) : kNegInf;
    improved_[i] = logit + gumbel_sigma(normalized(completed_[i]), max_visits, options_.c_visit,
                                        options_.c_scale);
  }
  softmax_in_place(improved_);
}

double GumbelSearch::root_score(int action) const {
  const auto a = static_cast<std::size_t>(action);
  return stats_.gumbel[a] + stats_.logits[a] + stats_.sigma[a];
}

int GumbelSearch::select_root(int simulation) {
  // σ needs the root's current completed Q; only the considered actions'
  // scores are compared, and those all share max_b N(b).
  complete_q(0);
  int max_visits = 0;
  for (int a = 0; a < num_actions_; ++a)
    max_visits = std::max(max_visits, tree_->child(0, a).visits);
  for (const int a : stats_.considered)
    stats_.sigma[static_cast<std::size_t>(a)] =
        gumbel_sigma(normalized(completed_[static_cast<std::size_t>(a)]), max_visits,
                     options_.c_visit, options_.c_scale);
  const int target = stats_.schedule[static_cast<std::size_t>(simulation)];
  int best = -1;
  double best_score = kNegInf;
  int fewest = std::numeric_limits<int>::max();
  for (const int a : stats_.considered) {
    const int visits = tree_->child(0, a).visits;
    fewest = std::min(fewest, visits);
    if (visits != target) continue;
    const double score = root_score(a);
    if (best < 0 || score > best_score) {
      best = a;
      best_score = score;
    }
  }
  if (best >= 0) return best;
  // Unreachable while every simulation through a root child adds one visit
  // to it; kept so a future change cannot stall the search: the least visited.
  for (const int a : stats_.considered)
    if (tree_->child(0, a).visits == fewest) return a;
  return stats_.considered.front();
}

int GumbelSearch::select_deterministic(int node) {
  complete_q(node);
  improved_policy(node);
  long long total = 0;
  for (int a = 0; a < num_actions_; ++a) total += tree_->child(node, a).visits;
  const double denom = 1.0 + static_cast<double>(total);
  int best = 0;
  double best_score = kNegInf;
  for (int a = 0; a < num_actions_; ++a) {
    // The action whose visit share lags its improved-policy mass the most;
    // ties go to the lower index, which keeps the selection deterministic.
    const double score =
        improved_[static_cast<std::size_t>(a)] - tree_->child(node, a).visits / denom;
    if (score > best_score) {
      best_score = score;
      best = a;
    }
  }
  return best;
}

int GumbelSearch::select_puct(int node) {
  const detail::PriorNode& n = tree_->node(node);
  int best = 0;
  double best_score = kNegInf;
  for (int a = 0; a < num_actions_; ++a) {
    const detail::PriorNode& c = tree_->child(node, a);
    const double q =
        c.visits > 0 ? tree_->min_max().normalize(c.reward + options_.discount * c.value()) : 0.0;
    const double score = puct_score(q, c.prior, n.visits, c.visits, options_.c1, options_.c2);
    if (score > best_score) {
      best_score = score;
      best = a;
    }
  }
  return best;
}

bool GumbelSearch::select(int simulation) {
  detail::PriorTree& tree = *tree_;
  // Selection: the halving schedule at the root, the interior rule below.
  tree.select_leaf([this, simulation](int node) {
    return node == 0                                            ? select_root(simulation)
           : options_.interior == GumbelInterior::Deterministic ? select_deterministic(node)
                                                                : select_puct(node);
  });
  leaf_node_ = tree.leaf();
  leaf_depth_ = tree.leaf_depth();
  trace({Phase::Selection, simulation, leaf_node_, leaf_depth_, -1, 0.0});
  return tree.leaf_needs_model();
}

void GumbelSearch::expand(const Inference& inference, int simulation) {
  const double value = tree_->expand_leaf(inference);
  trace({Phase::Expansion, simulation, leaf_node_, leaf_depth_, tree_->leaf_action(), 0.0});
  back_up(value, simulation);
}

void GumbelSearch::revisit(int simulation) {
  back_up(tree_->revisited_leaf_value(), simulation);
}

void GumbelSearch::back_up(double value, int simulation) {
  trace({Phase::Simulation, simulation, leaf_node_, leaf_depth_, -1, value});
  tree_->backup(value);
  trace({Phase::Backup, simulation, 0, 0, -1, tree_->node(0).value()});
}

SearchResult GumbelSearch::run_fresh(SearchModel& model) {
  require_deterministic(model, "the Gumbel search");
  if (!start(root_inference(), model.num_actions())) return finish();
  for (int s = 0; s < options_.simulations; ++s) {
    if (select(s)) {
      model.recurrent_inference(tree_->leaf_parent_state(), tree_->leaf_action(), inference_);
      check_inference(model, inference_);
      expand(inference_, s);
    } else {
      revisit(s);
    }
  }
  return finish();
}

bool GumbelSearch::start(const Inference& top, int num_actions) {
  num_actions_ = num_actions;
  const auto b = static_cast<std::size_t>(num_actions_);
  root_model_value_ = top.value;
  tree_->reset(top, num_actions_, options_.max_tree_depth, options_.discount,
               options_.min_max_range, 1 + static_cast<std::size_t>(options_.simulations + 1) * b);

  result_ = SearchResult{};
  result_.visit_counts.assign(b, 0);
  result_.q_values.assign(b, 0.0);
  result_.root_prior = top.prior;
  stats_ = {};
  searchable_ = tree_->node(0).first_child >= 0;
  if (!searchable_) {  // terminal root: nothing to search
    result_.nodes = 1;
    return false;
  }

  // Gumbel-top-m: the m largest g(a) + logit(a) are a sample of m actions
  // without replacement from the prior. One draw per action, always, so the
  // random stream does not depend on the prior.
  stats_.logits.resize(b);
  stats_.gumbel.resize(b);
  stats_.sigma.assign(b, 0.0);
  for (std::size_t a = 0; a < b; ++a) {
    const double p = result_.root_prior[a];
    stats_.logits[a] = p > 0 ? std::log(p) : kNegInf;
    stats_.gumbel[a] = options_.gumbel_scale * sample_gumbel(rng_);
  }
  std::vector<int> order;
  for (int a = 0; a < num_actions_; ++a)
    if (result_.root_prior[static_cast<std::size_t>(a)] > 0) order.push_back(a);
  const auto m = std::min(order.size(), static_cast<std::size_t>(options_.max_considered_actions));
  std::stable_sort(order.begin(), order.end(), [this](int x, int y) {
    const auto i = static_cast<std::size_t>(x);
    const auto j = static_cast<std::size_t>(y);
    return stats_.gumbel[i] + stats_.logits[i] > stats_.gumbel[j] + stats_.logits[j];
  });
  order.resize(m);
  stats_.considered = order;
  stats_.schedule = sequential_halving_schedule(static_cast<int>(m), options_.simulations);
  return true;
}

SearchResult GumbelSearch::finish() {
  SearchResult result = std::move(result_);
  result_ = SearchResult{};
  if (!searchable_) return result;
  const auto b = static_cast<std::size_t>(num_actions_);
  const detail::PriorNode& root = tree_->node(0);
  result.simulations = options_.simulations;
  result.nodes = tree_->size();
  result.max_depth = tree_->max_depth();
  result.root_value = root.visits > 0 ? root.value() : root_model_value_;
  int max_visits = 0;
  for (int a = 0; a < num_actions_; ++a) {
    const detail::PriorNode& c = tree_->child(0, a);
    const auto i = static_cast<std::size_t>(a);
    result.visit_counts[i] = c.visits;
    if (c.visits > 0) result.q_values[i] = c.reward + options_.discount * c.value();
    max_visits = std::max(max_visits, c.visits);
  }
  stats_.mixed_value = complete_q(0);
  stats_.completed_q = completed_;
  for (std::size_t a = 0; a < b; ++a)
    stats_.sigma[a] =
        gumbel_sigma(normalized(completed_[a]), max_visits, options_.c_visit, options_.c_scale);
  improved_policy(0);
  result.policy = improved_;

  // The action: among the considered actions visited most (the survivors of
  // the halving), the largest g + logits + σ(q̂).
  int survivor_visits = 0;
  for (const int a : stats_.considered)
    survivor_visits = std::max(survivor_visits, result.visit_counts[static_cast<std::size_t>(a)]);
  double best_score = kNegInf;
  for (const int a : stats_.considered) {
    if (result.visit_counts[static_cast<std::size_t>(a)] != survivor_visits) continue;
    stats_.survivors.push_back(a);
    if (result.action < 0 || root_score(a) > best_score) {
      result.action = a;
      best_score = root_score(a);
    }
  }
  return result;
}

TreeShape GumbelSearch::tree_shape() const {
  return detail::shape_of_pool(tree_->nodes(), num_actions_,
                               [](const detail::PriorNode& n) { return n.state >= 0; });
}

BatchedGumbel::BatchedGumbel(std::vector<GumbelOptions> options)
    : buffers_(std::make_unique<detail::BatchBuffers>()) {
  if (options.empty()) throw make_error("BatchedGumbel: needs at least one tree, got 0 options");
  searches_.reserve(options.size());
  for (const GumbelOptions& o : options) searches_.emplace_back(o);
}

BatchedGumbel::~BatchedGumbel() = default;
BatchedGumbel::BatchedGumbel(BatchedGumbel&&) noexcept = default;
BatchedGumbel& BatchedGumbel::operator=(BatchedGumbel&&) noexcept = default;

long long BatchedGumbel::batch_calls() const {
  return buffers_->calls;
}

long long BatchedGumbel::batched_leaves() const {
  return buffers_->leaves;
}

const GumbelRootStats& BatchedGumbel::root_stats(int i) const {
  if (i < 0 || i >= trees())
    throw make_error("BatchedGumbel::root_stats: tree ", i, " of ", trees());
  return searches_[static_cast<std::size_t>(i)].root_stats();
}

std::vector<SearchResult> BatchedGumbel::search(SearchModel& model,
                                                std::span<const Environment* const> roots) {
  detail::infer_roots(model, roots, searches_.size(), *buffers_, "BatchedGumbel", "roots");
  return run(model);
}

std::vector<SearchResult> BatchedGumbel::search_from_observations(
    SearchModel& model, std::span<const Vec> observations) {
  detail::infer_roots(model, observations, searches_.size(), *buffers_, "BatchedGumbel",
                      "observations");
  return run(model);
}

// A GumbelSearch's steps for the shared batched loop.
struct BatchedGumbel::Steps {
  std::vector<GumbelSearch>& searches;
  const std::vector<char>& live_roots;
  bool live(std::size_t i, int s) const {
    return live_roots[i] && s < searches[i].options().simulations;
  }
  bool select(std::size_t i, int s) { return searches[i].select(s); }
  StateHandle parent(std::size_t i) { return searches[i].tree_->leaf_parent_state(); }
  int action(std::size_t i) { return searches[i].tree_->leaf_action(); }
  void expand(std::size_t i, const Inference& inference, int s) {
    searches[i].expand(inference, s);
  }
  void revisit(std::size_t i, int s) { searches[i].revisit(s); }
};

std::vector<SearchResult> BatchedGumbel::run(SearchModel& model) {
  require_deterministic(model, "the Gumbel search");
  const int b = model.num_actions();
  if (b < 1) throw make_error(model.name(), ": num_actions() = ", b);
  live_.assign(searches_.size(), 0);
  int most = 0;
  for (std::size_t i = 0; i < searches_.size(); ++i) {
    check_inference(model, buffers_->inferences[i]);
    live_[i] = searches_[i].start(buffers_->inferences[i], b) ? 1 : 0;
    most = std::max(most, searches_[i].options().simulations);
  }
  Steps steps{searches_, live_};
  detail::run_simulations(model, most, searches_.size(), steps, *buffers_);
  std::vector<SearchResult> results;
  results.reserve(searches_.size());
  for (GumbelSearch& g : searches_) results.push_back(g.finish());
  return results;
}

}  // namespace lookahead::search
