#include <lookahead/rl/search/experiments.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <memory>
#include <numbers>
#include <numeric>
#include <string>
#include <vector>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/frozen_lake.hpp>
#include <lookahead/dynamics/parallel.hpp>
#include <lookahead/dynamics/random.hpp>
#include <lookahead/dynamics/registry.hpp>
#include <lookahead/rl/search/depth_search.hpp>
#include <lookahead/rl/search/episode.hpp>
#include <lookahead/rl/search/pendulum_search.hpp>
#include <lookahead/rl/search/puct.hpp>
#include <lookahead/rl/search/sampling.hpp>
#include <lookahead/rl/search/search_statistics.hpp>
#include <lookahead/rl/search/simulator_model.hpp>
#include <lookahead/rl/search/uct.hpp>

namespace lookahead::search {

namespace {

using P = ExperimentProfile;
constexpr double kSqrt2 = 1.4142135623730951;

template <class T>
T by_profile(const ExperimentSettings& s, T tiny, T quick, T full) {
  return s.profile == P::Tiny ? tiny : s.profile == P::Quick ? quick : full;
}

int seed_count(const ExperimentSettings& s, int tiny, int quick, int full) {
  return s.seeds > 0 ? s.seeds : by_profile(s, tiny, quick, full);
}

// Run i's seed: distinct for every (base seed, i).
std::uint64_t run_seed(const ExperimentSettings& s, int i) {
  return s.seed * 1'000'003ULL + static_cast<std::uint64_t>(i) * 7919ULL + 1;
}

// A sweep value as labels and findings print it ("0.25", "50").
std::string label_of(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

int int_number(const ExperimentSettings& s, const std::string& key, int fallback) {
  return static_cast<int>(std::lround(s.number(key, fallback)));
}

// The index of `value` in `v` (within `tol`), or v.size().
std::size_t find_value(const std::vector<double>& v, double value, double tol = 1e-9) {
  for (std::size_t i = 0; i < v.size(); ++i)
    if (std::fabs(v[i] - value) <= tol) return i;
  return v.size();
}

void report(const ExperimentSettings& s, int done, int total) {
  if (s.progress) s.progress(done, total);
}

double mean(const std::vector<double>& v) {
  if (v.empty()) return std::nan("");
  return std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

double stddev(const std::vector<double>& v) {
  if (v.size() < 2) return 0.0;
  const double m = mean(v);
  double s = 0.0;
  for (const double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / static_cast<double>(v.size() - 1));
}

std::unique_ptr<Environment> make_env(const std::string& name, const std::string& map = "",
                                      bool slippery = false) {
  EnvSpec spec;
  spec.name = name;
  spec.map = map;
  spec.slippery = slippery;
  return make_environment(spec);
}

ExperimentTable make_table(std::string suffix, std::string caption,
                           std::vector<std::string> header) {
  ExperimentTable t;
  t.suffix = std::move(suffix);
  t.caption = std::move(caption);
  t.table.header = std::move(header);
  return t;
}

// Mean return of closed-loop episodes with a fresh search and model per
// seed (seeded by the run), in parallel over seeds.
struct EpisodeStats {
  double mean_return = 0.0;
  double std_return = 0.0;
  double mean_steps = 0.0;
  double success = 0.0;  // fraction of episodes with a positive return (FrozenLake)
  double mean_max_depth = 0.0;
};

using EpisodeRunner = std::function<EpisodeResult(std::uint64_t seed)>;

EpisodeStats episodes(const ExperimentSettings& s, int seeds, const EpisodeRunner& run,
                      int offset) {
  std::vector<EpisodeResult> r(static_cast<std::size_t>(seeds));
  parallel_for(seeds, s.threads,
               [&](int i) { r[static_cast<std::size_t>(i)] = run(run_seed(s, offset + i)); });
  std::vector<double> returns, steps, depth;
  double wins = 0;
  for (const EpisodeResult& e : r) {
    returns.push_back(e.total_reward);
    steps.push_back(e.steps);
    depth.push_back(e.max_depth);
    if (e.total_reward > 0) ++wins;
  }
  return {mean(returns), stddev(returns), mean(steps), wins / seeds, mean(depth)};
}

// ---------------------------------------------------------------------------
// A two-armed, depth-2 deterministic MDP with known values (the tests' toy):
//   root --a0, r 0--> A --a0, r 0.9 / a1, r 0.1--> end   Q*(root, 0) = 0.9γ
//        --a1, r 0.2--> B --a0, r 0.4 / a1, r 0.5--> end Q*(root, 1) = 0.2 + 0.5γ
// Leaf values are one random rollout to the end.
class ToyModel final : public SearchModel {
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

ExperimentResult search_trace(const ExperimentSettings& s) {
  ExperimentResult out;
  out.name = "search-trace";
  out.question =
      "Q1, Q6: the four phases of MCTS at work, and how backpropagation aggregates returns";
  const double gamma = 0.9;
  const double q0 = gamma * 0.9, q1 = 0.2 + gamma * 0.5;
  const int traced = int_number(s, "traced", by_profile(s, 10, 12, 16));
  auto trace = make_table(
      "", "UCT (c = 0.5, γ = 0.9) on the two-armed toy MDP, one row per simulation",
      {"simulation", "selection_depth", "expanded_node", "expanded_depth", "expanded_action",
       "leaf_value", "backed_up_return", "root_visits", "root_value", "mean_of_returns"});
  {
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
  const int seeds = seed_count(s, 4, 10, 20);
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
    report(s, static_cast<int>(k) + 1, static_cast<int>(counts.size()));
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
  out.findings.push_back(f.done(hi[2] < lo[2] ? "confirms" : "refutes",
                                "incremental means of discounted returns give the right values"));
  return out;
}

// ---------------------------------------------------------------------------
// UCT and pUCT on CartPole with random rollouts: the settings item 4 tuned.
struct CartPoleSearch {
  int simulations = 100;
  double c = 20.0;
  int rollout_depth = 50;
  int rollouts_per_leaf = 1;
  int max_steps = 500;
};

EpisodeResult uct_cartpole(const CartPoleSearch& c, std::uint64_t seed) {
  auto env = make_env("cartpole");
  SimulatorModel model(*env, {.discount = 1.0,
                              .rollout_depth = c.rollout_depth,
                              .rollouts_per_leaf = c.rollouts_per_leaf,
                              .seed = seed + 11});
  Uct uct({.simulations = c.simulations, .exploration = c.c, .discount = 1.0, .seed = seed});
  return run_episode(uct, model, *env, seed, c.max_steps);
}

EpisodeResult puct_cartpole(const CartPoleSearch& c, double c1, double temperature,
                            std::uint64_t seed) {
  auto env = make_env("cartpole");
  SimulatorModel model(*env,
                       {.discount = 1.0, .rollout_depth = c.rollout_depth, .seed = seed + 11});
  PuctOptions o;
  o.simulations = c.simulations;
  o.discount = 1.0;
  o.c1 = c1;
  o.dirichlet_fraction = 0.0;
  o.temperature = temperature;
  o.seed = seed;
  Puct puct(o);
  return run_episode(puct, model, *env, seed, c.max_steps);
}

EpisodeResult uct_lake(const std::string& map, int simulations, double c, std::uint64_t seed,
                       int max_steps) {
  auto env = make_env("frozenlake", map, false);
  SimulatorModel model(*env, {.discount = 0.95, .rollout_depth = 30, .seed = seed + 11});
  Uct uct({.simulations = simulations, .exploration = c, .discount = 0.95, .seed = seed});
  return run_episode(uct, model, *env, seed, max_steps);
}

// Whether row `candidate` is the best of column `col`: "confirms" when it is
// (within 1%) and some other row is clearly worse, "refutes" when another is
// clearly better, "partly" when the column barely depends on the row.
std::string verdict_best(const std::vector<std::vector<double>>& rows, std::size_t col,
                         std::size_t candidate) {
  double best = rows[0][col], worst = rows[0][col];
  for (const auto& r : rows) {
    best = std::max(best, r[col]);
    worst = std::min(worst, r[col]);
  }
  const double x = rows[candidate][col];
  const double tol = 0.01 * std::max(1.0, std::fabs(best));
  if (best - worst <= tol) return "partly";
  if (x >= best - tol) return "confirms";
  return "refutes";
}

ExperimentResult search_ucb_c(const ExperimentSettings& s) {
  ExperimentResult out;
  out.name = "search-ucb-c";
  out.question =
      "Q2, Q7: how the exploration constant (c of UCB1, c1 of pUCT) changes the "
      "search and the return";
  const int seeds = seed_count(s, 2, 5, 10);
  CartPoleSearch cp;
  cp.simulations = int_number(s, "simulations", by_profile(s, 30, 100, 200));
  cp.max_steps = by_profile(s, 60, 500, 500);
  const int lake_sims = cp.simulations;
  const std::vector<double> cs =
      s.sweep("search-ucb-c", "c", {0.0, 0.5, kSqrt2, 5.0, 20.0, 50.0}, 2);
  const std::vector<double> c1s = s.sweep("search-ucb-c", "c1", {0.1, 0.5, 1.25, 2.5, 5.0}, 2);
  auto uct = make_table(
      "",
      "UCT on CartPole-v1 (returns are step counts) and FrozenLake "
      "4x4 (rewards in [0, 1], γ = 0.95) against c; tree shape at the start",
      {"c", "cartpole_return", "cartpole_return_std", "cartpole_max_depth", "cartpole_best_share",
       "lake_success", "lake_steps", "lake_max_depth", "lake_best_share"});
  int done = 0;
  const int total = static_cast<int>(cs.size() + c1s.size());
  for (const double c : cs) {
    CartPoleSearch x = cp;
    x.c = c;
    const EpisodeStats e = episodes(
        s, seeds, [&](std::uint64_t seed) { return uct_cartpole(x, seed); }, 0);
    const EpisodeStats l = episodes(
        s, seeds, [&](std::uint64_t seed) { return uct_lake("4x4", lake_sims, c, seed, 100); },
        1000);
    // Tree shape of one search from each start.
    auto env = make_env("cartpole");
    env->reset(run_seed(s, 7));
    SimulatorModel m(*env, {.discount = 1.0, .rollout_depth = 50, .seed = 3});
    Uct u({.simulations = cp.simulations, .exploration = c, .discount = 1.0, .seed = 5});
    const TreeShape shape = measure_tree_shape(u, m, *env);
    auto lake = make_env("frozenlake", "4x4", false);
    lake->reset(0);
    SimulatorModel lm(*lake, {.discount = 0.95, .rollout_depth = 30, .seed = 3});
    Uct lu({.simulations = lake_sims, .exploration = c, .discount = 0.95, .seed = 5});
    const TreeShape lshape = measure_tree_shape(lu, lm, *lake);
    uct.table.rows.push_back({c, e.mean_return, e.std_return, double(shape.max_depth),
                              shape.best_action_visit_share, l.success, l.mean_steps,
                              double(lshape.max_depth), lshape.best_action_visit_share});
    report(s, ++done, total);
  }
  out.tables.push_back(uct);

  auto puct =
      make_table("puct", "pUCT on CartPole-v1 against c1 (c2 = 19652, no noise)",
                 {"c1", "cartpole_return", "cartpole_return_std", "max_depth", "best_share"});
  for (const double c1 : c1s) {
    const EpisodeStats e = episodes(
        s, seeds, [&](std::uint64_t seed) { return puct_cartpole(cp, c1, 0.0, seed); }, 2000);
    auto env = make_env("cartpole");
    env->reset(run_seed(s, 7));
    SimulatorModel m(*env, {.discount = 1.0, .rollout_depth = 50, .seed = 3});
    Puct p({.simulations = cp.simulations,
            .discount = 1.0,
            .c1 = c1,
            .dirichlet_fraction = 0.0,
            .seed = 5});
    const TreeShape shape = measure_tree_shape(p, m, *env);
    puct.table.rows.push_back(
        {c1, e.mean_return, e.std_return, double(shape.max_depth), shape.best_action_visit_share});
    report(s, ++done, total);
  }
  out.tables.push_back(puct);

  // Findings: the best c per world against √2.
  const auto& rows = uct.table.rows;
  auto best_row = [&](std::size_t col) {
    std::size_t b = 0;
    for (std::size_t i = 1; i < rows.size(); ++i)
      if (rows[i][col] > rows[b][col]) b = i;
    return b;
  };
  const std::size_t bc = best_row(1);
  // √2 is what the claim is about; a sweep without it (1.414 counts) tests nothing.
  const std::size_t sqrt2 = find_value(cs, kSqrt2, 5e-4);
  const bool has_sqrt2 = sqrt2 < cs.size();
  const std::string c_lo = label_of(cs.front()), c_hi = label_of(cs.back());
  {
    FindingBuilder f;
    f << "On CartPole the mean return was " << f.num("cp_return_c" + c_lo, rows[0][1])
      << " with c = " << c_lo << (has_sqrt2 ? ", " : " and ");
    if (has_sqrt2) f << f.num("cp_return_sqrt2", rows[sqrt2][1]) << " with c = √2 and ";
    f << f.num("cp_return_best", rows[bc][1])
      << " with the best c = " << f.num("cp_best_c", rows[bc][0])
      << (has_sqrt2 ? "." : " (c = √2 was not in this sweep).")
      << " UCB1's √2 is the constant of rewards in [0, 1]; CartPole's returns are step counts "
         "in the tens, so c must scale with the return range.";
    out.findings.push_back(
        has_sqrt2 ? f.done(verdict_best(rows, 1, sqrt2),
                           "c = √2 is the theoretical optimum (CartPole, returns above 1)")
                  : f.done());
  }
  {
    const std::size_t bl = best_row(5);
    FindingBuilder f;
    f << "On the 4x4 FrozenLake (rewards in [0, 1]) the success rate was ";
    if (has_sqrt2) f << f.num("lake_success_sqrt2", rows[sqrt2][5]) << " with c = √2 and ";
    f << f.num("lake_success_best", rows[bl][5])
      << " at the best c = " << f.num("lake_best_c", rows[bl][0])
      << (has_sqrt2 ? "." : " (c = √2 was not in this sweep).");
    out.findings.push_back(
        has_sqrt2 ? f.done(verdict_best(rows, 5, sqrt2),
                           "c = √2 is the theoretical optimum (FrozenLake, rewards in [0, 1])")
                  : f.done());
  }
  {
    FindingBuilder f;
    f << "Small c exploits: on CartPole the most visited root action took "
      << f.num("share_c" + c_lo, rows[0][4]) << " of the visits at c = " << c_lo << " and "
      << f.num("share_c" + c_hi, rows.back()[4]) << " at c = " << c_hi
      << ", and the tree reached depth " << f.num("depth_c" + c_lo, rows[0][3]) << " against "
      << f.num("depth_c" + c_hi, rows.back()[3])
      << ": larger c spreads the visits and keeps the tree shallow.";
    const bool holds = rows[0][4] >= rows.back()[4] && rows[0][3] >= rows.back()[3];
    out.findings.push_back(
        f.done(holds ? "confirms" : "partly", "smaller c exploits, larger c explores"));
  }
  {
    const auto& pr = puct.table.rows;
    std::size_t b = 0;
    for (std::size_t i = 1; i < pr.size(); ++i)
      if (pr[i][1] > pr[b][1]) b = i;
    const std::size_t def = find_value(c1s, 1.25);
    FindingBuilder f;
    f << "pUCT's c1 works on min-max normalised values, so its scale does not depend on the "
         "reward: the return was "
      << f.num("puct_low", pr.front()[1]) << " at c1 = " << f.num("c1_low", pr.front()[0])
      << (def < c1s.size() ? ", " : " and ");
    if (def < c1s.size())
      f << f.num("puct_default", pr[def][1]) << " at the default c1 = 1.25 and ";
    f << f.num("puct_high", pr.back()[1]) << " at c1 = " << f.num("c1_high", pr.back()[0])
      << " (best " << f.num("puct_best", pr[b][1]) << " at c1 = " << f.num("c1_best", pr[b][0])
      << "). Tune c (or c1) on the return, from a grid spanning the return range.";
    out.findings.push_back(f.done());
  }
  return out;
}

// ---------------------------------------------------------------------------
ExperimentResult search_simulations(const ExperimentSettings& s) {
  ExperimentResult out;
  out.name = "search-simulations";
  out.question = "Q3: why many simulations from a node rather than one";
  const int seeds = seed_count(s, 8, 20, 40);
  const std::vector<int> counts = s.int_sweep(
      "search-simulations", "simulations",
      by_profile(s, std::vector<int>{1, 4, 16, 64}, std::vector<int>{1, 4, 16, 64, 256, 1024},
                 std::vector<int>{1, 4, 16, 64, 256, 1024, 4096}),
      2);
  auto spread = make_table("",
                           "UCT (c = 20, rollouts of 50) from one CartPole-v1 state: the root "
                           "value and the chosen action over seeds",
                           {"simulations", "root_value_mean", "root_value_std",
                            "root_value_variance", "action_agreement", "seeds"});
  auto env = make_env("cartpole");
  env->reset(run_seed(s, 5));
  std::vector<ValueSpread> v(counts.size());
  parallel_for(static_cast<int>(counts.size()), s.threads, [&](int k) {
    const std::vector<int> one{counts[static_cast<std::size_t>(k)]};
    v[static_cast<std::size_t>(k)] =
        uct_root_value_spread(*env, {.exploration = 20.0, .discount = 1.0, .seed = s.seed * 31},
                              {.discount = 1.0, .rollout_depth = 50, .seed = s.seed * 17}, one,
                              seeds)
            .front();
  });
  for (const ValueSpread& x : v)
    spread.table.rows.push_back(
        {double(x.simulations), x.mean, x.std_dev, x.variance, x.action_agreement, double(seeds)});
  out.tables.push_back(spread);
  report(s, 1, 2);

  auto ret = make_table("return", "UCT on CartPole-v1 episodes against simulations per move",
                        {"simulations", "mean_return", "return_std", "mean_max_depth"});
  const std::vector<int> per_move = s.int_sweep(
      "search-simulations", "episode_simulations",
      by_profile(s, std::vector<int>{2, 10, 40}, std::vector<int>{2, 5, 10, 25, 50, 100, 200},
                 std::vector<int>{2, 5, 10, 25, 50, 100, 200, 400}),
      2);
  const int ep_seeds = seed_count(s, 2, 5, 10);
  CartPoleSearch cp;
  cp.max_steps = by_profile(s, 60, 500, 500);
  for (std::size_t k = 0; k < per_move.size(); ++k) {
    CartPoleSearch x = cp;
    x.simulations = per_move[k];
    const EpisodeStats e = episodes(
        s, ep_seeds, [&](std::uint64_t seed) { return uct_cartpole(x, seed); },
        static_cast<int>(100 * k));
    ret.table.rows.push_back(
        {double(x.simulations), e.mean_return, e.std_return, e.mean_max_depth});
  }
  out.tables.push_back(ret);
  report(s, 2, 2);

  const auto& r = spread.table.rows;
  std::size_t lowest = 0;
  for (std::size_t i = 1; i < r.size(); ++i)
    if (r[i][2] < r[lowest][2]) lowest = i;
  bool falls = true;
  for (std::size_t i = 1; i < r.size(); ++i) falls = falls && r[i][2] <= r[i - 1][2] * 1.05;
  FindingBuilder f;
  f << "Over " << f.num("seeds", seeds) << " seeds the root value's standard deviation was "
    << f.num("std_first", r.front()[2]) << " with " << f.num("sims_first", r.front()[0])
    << (r.front()[0] == 1 ? " simulation and " : " simulations and ")
    << f.num("std_last", r.back()[2]) << " with " << f.num("sims_last", r.back()[0])
    << "; the seeds agreed on the action " << f.num("agree_first", r.front()[4]) << " and "
    << f.num("agree_last", r.back()[4]) << " of the time; the smallest spread was "
    << f.num("std_lowest", r[lowest][2]) << " at " << f.num("sims_lowest", r[lowest][0])
    << ". The mean moves too (" << f.num("mean_first", r.front()[1]) << " to "
    << f.num("mean_last", r.back()[1])
    << "): more simulations also grow the tree deeper, so the estimate changes what it "
       "estimates, not only its noise.";
  out.findings.push_back(
      f.done(falls ? "confirms" : "partly",
             "estimates become more reliable (variance falls) as simulations grow"));
  const auto& e = ret.table.rows;
  FindingBuilder g;
  g << "Closed loop, the return rose from " << g.num("return_few", e.front()[1]) << " at "
    << g.num("sims_few", e.front()[0]) << " simulations per move to "
    << g.num("return_many", e.back()[1]) << " at " << g.num("sims_many", e.back()[0]) << ".";
  out.findings.push_back(g.done(e.back()[1] >= e.front()[1] ? "confirms" : "refutes",
                                "more simulations give better decisions"));
  return out;
}

// ---------------------------------------------------------------------------
// Exact values of a non-slippery FrozenLake: V* (value iteration), and the
// uniform random policy's d-step value (what a depth-d rollout estimates).
struct LakeTruth {
  std::vector<double> optimal;
  std::vector<double> random_rollout;
  std::vector<std::array<double, 4>> q;  // Q* per action
};

LakeTruth lake_truth(const std::string& map, double gamma, int depth) {
  FrozenLakeOptions o;
  o.slippery = false;
  const FrozenLakeEnv env(FrozenLakeMap::named(map), o);
  const int n = env.num_states();
  LakeTruth t;
  t.optimal.assign(static_cast<std::size_t>(n), 0.0);
  t.q.assign(static_cast<std::size_t>(n), {0, 0, 0, 0});
  auto backup = [&](const std::vector<double>& v, int s, int a) {
    double q = 0.0;
    for (const FrozenLakeTransition& tr : env.transitions(s, a))
      q += tr.prob *
           (tr.reward + (tr.terminated ? 0.0 : gamma * v[static_cast<std::size_t>(tr.next_state)]));
    return q;
  };
  for (int it = 0; it < 2000; ++it) {
    std::vector<double> next(static_cast<std::size_t>(n), 0.0);
    for (int s = 0; s < n; ++s) {
      if (env.map().is_terminal(s)) continue;
      double best = -1e300;
      for (int a = 0; a < 4; ++a) best = std::max(best, backup(t.optimal, s, a));
      next[static_cast<std::size_t>(s)] = best;
    }
    t.optimal = next;
  }
  for (int s = 0; s < n; ++s)
    for (int a = 0; a < 4; ++a)
      t.q[static_cast<std::size_t>(s)][static_cast<std::size_t>(a)] =
          env.map().is_terminal(s) ? 0.0 : backup(t.optimal, s, a);
  std::vector<double> v(static_cast<std::size_t>(n), 0.0);
  for (int k = 0; k < depth; ++k) {
    std::vector<double> next(static_cast<std::size_t>(n), 0.0);
    for (int s = 0; s < n; ++s) {
      if (env.map().is_terminal(s)) continue;
      double m = 0.0;
      for (int a = 0; a < 4; ++a) m += 0.25 * backup(v, s, a);
      next[static_cast<std::size_t>(s)] = m;
    }
    v = next;
  }
  t.random_rollout = v;
  return t;
}

ExperimentResult search_rollouts(const ExperimentSettings& s) {
  ExperimentResult out;
  out.name = "search-rollouts";
  out.question =
      "Q4, Q5: what random rollouts contribute to a position's value, against a value "
      "function at the leaves";
  const double gamma = 0.95;
  const int depth = 30;
  const std::string map = "4x4";
  const LakeTruth truth = lake_truth(map, gamma, depth);
  const int rollouts = int_number(s, "rollouts", by_profile(s, 200, 2000, 10000));
  auto per_state =
      make_table("",
                 "Single random rollouts (depth 30, γ = 0.95) from each "
                 "non-terminal state of the non-slippery 4x4 lake, against the "
                 "exact random-policy and optimal values",
                 {"state", "optimal_value", "random_policy_value", "rollout_mean", "rollout_std",
                  "bias_vs_random_policy", "bias_vs_optimal", "rollouts"});
  const FrozenLakeMap lake_map = FrozenLakeMap::named(map);
  std::vector<int> states;
  for (int st = 0; st < lake_map.num_states(); ++st)
    if (!lake_map.is_terminal(st)) states.push_back(st);
  std::vector<std::vector<double>> rows(states.size());
  parallel_for(static_cast<int>(states.size()), s.threads, [&](int k) {
    const int st = states[static_cast<std::size_t>(k)];
    auto e = make_env("frozenlake", map, false);
    e->reset(0);
    e->set_state(Vec::Constant(1, st));
    SimulatorModel m(*e, {.discount = gamma, .rollout_depth = depth, .seed = run_seed(s, k)});
    std::vector<double> values;
    Inference inf;
    for (int i = 0; i < rollouts; ++i) {
      m.begin_search();
      m.initial_inference(*e, inf);
      values.push_back(inf.value);
    }
    const double vr = truth.random_rollout[static_cast<std::size_t>(st)];
    const double vo = truth.optimal[static_cast<std::size_t>(st)];
    rows[static_cast<std::size_t>(k)] = {
        double(st),      vo, vr, mean(values), stddev(values), mean(values) - vr, mean(values) - vo,
        double(rollouts)};
  });
  for (auto& r : rows) per_state.table.rows.push_back(r);
  out.tables.push_back(per_state);
  report(s, 1, 2);

  // The root value of UCT from the start with random rollouts, with the exact
  // V* at the leaves (a perfect value network) and with V* plus noise.
  const std::vector<int> counts =
      s.int_sweep("search-rollouts", "simulations",
                  by_profile(s, std::vector<int>{4, 16, 64}, std::vector<int>{4, 16, 64, 256},
                             std::vector<int>{4, 16, 64, 256, 1024}),
                  1);
  const int seeds = seed_count(s, 6, 20, 40);
  const double v_start = truth.optimal[static_cast<std::size_t>(lake_map.start_state())];
  auto root = make_table(
      "root",
      "UCT (c = 0.5) root value at the start against the exact V*, "
      "by leaf evaluation (mean, spread and bias over seeds)",
      {"simulations", "exact_value", "rollout_mean", "rollout_std", "rollout_bias", "value_mean",
       "value_std", "value_bias", "noisy_value_mean", "noisy_value_std", "noisy_value_bias"});
  for (const int n : counts) {
    std::array<std::vector<double>, 3> est;
    for (auto& e : est) e.assign(static_cast<std::size_t>(seeds), 0.0);
    parallel_for(seeds, s.threads, [&](int i) {
      for (int kind = 0; kind < 3; ++kind) {
        auto e = make_env("frozenlake", map, false);
        e->reset(0);
        SimulatorModelOptions mo{
            .discount = gamma, .rollout_depth = depth, .seed = run_seed(s, 1000 + i)};
        auto noise = std::make_shared<Rng>(run_seed(s, 2000 + i));
        if (kind == 1)
          mo.value_function = [&truth](const Environment& x) {
            return truth.optimal[static_cast<std::size_t>(x.state()(0))];
          };
        if (kind == 2)
          mo.value_function = [&truth, noise](const Environment& x) {
            return truth.optimal[static_cast<std::size_t>(x.state()(0))] +
                   0.1 * sample_standard_normal(*noise);
          };
        SimulatorModel m(*e, mo);
        Uct uct({.simulations = n,
                 .exploration = 0.5,
                 .discount = gamma,
                 .seed = run_seed(s, 3000 + i)});
        est[static_cast<std::size_t>(kind)][static_cast<std::size_t>(i)] =
            uct.search(m, *e).root_value;
      }
    });
    root.table.rows.push_back({double(n), v_start, mean(est[0]), stddev(est[0]),
                               mean(est[0]) - v_start, mean(est[1]), stddev(est[1]),
                               mean(est[1]) - v_start, mean(est[2]), stddev(est[2]),
                               mean(est[2]) - v_start});
  }
  out.tables.push_back(root);
  report(s, 2, 2);

  // Findings.
  const auto& ps = per_state.table.rows;
  const auto start = std::find_if(ps.begin(), ps.end(), [&](const std::vector<double>& r) {
    return r[0] == lake_map.start_state();
  });
  // The largest biases, signed as in the table.
  double max_bias_random = 0.0;
  double max_bias_optimal = 0.0;
  for (const auto& r : ps) {
    if (std::fabs(r[5]) > std::fabs(max_bias_random)) max_bias_random = r[5];
    if (std::fabs(r[6]) > std::fabs(max_bias_optimal)) max_bias_optimal = r[6];
  }
  {
    FindingBuilder f;
    f << "Over " << f.num("rollouts", rollouts)
      << " rollouts per state, the rollout mean misses the random policy's exact value by at most "
      << f.num("max_bias_random", max_bias_random)
      << " in any state (unbiased for that policy), but the optimal value by as much as "
      << f.num("max_bias_optimal", max_bias_optimal) << ": from the start it estimates "
      << f.num("start_rollout", (*start)[3])
      << " where V* = " << f.num("start_optimal", (*start)[1]) << ", with a spread of "
      << f.num("start_std", (*start)[4]) << " per rollout.";
    out.findings.push_back(f.done("partly",
                                  "rollouts give an unbiased, heuristic-free estimate (unbiased "
                                  "only for the rollout policy's value)"));
  }
  {
    const auto& r = root.table.rows.back();
    FindingBuilder f;
    f << "In the search, with " << f.num("sims", r[0]) << " simulations the root value from random "
      << "rollouts was " << f.num("rollout_mean", r[2]) << " (bias " << f.num("rollout_bias", r[4])
      << ", spread " << f.num("rollout_std", r[3]) << "), from exact values at the leaves "
      << f.num("value_mean", r[5]) << " (bias " << f.num("value_bias", r[7]) << ", spread "
      << f.num("value_std", r[6]) << ") and from values with noise of 0.1 "
      << f.num("noisy_mean", r[8]) << " (bias " << f.num("noisy_bias", r[10])
      << "): a value function removes the rollouts' bias toward the random policy, and a noisy "
         "one trades it for its own error. (What bias is left is UCT's: its root value averages "
         "the exploratory moves too.)";
    out.findings.push_back(f.done());
  }
  return out;
}

// ---------------------------------------------------------------------------
// A SimulatorModel whose prior is replaced by a function of the lake state.
class PriorModel final : public SearchModel {
 public:
  PriorModel(SimulatorModel& inner, std::function<void(int, std::vector<double>&)> prior)
      : inner_(inner), prior_(std::move(prior)) {}
  std::string name() const override { return "Prior(" + inner_.name() + ")"; }
  int num_actions() const override { return inner_.num_actions(); }
  void begin_search() override { inner_.begin_search(); }
  void initial_inference(const Environment& root, Inference& out) override {
    inner_.initial_inference(root, out);
    set(out);
  }
  void recurrent_inference(StateHandle state, int action, Inference& out) override {
    inner_.recurrent_inference(state, action, out);
    set(out);
  }
  bool same_state(StateHandle state, const Environment& root) const override {
    return inner_.same_state(state, root);
  }

 private:
  void set(Inference& out) {
    prior_(static_cast<int>(inner_.environment(out.state).state()(0)), out.prior);
  }
  SimulatorModel& inner_;
  std::function<void(int, std::vector<double>&)> prior_;
};

ExperimentResult search_priors(const ExperimentSettings& s) {
  ExperimentResult out;
  out.name = "search-priors";
  out.question = "Q5: how policy priors steer which moves pUCT explores";
  const double gamma = 0.95;
  const std::string map = "8x8";
  const LakeTruth truth = lake_truth(map, gamma, 30);
  // Good: 0.7 on the optimal actions; misleading: 0.7 on the worst; else uniform.
  auto make_prior = [&truth](int kind) {
    return [&truth, kind](int st, std::vector<double>& p) {
      p.assign(4, 0.25);
      if (kind == 0) return;
      const auto& q = truth.q[static_cast<std::size_t>(st)];
      const double target =
          kind == 1 ? *std::max_element(q.begin(), q.end()) : *std::min_element(q.begin(), q.end());
      int hits = 0;
      for (const double x : q) hits += x == target ? 1 : 0;
      for (int a = 0; a < 4; ++a)
        p[static_cast<std::size_t>(a)] =
            q[static_cast<std::size_t>(a)] == target ? 0.7 / hits : 0.3 / (4 - hits);
      if (hits == 4) p.assign(4, 0.25);
    };
  };
  const std::array<std::string, 3> kinds{"uniform", "good", "misleading"};
  const std::vector<int> counts =
      s.int_sweep("search-priors", "simulations",
                  by_profile(s, std::vector<int>{16, 64}, std::vector<int>{16, 64, 256, 1024},
                             std::vector<int>{16, 64, 256, 1024, 4096}),
                  2);
  const int seeds = seed_count(s, 3, 10, 20);
  const int max_steps = by_profile(s, 30, 100, 100);
  const int start = FrozenLakeMap::named(map).start_state();
  const auto& qs = truth.q[static_cast<std::size_t>(start)];
  const double best_q = *std::max_element(qs.begin(), qs.end());
  auto t = make_table(
      "",
      "pUCT on the non-slippery 8x8 lake (rollouts of 30, γ = 0.95): share of "
      "root visits on optimal actions and closed-loop success, by prior",
      {"simulations", "uniform_optimal_share", "good_optimal_share", "misleading_optimal_share",
       "uniform_success", "good_success", "misleading_success"});
  int done = 0;
  for (const int n : counts) {
    std::array<std::vector<double>, 3> share, success;
    for (int k = 0; k < 3; ++k) {
      share[static_cast<std::size_t>(k)].assign(static_cast<std::size_t>(seeds), 0.0);
      success[static_cast<std::size_t>(k)].assign(static_cast<std::size_t>(seeds), 0.0);
    }
    parallel_for(seeds, s.threads, [&](int i) {
      for (int k = 0; k < 3; ++k) {
        auto e = make_env("frozenlake", map, false);
        SimulatorModel sim(*e, {.discount = gamma, .rollout_depth = 30, .seed = run_seed(s, i)});
        PriorModel model(sim, make_prior(k));
        PuctOptions o;
        o.simulations = n;
        o.discount = gamma;
        o.dirichlet_fraction = 0.0;
        o.seed = run_seed(s, 500 + i);
        Puct puct(o);
        e->reset(0);
        const SearchResult r = puct.search(model, *e);
        double on_best = 0.0, all = 0.0;
        for (int a = 0; a < 4; ++a) {
          all += r.visit_counts[static_cast<std::size_t>(a)];
          if (qs[static_cast<std::size_t>(a)] == best_q)
            on_best += r.visit_counts[static_cast<std::size_t>(a)];
        }
        share[static_cast<std::size_t>(k)][static_cast<std::size_t>(i)] = on_best / all;
        Puct actor(o);
        const EpisodeResult ep = run_episode(actor, model, *e, 0, max_steps);
        success[static_cast<std::size_t>(k)][static_cast<std::size_t>(i)] =
            ep.total_reward > 0 ? 1.0 : 0.0;
      }
    });
    t.table.rows.push_back({double(n), mean(share[0]), mean(share[1]), mean(share[2]),
                            mean(success[0]), mean(success[1]), mean(success[2])});
    report(s, ++done, static_cast<int>(counts.size()));
  }
  out.tables.push_back(t);
  const auto& lo = t.table.rows.front();
  const auto& hi = t.table.rows.back();
  FindingBuilder f;
  f << "With " << f.num("sims_few", lo[0]) << " simulations the optimal root actions got "
    << f.num("good_few", lo[2]) << " of the visits under a good prior, "
    << f.num("uniform_few", lo[1]) << " under a uniform one and " << f.num("misleading_few", lo[3])
    << " under a misleading one; at " << f.num("sims_many", hi[0]) << " simulations "
    << f.num("good_many", hi[2]) << ", " << f.num("uniform_many", hi[1]) << " and "
    << f.num("misleading_many", hi[3])
    << ". The prior decides where the first simulations go; the values catch up only as the "
       "visits grow. Closed loop the good prior succeeded "
    << f.num("good_success", hi[5]) << ", uniform " << f.num("uniform_success", hi[4])
    << ", misleading " << f.num("misleading_success", hi[6]) << " of the time.";
  const bool steers = lo[2] > lo[1] && lo[1] >= lo[3];
  out.findings.push_back(
      f.done(steers ? "confirms" : "partly", "priors steer which moves get explored"));
  return out;
}

// ---------------------------------------------------------------------------
double entropy(const std::vector<double>& p) {
  double h = 0.0;
  for (const double x : p)
    if (x > 0) h -= x * std::log(x);
  return h;
}

ExperimentResult search_temperature(const ExperimentSettings& s) {
  ExperimentResult out;
  out.name = "search-temperature";
  out.question = "Q8: how temperature shapes the final move selection";
  const std::vector<double> taus =
      s.sweep("search-temperature", "temperature", {0.0, 0.25, 0.5, 1.0, 2.0}, 2);
  const int seeds = seed_count(s, 2, 5, 10);
  CartPoleSearch cp;
  cp.simulations = int_number(s, "simulations", by_profile(s, 30, 50, 100));
  cp.max_steps = by_profile(s, 60, 500, 500);
  // One search from a fixed state gives the visit counts; each τ turns them
  // into a move distribution.
  auto env = make_env("cartpole");
  env->reset(run_seed(s, 9));
  SimulatorModel m(*env, {.discount = 1.0, .rollout_depth = 50, .seed = 3});
  Puct p({.simulations = 200, .discount = 1.0, .dirichlet_fraction = 0.0, .seed = 5});
  const SearchResult r = p.search(m, *env);
  auto t = make_table("",
                      "pUCT on CartPole-v1: the move distribution of one search's visit "
                      "counts, and the closed-loop return, against τ",
                      {"temperature", "p_most_visited", "entropy", "mean_return", "return_std",
                       "visits_action0", "visits_action1"});
  int done = 0;
  for (const double tau : taus) {
    const std::vector<double> pi = visit_distribution(r.visit_counts, tau);
    const EpisodeStats e = episodes(
        s, seeds, [&](std::uint64_t seed) { return puct_cartpole(cp, 1.25, tau, seed); },
        100 * done);
    t.table.rows.push_back({tau, *std::max_element(pi.begin(), pi.end()), entropy(pi),
                            e.mean_return, e.std_return, double(r.visit_counts[0]),
                            double(r.visit_counts[1])});
    report(s, ++done, static_cast<int>(taus.size()));
  }
  out.tables.push_back(t);
  const auto& rows = t.table.rows;
  // The lowest and highest τ of the sweep, and τ = 1 between them when it was run.
  std::vector<std::size_t> shown{0};
  const std::size_t one = find_value(taus, 1.0);
  if (one > 0 && one + 1 < taus.size()) shown.push_back(one);
  shown.push_back(taus.size() - 1);
  const auto tau = [&](std::size_t i) { return label_of(taus[i]); };
  const auto at_each = [&](FindingBuilder& b, const std::string& name, std::size_t col) {
    for (std::size_t j = 0; j < shown.size(); ++j)
      b << (j == 0                  ? ""
            : j + 1 == shown.size() ? " and "
                                    : ", ")
        << b.num(name + tau(shown[j]), rows[shown[j]][col]) << " at τ = " << tau(shown[j]);
  };
  FindingBuilder f;
  f << "From visit counts " << f.num("visits_0", r.visit_counts[0]) << " / "
    << f.num("visits_1", r.visit_counts[1]) << " the most visited move is played with probability ";
  at_each(f, "p_tau", 1);
  f << " (entropy " << f.num("h_tau" + tau(0), rows[0][2]) << " to "
    << f.num("h_tau" + tau(taus.size() - 1), rows.back()[2]) << "). The return was ";
  at_each(f, "return_tau", 3);
  f << ": sampling spends moves on exploration, which data collection early in "
       "training wants and evaluation (or late training) does not — hence lowering τ.";
  const bool holds = rows[0][3] >= rows.back()[3] && rows[0][2] <= rows.back()[2];
  out.findings.push_back(f.done(holds ? "confirms" : "partly",
                                "τ → 0 is greedy, larger τ explores; lower it over training"));
  return out;
}

// ---------------------------------------------------------------------------
ExperimentResult search_vs_exhaustive(const ExperimentSettings& s) {
  ExperimentResult out;
  out.name = "search-vs-exhaustive";
  out.question = "Q9: MCTS against a full-width depth search at equal model calls";
  const int seeds = seed_count(s, 2, 5, 8);
  const int max_steps = by_profile(s, 60, 500, 500);
  const std::vector<int> depths =
      s.int_sweep("search-vs-exhaustive", "depth",
                  by_profile(s, std::vector<int>{2, 4}, std::vector<int>{2, 4, 6, 8},
                             std::vector<int>{2, 4, 6, 8, 10}),
                  1);
  auto t =
      make_table("",
                 "CartPole-v1: depth search to d (2^(d+1) − 2 model calls) with rollout "
                 "or zero leaf values, against UCT with as many simulations",
                 {"depth", "model_calls", "depth_rollout_return", "depth_zero_return", "uct_return",
                  "uct_max_depth", "uct_nodes_deepest_level", "full_width_depth_same_nodes"});
  int done = 0;
  const int total = static_cast<int>(depths.size()) + 1;
  for (const int d : depths) {
    const int calls = (1 << (d + 1)) - 2;
    auto depth_run = [&](bool zero) {
      return episodes(
          s, seeds,
          [&, zero](std::uint64_t seed) {
            auto env = make_env("cartpole");
            SimulatorModelOptions mo{.discount = 1.0, .rollout_depth = 50, .seed = seed + 11};
            if (zero) mo.value_function = [](const Environment&) { return 0.0; };
            SimulatorModel m(*env, mo);
            DepthSearch ds({.depth = d, .discount = 1.0, .seed = seed});
            return run_episode(ds, m, *env, seed, max_steps);
          },
          zero ? 100 : 0);
    };
    const EpisodeStats dr = depth_run(false);
    const EpisodeStats dz = depth_run(true);
    CartPoleSearch cp;
    cp.simulations = calls;
    cp.max_steps = max_steps;
    const EpisodeStats u = episodes(
        s, seeds, [&](std::uint64_t seed) { return uct_cartpole(cp, seed); }, 200);
    auto env = make_env("cartpole");
    env->reset(run_seed(s, 3));
    SimulatorModel m(*env, {.discount = 1.0, .rollout_depth = 50, .seed = 3});
    Uct uct({.simulations = calls, .exploration = 20.0, .discount = 1.0, .seed = 5});
    const TreeShape shape = measure_tree_shape(uct, m, *env);
    t.table.rows.push_back({double(d), double(calls), dr.mean_return, dz.mean_return, u.mean_return,
                            double(shape.max_depth), double(shape.nodes_per_depth.back()),
                            double(shape.full_width_depth)});
    report(s, ++done, total);
  }
  out.tables.push_back(t);

  // No evaluation function and a sparse reward: the 4x4 lake's goal is 6
  // steps away, so a full-width search sees nothing above depth 6 (4^6
  // sequences); UCT's rollouts reach it.
  auto lake = make_table("lake",
                         "Non-slippery FrozenLake 4x4 with no evaluation function: "
                         "full-width search cost b^d and success, against UCT with "
                         "random rollouts at the same number of model calls",
                         {"depth", "model_calls", "depth_success", "uct_success", "uct_max_depth"});
  const std::vector<int> lake_depths =
      s.int_sweep("search-vs-exhaustive", "lake_depth",
                  by_profile(s, std::vector<int>{2, 3}, std::vector<int>{2, 3, 4, 5},
                             std::vector<int>{2, 3, 4, 5, 6}),
                  2);
  const int lake_seeds = seed_count(s, 2, 5, 8);
  for (const int d : lake_depths) {
    long long calls = 0, level = 1;
    for (int i = 1; i <= d; ++i) calls += (level *= 4);
    const EpisodeStats dz = episodes(
        s, lake_seeds,
        [&](std::uint64_t seed) {
          auto env = make_env("frozenlake", "4x4", false);
          SimulatorModelOptions mo{.discount = 0.95, .rollout_depth = 30, .seed = seed};
          mo.value_function = [](const Environment&) { return 0.0; };
          SimulatorModel m(*env, mo);
          DepthSearch ds({.depth = d, .discount = 0.95, .seed = seed});
          return run_episode(ds, m, *env, seed, 100);
        },
        300);
    const EpisodeStats u = episodes(
        s, lake_seeds,
        [&](std::uint64_t seed) {
          return uct_lake("4x4", static_cast<int>(calls), 0.5, seed, 100);
        },
        400);
    lake.table.rows.push_back({double(d), double(calls), dz.success, u.success, u.mean_max_depth});
  }
  out.tables.push_back(lake);
  report(s, total, total);

  const auto& r = t.table.rows.back();
  FindingBuilder f;
  f << "With " << f.num("calls", r[1]) << " model calls per move, depth search reaches depth "
    << f.num("depth", r[0]) << " in every direction while UCT's asymmetric tree reaches depth "
    << f.num("uct_depth", r[5]) << " (a full-width tree of as many nodes: depth "
    << f.num("full_width_depth", r[7]) << "). Returns: depth search with rollout leaves "
    << f.num("depth_rollout", r[2]) << ", with no evaluation (leaf value 0) "
    << f.num("depth_zero", r[3]) << ", UCT " << f.num("uct", r[4]) << ".";
  out.findings.push_back(f.done(r[5] > r[0] ? "confirms" : "partly",
                                "MCTS grows an asymmetric tree; full-width search costs O(b^d)"));
  const auto& l0 = lake.table.rows.front();
  const auto& l = lake.table.rows.back();
  FindingBuilder g;
  g << "On the 4x4 lake without an evaluation function (the goal is 6 steps away, every other "
       "reward 0), full-width search to depth "
    << g.num("lake_depth_few", l0[0]) << " (" << g.num("lake_calls_few", l0[1])
    << " model calls per move) succeeded " << g.num("depth_success_few", l0[2])
    << " of the time and UCT with random rollouts and as many calls "
    << g.num("uct_success_few", l0[3]) << "; depth search needed depth "
    << g.num("lake_depth", l[0]) << " (" << g.num("lake_calls", l[1])
    << " calls, b^d growth) to succeed " << g.num("depth_success", l[2]) << " of the time (UCT "
    << g.num("uct_success", l[3])
    << "): it sees the goal only within d steps and wanders among equal zeros elsewhere, while "
       "rollouts carry the goal's reward back from beyond the tree.";
  out.findings.push_back(
      g.done(l0[3] > l0[2] ? "confirms" : "partly", "MCTS needs no evaluation function"));
  return out;
}

// ---------------------------------------------------------------------------
ExperimentResult search_pendulum(const ExperimentSettings& s) {
  ExperimentResult out;
  out.name = "search-pendulum";
  out.question =
      "Pendulum-v1 swing-up by MCTS (pUCT over the true simulator, discretised "
      "torques) with a fitted cost-to-go at the leaves, against MPC";
  PendulumValueFitOptions fo;
  fo.angles = int_number(s, "fit_angles", by_profile(s, 12, 16, 16));
  fo.speeds = int_number(s, "fit_speeds", by_profile(s, 7, 9, 9));
  fo.horizon = int_number(s, "fit_horizon", by_profile(s, 80, 100, 100));
  fo.threads = s.threads;
  ValueFitReport fit;
  const PeriodicValueFunction value = fit_pendulum_value(fo, &fit);
  report(s, 1, 2);
  // The MPC numbers measured by `lookahead mpc` (iLQR T = 10) and the
  // computed optima of the same cost (docs/mpc.md).
  struct Start {
    double theta_dot;
    int steps;
    double mpc_reward;
    double optimal_cost;
  };
  const std::array<Start, 2> starts{{{0.0, 200, -412.3, 295.30}, {1.0, 500, -373.56, 280.94}}};
  struct Config {
    int torques;
    int simulations;
    bool value;
  };
  std::vector<Config> configs =
      by_profile(s, std::vector<Config>{{5, 25, true}, {5, 100, true}, {5, 100, false}},
                 std::vector<Config>{{3, 100, true},
                                     {5, 25, true},
                                     {5, 100, true},
                                     {9, 100, true},
                                     {5, 400, true},
                                     {5, 100, false}},
                 std::vector<Config>{{3, 100, true},
                                     {5, 25, true},
                                     {5, 100, true},
                                     {9, 100, true},
                                     {5, 400, true},
                                     {9, 400, true},
                                     {5, 100, false}});
  if (s.params.count("torques") || s.params.count("simulations")) {
    // A grid instead of the hand-picked set: every (torques, simulations)
    // pair with the fitted value, then the main pair without it.
    const std::vector<int> ts = s.int_sweep("search-pendulum", "torques", {5});
    const std::vector<int> ns = s.int_sweep("search-pendulum", "simulations", {100});
    configs.clear();
    for (int tq : ts)
      for (int n : ns) configs.push_back({tq, n, true});
    const bool has5 = std::find(ts.begin(), ts.end(), 5) != ts.end();
    const bool has100 = std::find(ns.begin(), ns.end(), 100) != ns.end();
    configs.push_back({has5 ? 5 : ts.front(), has100 ? 100 : ns.front(), false});
  }
  const PeriodicValueFunction zero(value.basis(), Vec::Zero(value.weights().size()),
                                   value.dynamics_tag());
  auto t = make_table(
      "",
      "Closed-loop total reward of pUCT with leaf value −V (fitted cost-to-go) "
      "or 0, by torque set and simulations, with iLQR MPC (T = 10) and the "
      "optimal cost of the same start",
      {"theta_dot0", "steps", "torques", "simulations", "fitted_value", "total_reward",
       "final_max_abs_angle", "held_upright", "seconds", "mpc_ilqr_reward", "optimal_cost"});
  std::vector<PendulumSearchEpisode> runs(configs.size() * starts.size());
  parallel_for(static_cast<int>(runs.size()), s.threads, [&](int i) {
    const Config& c = configs[static_cast<std::size_t>(i) / starts.size()];
    const Start& st = starts[static_cast<std::size_t>(i) % starts.size()];
    PendulumSearchOptions po;
    po.simulations = c.simulations;
    po.torques = c.torques;
    po.seed = run_seed(s, i);
    runs[static_cast<std::size_t>(i)] = run_pendulum_search(
        c.value ? value : zero, Vec{{std::numbers::pi, st.theta_dot}}, st.steps, po);
  });
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const Config& c = configs[i / starts.size()];
    const Start& st = starts[i % starts.size()];
    const PendulumSearchEpisode& e = runs[i];
    t.table.rows.push_back({st.theta_dot, double(st.steps), double(c.torques),
                            double(c.simulations), c.value ? 1.0 : 0.0, e.total_reward,
                            e.final_max_abs_angle, e.final_max_abs_angle < 0.3 ? 1.0 : 0.0,
                            e.seconds, st.mpc_reward, st.optimal_cost});
    // No commas: the label is a CSV field.
    t.table.labels.push_back(std::to_string(c.torques) + "T " + std::to_string(c.simulations) +
                             "S w0=" + (st.theta_dot == 0.0 ? "0" : "1") +
                             (c.value ? "" : " no-V"));
  }
  out.tables.push_back(t);
  // The main run: the torques and simulations of the last (no-value) entry,
  // 5 and 100 unless a grid lacked them, with the fitted value.
  const Config& key = configs.back();
  std::size_t main = 0;
  for (std::size_t k = 0; k < configs.size(); ++k)
    if (configs[k].torques == key.torques && configs[k].simulations == key.simulations &&
        configs[k].value)
      main = k;
  const std::string main_name =
      std::to_string(key.torques) + " torques, " + std::to_string(key.simulations) + " simulations";
  auto traj = make_table("trajectory", "pUCT (" + main_name + ", fitted value) from (π, 0)",
                         {"step", "theta", "thetadot", "torque"});
  const PendulumSearchEpisode& e = runs[main * starts.size()];
  for (std::size_t k = 0; k < e.theta.size(); ++k)
    traj.table.rows.push_back({double(k + 1), e.theta[k], e.thetadot[k], e.torque[k]});
  out.tables.push_back(traj);
  report(s, 2, 2);

  const auto& r0 = t.table.rows[main * starts.size()];
  const auto& r1 = t.table.rows[main * starts.size() + 1];
  const auto& nv = t.table.rows[(configs.size() - 1) * starts.size()];
  const bool held = r0[7] > 0 && r1[7] > 0;
  FindingBuilder f;
  f << "With " << f.num("torques", key.torques) << " torques and "
    << f.num("simulations", key.simulations) << " simulations per move the search "
    << (held ? "swung up and held" : "did not swing up and hold on both starts")
    << " (largest |θ| over the last 50 steps from (π, 0) " << f.num("angle0", r0[6])
    << " rad): total reward " << f.num("reward0", r0[5]) << " over 200 steps from (π, 0), against "
    << f.num("mpc0", r0[9]) << " for iLQR MPC with T = 10 and the optimum's −"
    << f.num("opt0", r0[10]) << "; " << f.num("reward1", r1[5])
    << " over 500 steps from (π, 1), against " << f.num("mpc1", r1[9]) << " and −"
    << f.num("opt1", r1[10]) << ". Without the fitted value (leaf value 0) it got "
    << f.num("reward_novalue", nv[5])
    << ": the tree is a few steps deep, the swing-up takes "
       "dozens, and only the cost-to-go sees past the tree.";
  out.findings.push_back(
      f.done(held ? "confirms" : "refutes", "MCTS with fitted values swings up and holds"));
  FindingBuilder g;
  g << "The value was fitted to " << g.num("samples", fit.samples)
    << " cost-to-go samples of BoxIlqr solves (train RMSE " << g.num("rmse", fit.train_rmse)
    << ").";
  out.findings.push_back(g.done());
  // The fit's numbers live in a small table of their own.
  auto ft = make_table("fit", "The value fit", {"samples", "train_rmse"});
  ft.table.rows.push_back({double(fit.samples), fit.train_rmse});
  out.tables.push_back(ft);
  return out;
}

using Runner = ExperimentResult (*)(const ExperimentSettings&);

const std::vector<std::pair<std::string, Runner>>& registry() {
  static const std::vector<std::pair<std::string, Runner>> r{
      {"search-trace", search_trace},
      {"search-ucb-c", search_ucb_c},
      {"search-simulations", search_simulations},
      {"search-rollouts", search_rollouts},
      {"search-priors", search_priors},
      {"search-temperature", search_temperature},
      {"search-vs-exhaustive", search_vs_exhaustive},
      {"search-pendulum", search_pendulum}};
  return r;
}

}  // namespace

std::vector<std::string> search_experiment_names() {
  std::vector<std::string> names;
  for (const auto& [n, f] : registry()) names.push_back(n);
  return names;
}

std::vector<ExperimentParam> search_experiment_params(const std::string& name) {
  if (name == "search-trace")
    return {{"traced", "simulations traced one by one on the toy MDP", 1, 10000, true, false},
            {"simulations", "simulations per search of the aggregation sweep", 1, 1e6, true, true}};
  if (name == "search-ucb-c")
    return {
        {"c", "UCB1 exploration constants c of UCT (√2 ≈ 1.414 is the claim's)", 0, 1000, false,
         true},
        {"c1", "pUCT exploration constants c1 (1.25 is the default)", 1e-3, 1000, false, true},
        {"simulations", "simulations per move (CartPole and FrozenLake)", 1, 100000, true, false}};
  if (name == "search-simulations")
    return {
        {"simulations", "simulations per search of the root-value spread", 1, 100000, true, true},
        {"episode_simulations", "simulations per move of the closed-loop episodes", 1, 100000, true,
         true}};
  if (name == "search-rollouts")
    return {{"rollouts", "random rollouts from each state", 1, 1e6, true, false},
            {"simulations", "simulations per UCT search from the start", 1, 1e6, true, true}};
  if (name == "search-priors")
    return {{"simulations", "simulations per pUCT search", 1, 100000, true, true}};
  if (name == "search-temperature")
    return {{"temperature", "move-selection temperatures τ (0: the most visited move)", 0, 100,
             false, true},
            {"simulations", "simulations per move of the closed-loop episodes", 1, 100000, true,
             false}};
  if (name == "search-vs-exhaustive")
    return {
        {"depth", "CartPole depth-search depths d (2^(d+1) - 2 model calls)", 1, 14, true, true},
        {"lake_depth", "FrozenLake full-width depths d (4 + ... + 4^d model calls)", 1, 8, true,
         true}};
  if (name == "search-pendulum")
    return {{"fit_angles", "start angles of the value fit's grid", 4, 64, true, false},
            {"fit_speeds", "start speeds of the value fit's grid", 3, 33, true, false},
            {"fit_horizon", "steps of each iLQR solve behind the value fit", 10, 400, true, false},
            {"torques",
             "torque-set sizes; with simulations, a grid of runs in place of the "
             "profile's hand-picked set",
             2, 64, true, true},
            {"simulations", "simulations per move; with torques, the grid", 1, 100000, true, true}};
  throw make_error("search experiment '", name,
                   "' is unknown (valid: ", join(search_experiment_names()), ")");
}

ExperimentResult run_search_experiment(const std::string& name, const ExperimentSettings& s) {
  s.validate();
  for (const auto& [n, f] : registry())
    if (n == name) {
      validate_params(name, s.params, search_experiment_params(name));
      return f(s);
    }
  throw make_error("search experiment '", name,
                   "' is unknown (valid: ", join(search_experiment_names()), ")");
}

}  // namespace lookahead::search
