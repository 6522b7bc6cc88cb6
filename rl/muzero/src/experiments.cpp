#include <lookahead/rl/muzero/experiments.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <functional>
#include <limits>
#include <mutex>
#include <optional>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/parallel.hpp>
#include <lookahead/dynamics/registry.hpp>
#include <lookahead/rl/muzero/trainer.hpp>

namespace lookahead::muzero {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// ---- budgets -------------------------------------------------------------

struct Budget {
  int seeds = 1;
  std::int64_t env_steps = 0;
  std::int64_t eval_interval = 0;
  int eval_episodes = 0;
  int batch_size = 128;
  int simulations = 50;  // the default agent's; ablated values scale with it
};

Budget budget_for(const ExperimentSettings& s, bool ablation) {
  Budget b;
  switch (s.profile) {
    case ExperimentProfile::Tiny:
      b = {1, 200, 100, 2, 16, 8};
      break;
    case ExperimentProfile::Quick:
      b = ablation ? Budget{1, 1500, 500, 5, 64, 25} : Budget{2, 2000, 500, 5, 128, 50};
      break;
    case ExperimentProfile::Full:
      b = ablation ? Budget{3, 10000, 1000, 10, 128, 50} : Budget{5, 10000, 500, 20, 128, 50};
      break;
  }
  if (s.seeds > 0) b.seeds = s.seeds;
  return b;
}

TrainerOptions base_options(const Budget& b) {
  TrainerOptions o = default_trainer_options("cartpole");
  o.max_env_steps = b.env_steps;
  o.eval_interval_steps = b.eval_interval;
  o.eval_episodes = b.eval_episodes;
  o.batch_size = b.batch_size;
  o.agent.puct.simulations = b.simulations;
  return o;
}

// ---- one run -------------------------------------------------------------

struct Curve {
  std::vector<double> env_steps;  // at each evaluation
  std::vector<double> wall;
  std::vector<double> eval;
  double final_eval = kNaN;
  double auc = kNaN;  // mean evaluation return over the run's evaluations
  std::optional<std::int64_t> steps_to_solve;
  double wall_seconds = 0.0;
  std::int64_t training_steps = 0;
};

Curve run_one(const TrainerOptions& o) {
  EnvSpec spec;
  spec.name = "cartpole";
  const auto env = make_environment(spec);
  Trainer trainer(*env, o);
  const TrainerSummary s = trainer.run();
  Curve c;
  for (const LogRow& r : trainer.log()) {
    if (std::isnan(r.eval_mean_return)) continue;
    c.env_steps.push_back(static_cast<double>(r.env_steps));
    c.wall.push_back(r.wall_seconds);
    c.eval.push_back(r.eval_mean_return);
  }
  if (!c.eval.empty()) {
    c.final_eval = c.eval.back();
    double sum = 0.0;
    for (double v : c.eval) sum += v;
    c.auc = sum / static_cast<double>(c.eval.size());
  }
  c.steps_to_solve = s.env_steps_to_solve;
  c.wall_seconds = s.wall_seconds;
  c.training_steps = s.training_steps;
  return c;
}

// Runs every (setting, seed) pair; results by index, so independent of threads.
std::vector<Curve> run_all(const std::vector<TrainerOptions>& settings, int seeds,
                           const ExperimentSettings& s) {
  const int total = static_cast<int>(settings.size()) * seeds;
  std::vector<Curve> curves(static_cast<std::size_t>(total));
  std::atomic<int> done{0};
  std::mutex m;
  parallel_for(total, s.threads, [&](int i) {
    TrainerOptions o = settings[static_cast<std::size_t>(i / seeds)];
    o.seed = derive_seed(s.seed, 7, static_cast<std::uint64_t>(i % seeds));
    curves[static_cast<std::size_t>(i)] = run_one(o);
    const int d = ++done;
    if (s.progress) {
      const std::lock_guard<std::mutex> lock(m);
      s.progress(d, total);
    }
  });
  return curves;
}

// ---- statistics ----------------------------------------------------------

double quantile(std::vector<double> v, double q) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return std::isnan(x); }), v.end());
  if (v.empty()) return kNaN;
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const auto hi = static_cast<std::size_t>(std::ceil(pos));
  return v[lo] + (v[hi] - v[lo]) * (pos - static_cast<double>(lo));
}
double median(const std::vector<double>& v) {
  return quantile(v, 0.5);
}

// The k-th evaluation of every seed (NaN where a run had fewer).
std::vector<double> at_eval(const std::vector<Curve>& runs, std::size_t k,
                            const std::vector<double> Curve::*field) {
  std::vector<double> out;
  for (const Curve& c : runs) out.push_back(k < (c.*field).size() ? (c.*field)[k] : kNaN);
  return out;
}

