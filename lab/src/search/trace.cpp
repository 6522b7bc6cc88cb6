// search-trace: the four phases of MCTS traced simulation by simulation on a
// two-armed toy MDP with known values, and the incremental means of the
// backups converging on them.
#include <array>
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/parallel.hpp>
#include <lookahead/dynamics/random.hpp>
#include <lookahead/rl/search/uct.hpp>

#include "common.hpp"

namespace lookahead::lab {

namespace {

using namespace search_common;
using search::Inference;
using search::Phase;
using search::SearchResult;
using search::StateHandle;
using search::TraceEvent;
using search::Uct;

// A two-armed, depth-2 deterministic MDP with known values:
//   root --a0, r 0--> A --a0, r 0.9 / a1, r 0.1--> end   Q*(root, 0) = 0.9γ
//        --a1, r 0.2--> B --a0, r 0.4 / a1, r 0.5--> end Q*(root, 1) = 0.2 + 0.5γ
// Leaf values are one random rollout to the end.
class ToyModel final : public search::SearchModel {
 public:
  explicit ToyModel(double discount, std::uint64_t seed) : discount_(discount), rng_(seed) {}
  std::string name() const override { return "ToyModel"; }
  int num_actions() const override { return 2; }
  void begin_search() override {}
  void initial_inference(const Environment&, Inference& out) override { fill(0, 0.0, out); }
  void initial_inference_from_observation(const Vec&, Inference& out) override {
    fill(0, 0.0, out);
  }
  void recurrent_inference(StateHandle state, int action, Inference& out) override {
    if (state == 0)
      fill(action == 0 ? 1 : 2, action == 0 ? 0.0 : 0.2, out);
    else if (state == 1 || state == 2)
      fill(3, kLeaf[static_cast<std::size_t>(state - 1)][static_cast<std::size_t>(action)], out);
    else
      throw make_error("ToyModel: state ", state, " is terminal");
  }
  static constexpr std::array<std::array<double, 2>, 2> kLeaf{{{0.9, 0.1}, {0.4, 0.5}}};