std::vector<Curve> slice(const std::vector<Curve>& all, std::size_t setting, int seeds) {
  return {all.begin() + static_cast<std::ptrdiff_t>(setting) * seeds,
          all.begin() + static_cast<std::ptrdiff_t>(setting + 1) * seeds};
}

struct SettingStats {
  double final_median, final_q1, final_q3, auc_median, solved_fraction, steps_to_solve_median,
      wall_median;
};

SettingStats stats_of(const std::vector<Curve>& runs) {
  std::vector<double> finals, aucs, steps, walls;
  int solved = 0;
  for (const Curve& c : runs) {
    finals.push_back(c.final_eval);
    aucs.push_back(c.auc);
    walls.push_back(c.wall_seconds);
    if (c.steps_to_solve) {
      ++solved;
      steps.push_back(static_cast<double>(*c.steps_to_solve));
    }
  }
  return {median(finals),
          quantile(finals, 0.25),
          quantile(finals, 0.75),
          median(aucs),
          static_cast<double>(solved) / static_cast<double>(runs.size()),
          median(steps),
          median(walls)};
}

// ---- muzero-agents -------------------------------------------------------

ExperimentResult agents_experiment(const ExperimentSettings& s) {
  const Budget b = budget_for(s, false);
  const std::vector<ActingMode> modes = {ActingMode::Mcts, ActingMode::Naive, ActingMode::Policy};
  std::vector<TrainerOptions> settings;
  for (ActingMode mode : modes) {
    TrainerOptions o = base_options(b);
    o.agent.mode = mode;
    settings.push_back(o);
  }
  const std::vector<Curve> all = run_all(settings, b.seeds, s);

  ExperimentResult r;
  r.name = "muzero-agents";
  r.question =
      "Task 1: how do the homework's three agents (MCTS, naive depth search, policy-only "
      "acting) learn CartPole-v1, against environment steps and wall time?";
  std::size_t evals = 0;
  for (const Curve& c : all) evals = std::max(evals, c.eval.size());

  ExperimentTable steps_table{"",
                              "greedy evaluation return against environment steps: median, "
                              "quartiles over seeds",
                              {}};
  steps_table.table.header = {"eval", "env_steps"};
  ExperimentTable wall_table{"wall",
                             "greedy evaluation return against wall time (median seconds "
                             "at each evaluation; shared 2-core machine)",
                             {}};
  wall_table.table.header = {"eval"};
  for (ActingMode mode : modes) {
    const std::string n = acting_mode_name(mode);
    for (const char* col : {"_median", "_q1", "_q3"}) steps_table.table.header.push_back(n + col);
    wall_table.table.header.push_back(n + "_wall");
    wall_table.table.header.push_back(n + "_median");
  }
  for (std::size_t k = 0; k < evals; ++k) {
    std::vector<double> row{
        static_cast<double>(k + 1),
        static_cast<double>((k + 1) * static_cast<std::size_t>(b.eval_interval))};
    std::vector<double> wrow{static_cast<double>(k + 1)};
    for (std::size_t m = 0; m < modes.size(); ++m) {
      const auto runs = slice(all, m, b.seeds);
      const auto values = at_eval(runs, k, &Curve::eval);
      row.push_back(median(values));
      row.push_back(quantile(values, 0.25));
      row.push_back(quantile(values, 0.75));
      wrow.push_back(median(at_eval(runs, k, &Curve::wall)));
      wrow.push_back(median(values));
    }
    steps_table.table.rows.push_back(row);
    wall_table.table.rows.push_back(wrow);
  }
  ExperimentTable summary{"summary",
                          "per agent: final and mean evaluation return (median over "
                          "seeds), seeds solved (eval >= 475), wall time",
                          {}};
  summary.table.header = {"final_median",  "final_q1",           "final_q3",
                          "auc_median",    "solved_fraction",    "steps_to_solve_median",
                          "wall_median_s", "wall_per_1k_steps_s"};
  std::vector<SettingStats> st;
  for (std::size_t m = 0; m < modes.size(); ++m) {
    st.push_back(stats_of(slice(all, m, b.seeds)));
    const SettingStats& x = st.back();
    summary.table.labels.push_back(acting_mode_name(modes[m]));
    summary.table.rows.push_back({x.final_median, x.final_q1, x.final_q3, x.auc_median,
                                  x.solved_fraction, x.steps_to_solve_median, x.wall_median,
                                  1000.0 * x.wall_median / static_cast<double>(b.env_steps)});
  }
  r.tables = {steps_table, wall_table, summary};

  {
    FindingBuilder f;
    f << "After " << f.num("env_steps", static_cast<double>(b.env_steps))
      << " environment steps the median greedy return is "
      << f.num("mcts_final", st[0].final_median) << " for MCTS, "
      << f.num("naive_final", st[1].final_median) << " for naive depth search and "
      << f.num("policy_final", st[2].final_median) << " for policy-only acting ("
      << f.num("seeds", b.seeds) << " seeds). ";
    f << "Policy-only acting trains its policy on its own prior, so only search supplies an "
         "improved policy target; the full-width naive search of depth 3 improves on the prior "
         "without a tree.";
    r.findings.push_back(f.done());
  }
  {
    FindingBuilder f;
    f << "Wall time per 1,000 environment steps (self-play, training and evaluation) is "
      << f.num("mcts_wall", 1000.0 * st[0].wall_median / static_cast<double>(b.env_steps))
      << " s for MCTS, "
      << f.num("naive_wall", 1000.0 * st[1].wall_median / static_cast<double>(b.env_steps))
      << " s for naive search and "
      << f.num("policy_wall", 1000.0 * st[2].wall_median / static_cast<double>(b.env_steps))
      << " s for policy-only acting; MCTS solved " << f.num("mcts_solved", st[0].solved_fraction)
      << " of its seeds.";
    r.findings.push_back(f.done());
  }
  return r;
}

// ---- muzero-ablation -----------------------------------------------------

struct Variant {
  std::string group;  // "simulations", "unroll_steps", ...
  std::string label;  // "sims=10"
  double value = 0.0;
  std::function<void(TrainerOptions&)> apply;
};

ExperimentResult ablation_experiment(const ExperimentSettings& s) {
  const Budget b = budget_for(s, true);
  const bool tiny = s.profile == ExperimentProfile::Tiny;
  std::vector<Variant> variants;
  variants.push_back({"default", "default", 0.0, [](TrainerOptions&) {}});
  const std::vector<int> sims =
      tiny ? std::vector<int>{2, 16} : std::vector<int>{5, b.simulations * 2};
  for (int n : sims)
    variants.push_back({"simulations", "sims=" + std::to_string(n), double(n),
                        [n](TrainerOptions& o) { o.agent.puct.simulations = n; }});
  for (int k : {1, 10})
    variants.push_back({"unroll_steps", "K=" + std::to_string(k), double(k),
                        [k](TrainerOptions& o) { o.replay.unroll_steps = k; }});
  for (int n : {1, 10})
    variants.push_back({"td_steps", "n=" + std::to_string(n), double(n),
                        [n](TrainerOptions& o) { o.replay.td_steps = n; }});
  for (const auto& [t, name] : {std::pair<double, const char*>{0.25, "0.25"}, {0.0, "0"}})
    variants.push_back({"temperature", std::string("tau=") + name, t, [t = t](TrainerOptions& o) {
                          o.temperature = TemperatureSchedule::constant(t);
                        }});
  variants.push_back({"temperature", "tau=1>0.25", -1.0, [b](TrainerOptions& o) {
                        o.temperature.by = TemperatureSchedule::By::TrainingStep;
                        o.temperature.initial = 1.0;
                        // Halfway and three quarters through the run, in training steps.
                        const auto total = static_cast<std::int64_t>(
                            o.training_ratio * static_cast<double>(b.env_steps));
                        o.temperature.steps = {{total / 2, 0.5}, {total * 3 / 4, 0.25}};
                      }});
  for (const auto& [c1, name] : {std::pair<double, const char*>{0.25, "0.25"}, {5.0, "5"}})
    variants.push_back({"c1", std::string("c1=") + name, c1,
                        [c1 = c1](TrainerOptions& o) { o.agent.puct.c1 = c1; }});

  std::vector<TrainerOptions> settings;
  for (const Variant& v : variants) {
    TrainerOptions o = base_options(b);
    v.apply(o);
    settings.push_back(o);
  }
  const std::vector<Curve> all = run_all(settings, b.seeds, s);
  std::vector<SettingStats> st;
  for (std::size_t i = 0; i < variants.size(); ++i) st.push_back(stats_of(slice(all, i, b.seeds)));

  ExperimentResult r;
  r.name = "muzero-ablation";
  r.question =
      "Task 1: what do the number of simulations, the unroll length K, the n of the value "
      "targets, the temperature schedule and c1 do to MuZero's learning on CartPole-v1?";
  ExperimentTable main{"",
                       "one knob changed from the default at a time: final and mean "
                       "(area-under-curve) greedy return, median over seeds",
                       {}};
  main.table.header = {"setting",      "value",      "final_median",    "final_q1",
                       "final_q3",     "auc_median", "solved_fraction", "steps_to_solve_median",
                       "wall_median_s"};
  const std::vector<std::string> groups = {"default",  "simulations", "unroll_steps",
                                           "td_steps", "temperature", "c1"};
  for (std::size_t i = 0; i < variants.size(); ++i) {
    const auto g = std::find(groups.begin(), groups.end(), variants[i].group) - groups.begin();
    const SettingStats& x = st[i];
    main.table.labels.push_back(variants[i].label);
    main.table.rows.push_back({static_cast<double>(g), variants[i].value, x.final_median,
                               x.final_q1, x.final_q3, x.auc_median, x.solved_fraction,
                               x.steps_to_solve_median, x.wall_median});
  }
  r.tables = {main};

  const auto index = [&](const std::string& label) {
    for (std::size_t i = 0; i < variants.size(); ++i)
      if (variants[i].label == label) return i;
    throw make_error("muzero-ablation: no variant ", label);
  };
  const SettingStats& def = st[0];
  const int default_sims = b.simulations;
  {
    const SettingStats& lo = st[index("sims=" + std::to_string(sims[0]))];
    const SettingStats& hi = st[index("sims=" + std::to_string(sims[1]))];
    FindingBuilder f;
    f << "Mean evaluation return over the run (area under the curve) is "
      << f.num("auc_sims_low", lo.auc_median) << " with " << f.num("sims_low", sims[0])
      << " simulations, " << f.num("auc_sims_default", def.auc_median) << " with "
      << f.num("sims_default", default_sims) << " and " << f.num("auc_sims_high", hi.auc_median)
      << " with " << f.num("sims_high", sims[1]) << ".";
    const bool up = hi.auc_median >= def.auc_median && def.auc_median >= lo.auc_median;
    const bool down = hi.auc_median < lo.auc_median;
    r.findings.push_back(f.done(up ? "confirms" : (down ? "refutes" : "partly"),
                                "more simulations give more reliable estimates and better play "
                                "(Q3)"));
  }
  {
    const SettingStats& k1 = st[index("K=1")];
    const SettingStats& k10 = st[index("K=10")];
    const SettingStats& n1 = st[index("n=1")];
    const SettingStats& n10 = st[index("n=10")];
    FindingBuilder f;
    f << "Unrolling K = 1 gives an area under the curve of " << f.num("auc_k1", k1.auc_median)
      << ", K = 5 (default) " << f.num("auc_k5", def.auc_median) << " and K = 10 "
      << f.num("auc_k10", k10.auc_median) << "; value targets with n = 1 give "
      << f.num("auc_n1", n1.auc_median) << ", n = 10 " << f.num("auc_n10", n10.auc_median)
      << " and n = 50 (default) " << f.num("auc_n50", def.auc_median) << ".";
    r.findings.push_back(f.done());
  }
  {
    const SettingStats& t025 = st[index("tau=0.25")];
    const SettingStats& t0 = st[index("tau=0")];
    const SettingStats& sched = st[index("tau=1>0.25")];
    FindingBuilder f;
    f << "Self-play at temperature 1 throughout (default) gives an area under the curve of "
      << f.num("auc_t1", def.auc_median) << ", 0.25 throughout "
      << f.num("auc_t025", t025.auc_median) << ", greedy moves " << f.num("auc_t0", t0.auc_median)
      << ", and lowering 1 to 0.25 over "
      << "training " << f.num("auc_sched", sched.auc_median) << ".";
    const double best_const = std::max({def.auc_median, t025.auc_median, t0.auc_median});
    const double worst_const = std::min({def.auc_median, t025.auc_median, t0.auc_median});
    const char* verdict = sched.auc_median >= best_const
                              ? "confirms"
                              : (sched.auc_median > worst_const ? "partly" : "refutes");
    r.findings.push_back(f.done(verdict,
                                "temperature should start high to explore and be lowered over "
                                "training (Q8)"));
  }
  {
    const SettingStats& lo = st[index("c1=0.25")];
    const SettingStats& hi = st[index("c1=5")];
    FindingBuilder f;
    f << "With c1 = 0.25 the area under the curve is " << f.num("auc_c1_low", lo.auc_median)
      << ", with 1.25 (default) " << f.num("auc_c1_default", def.auc_median) << " and with 5 "
      << f.num("auc_c1_high", hi.auc_median) << ".";
    const double best = std::max({lo.auc_median, def.auc_median, hi.auc_median});
    const double worst = std::min({lo.auc_median, def.auc_median, hi.auc_median});
    const bool matters = best > 0.0 && (best - worst) > 0.2 * best;
    r.findings.push_back(f.done(matters ? "confirms" : "refutes",
                                "the exploration constant c_puct changes the result and must be "
                                "tuned (Q7)"));
  }
  return r;
}

}  // namespace

std::vector<std::string> muzero_experiment_names() {
  return {"muzero-agents", "muzero-ablation"};
}

ExperimentResult run_muzero_experiment(const std::string& name, const ExperimentSettings& s) {
  s.validate();
  if (name == "muzero-agents") return agents_experiment(s);
  if (name == "muzero-ablation") return ablation_experiment(s);
  throw make_error("unknown MuZero experiment '", name,
                   "' (valid: ", join(muzero_experiment_names()), ")");
}

}  // namespace lookahead::muzero