 private:
  void fill(StateHandle state, double reward, Inference& out) {
    out.state = state;
    out.reward = reward;
    out.terminal = state == 3;
    out.prior.assign(2, 0.5);
    out.value = rollout(state);
  }
  double rollout(StateHandle state) {
    if (state == 3) return 0.0;
    if (state == 0) {
      const int a = static_cast<int>(rng_.below(2));
      return (a == 0 ? 0.0 : 0.2) + discount_ * rollout(a == 0 ? 1 : 2);
    }
    return kLeaf[static_cast<std::size_t>(state - 1)][rng_.below(2)];
  }
  double discount_;
  Rng rng_;
};

// One row per simulation of a traced search, and the finding on it.
void trace_simulations(const ExperimentSettings& s, double gamma, ExperimentResult& out) {
  const int traced = int_number(s, "traced", by_profile(s, 10, 12, 16));
  auto trace = make_table(
      "", "UCT (c = 0.5, γ = 0.9) on the two-armed toy MDP, one row per simulation",
      {"simulation", "selection_depth", "expanded_node", "expanded_depth", "expanded_action",
       "leaf_value", "backed_up_return", "root_visits", "root_value", "mean_of_returns"});
  ToyModel model(gamma, run_seed(s, 0));
  Uct uct({.simulations = traced, .exploration = 0.5, .discount = gamma, .seed = run_seed(s, 1)});
  std::map<int, std::string> path{{0, ""}};
  int selected = 0;
  std::vector<double> row;
  std::string label;
  double return_sum = 0.0;
  uct.set_trace([&](const TraceEvent& e) {
    switch (e.phase) {
      case Phase::Selection:
        selected = e.node;
        // NaN where nothing is expanded (a revisited leaf): no point in the figure.
        row = {static_cast<double>(e.simulation), static_cast<double>(e.depth), std::nan(""),
               std::nan(""), std::nan("")};
        label = path[e.node].empty() ? "root" : path[e.node];
        break;
      case Phase::Expansion:
        path[e.node] =
            path[selected] + (path[selected].empty() ? "" : "-") + "a" + std::to_string(e.action);
        row[2] = e.node;
        row[3] = e.depth;
        row[4] = e.action;
        label = path[e.node];
        break;
      case Phase::Simulation:
        row.push_back(e.value);
        break;
      case Phase::Backup:
        return_sum += e.value;
        row.push_back(e.value);
        row.push_back(e.simulation + 1);
        row.push_back(std::nan(""));  // root value: filled below from the incremental mean
        row.push_back(return_sum / (e.simulation + 1));
        trace.table.rows.push_back(row);
        trace.table.labels.push_back(label);
        break;
    }
  });
  const SearchResult r = uct.search_from_observation(model, Vec::Zero(1));
  // UCT's root Q is an incremental mean Q += (G - Q)/N; replay it over the
  // backed-up returns to show each step (the last must equal the search's).
  double q = 0.0;
  for (std::size_t i = 0; i < trace.table.rows.size(); ++i) {
    auto& rw = trace.table.rows[i];
    q += (rw[6] - q) / static_cast<double>(i + 1);
    rw[8] = q;
  }
  out.tables.push_back(trace);
  const auto& last = trace.table.rows.back();
  FindingBuilder f;
  f << "Each of the " << f.num("traced_simulations", traced)
    << " simulations selects down the tree by UCB1, expands one new node, evaluates it by a "
       "random rollout and backs the discounted return up: after the last one the root "
       "value (incremental mean) is "
    << f.num("root_value", last[8]) << ", the plain mean of the backed-up returns "
    << f.num("mean_of_returns", last[9]) << ", and the search's own root value "
    << f.num("search_root_value", r.root_value) << ".";
  out.findings.push_back(f.done());
}

ExperimentResult run(const ExperimentSettings& s) {
  ExperimentResult out;
  const double gamma = 0.9;
  const double q0 = gamma * 0.9, q1 = 0.2 + gamma * 0.5;
  trace_simulations(s, gamma, out);

  // Aggregation: incremental means of discounted returns converge on Q*.
  auto agg = make_table("aggregation",
                        "Root value and best-arm Q against simulations (mean over seeds), with "
                        "the exact values",
                        {"simulations", "root_value", "root_value_error", "q_arm0", "q_arm1",
                         "exact_q_arm0", "exact_q_arm1", "best_arm_chosen_fraction",
                         "undiscounted_root_value", "undiscounted_exact"});
  const std::vector<int> counts = s.int_sweep(
      "search-trace", "simulations",
      by_profile(s, std::vector<int>{10, 100, 1000}, std::vector<int>{10, 100, 1000, 10000},
                 std::vector<int>{10, 100, 1000, 10000, 100000}),
      2);
  const int seeds = s.seeds_or(by_profile(s, 4, 10, 20));
  std::vector<double> root_se;  // of the mean root value, per row
  for (std::size_t k = 0; k < counts.size(); ++k) {
    const int n = counts[k];
    std::vector<double> root(static_cast<std::size_t>(seeds)), a0(root.size()), a1(root.size()),
        best(root.size()), undiscounted(root.size());
    parallel_for(seeds, s.threads, [&](int i) {
      const auto u = static_cast<std::size_t>(i);
      ToyModel model(gamma, run_seed(s, 100 + i));
      Uct uct(
          {.simulations = n, .exploration = 0.5, .discount = gamma, .seed = run_seed(s, 200 + i)});
      const SearchResult r = uct.search_from_observation(model, Vec::Zero(1));
      root[u] = r.root_value;
      a0[u] = r.q_values[0];
      a1[u] = r.q_values[1];
      best[u] = r.action == 0 ? 1.0 : 0.0;
      ToyModel model1(1.0, run_seed(s, 300 + i));
      Uct uct1(
          {.simulations = n, .exploration = 0.5, .discount = 1.0, .seed = run_seed(s, 400 + i)});
      undiscounted[u] = uct1.search_from_observation(model1, Vec::Zero(1)).root_value;
    });
    agg.table.rows.push_back({static_cast<double>(n), mean(root), std::fabs(mean(root) - q0),
                              mean(a0), mean(a1), q0, q1, mean(best), mean(undiscounted), 0.9});
    root_se.push_back(standard_error(root));
    s.report_progress(static_cast<int>(k) + 1, static_cast<int>(counts.size()));
  }
  out.tables.push_back(agg);
  const auto& lo = agg.table.rows.front();
  const auto& hi = agg.table.rows.back();
  FindingBuilder f;
  f << "Backups keep the root value an incremental mean of discounted returns, so it converges "
       "on the exact value: its error falls from "
    << f.num("error_few", lo[2]) << " at " << f.num("sims_few", lo[0]) << " simulations to "
    << f.num("error_many", hi[2]) << " at " << f.num("sims_many", hi[0]) << " (exact Q of the arms "
    << f.num("exact_q0", q0) << " and " << f.num("exact_q1", q1) << ", estimated "
    << f.num("q0_many", hi[3]) << " and " << f.num("q1_many", hi[4])
    << "). Without discounting the same tree estimates " << f.num("undiscounted", hi[8])
    << " against the undiscounted " << f.num("undiscounted_exact", 0.9)
    << ": the discount is part of what is being averaged, and mixing it up changes the target.";
  f.add({.name = "error_drop",
         .what = "the error at the fewest simulations minus at the most",
         .effect = lo[2] - hi[2],
         .standard_error = std::hypot(root_se.front(), root_se.back()),
         .n = seeds});
  out.findings.push_back(f.judged("trace-incremental-means"));
  return out;
}

ExperimentSpec make_spec() {
  ExperimentSpec s;
  s.name = "search-trace";
  s.family = "search";
  s.title = "Q1, Q6: the four phases of MCTS at work, and how backpropagation aggregates returns";
  s.questions = {"1.1", "1.6"};
  s.params = {
      {"traced", "simulations traced one by one on the toy MDP", 1, 10000, true, false},
      {"simulations", "simulations per search of the aggregation sweep", 1, 1e6, true, true}};
  s.figures = {
      {"",
       "UCT traced on the two-armed toy MDP: each simulation's backup and the root's incremental "
       "mean",
       {{"simulation",
         "return at the root",
         {pts("simulation", "backed_up_return", "backed-up return"),
          lp("simulation", "root_value", "root value (incremental mean)"),
          pts("simulation", "leaf_value", "rollout value at the new leaf")}},
        {"simulation",
         "depth",
         {lp("simulation", "selection_depth", "selection stopped at"),
          pts("simulation", "expanded_depth", "expanded node")}}}},
      {"aggregation",
       "Incremental means of discounted returns converge on the exact values",
       {{"simulations",
         "|root value - V*|",
         {lp("simulations", "root_value_error", "error")},
         true,
         true},
        {"simulations",
         "Q of each arm",
         {lp("simulations", "q_arm0", "arm 0"), lp("simulations", "q_arm1", "arm 1"),
          lp("simulations", "exact_q_arm0", "exact arm 0"),
          lp("simulations", "exact_q_arm1", "exact arm 1")},
         true}}}};
  s.run = run;
  return s;
}

const Registration registered{make_spec()};

}  // namespace

}  // namespace lookahead::lab
