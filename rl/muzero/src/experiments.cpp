#include <lookahead/rl/muzero/experiments.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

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

// A value as labels and findings print it ("0.25", "50").
std::string label_of(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

// The profile's budget with the config's overrides; Error naming
// "<experiment>.eval_interval" when no evaluation would fall in the run.
Budget budget_for(const ExperimentSettings& s, bool ablation) {
  Budget b;
  switch (s.profile) {
    case ExperimentProfile::Tiny:
      b = {1, 200, 100, 2, 16, 8};
      break;
    case ExperimentProfile::Quick:
      b = ablation ? Budget{2, 1500, 500, 5, 64, 25} : Budget{2, 2000, 500, 5, 128, 50};
      break;
    case ExperimentProfile::Full:
      b = ablation ? Budget{3, 10000, 1000, 10, 128, 50} : Budget{5, 10000, 500, 20, 128, 50};
      break;
  }
  if (s.seeds > 0) b.seeds = s.seeds;
  b.env_steps = static_cast<std::int64_t>(s.number("env_steps", static_cast<double>(b.env_steps)));
  b.eval_interval =
      static_cast<std::int64_t>(s.number("eval_interval", static_cast<double>(b.eval_interval)));
  b.eval_episodes = static_cast<int>(s.number("eval_episodes", b.eval_episodes));
  b.simulations = static_cast<int>(s.number("simulations", b.simulations));
  if (b.eval_interval > b.env_steps)
    throw make_error(
        ablation ? "muzero-ablation" : "muzero-agents", ".eval_interval = ", b.eval_interval,
        " is more than env_steps = ", b.env_steps, ": the run would never be evaluated");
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

// One knob's points as a finding quotes them: the default and each ablated
// value, in the order given.
struct Point {
  double value;
  const SettingStats* stats;
  bool is_default;
};

// "a, b and c" of each point's text.
template <class Text>
void each_point(FindingBuilder& f, const std::vector<Point>& points, Text text) {
  for (std::size_t j = 0; j < points.size(); ++j) {
    f << (j == 0 ? "" : j + 1 == points.size() ? " and " : ", ");
    text(j, points[j]);
  }
}

// A point's short name in the finding's numbers: "default", "low" (the
// smallest other value), "high" (the largest) or the value.
std::string role(const std::vector<Point>& sorted, std::size_t j) {
  if (sorted[j].is_default) return "default";
  std::size_t first = sorted.size(), last = sorted.size();
  for (std::size_t i = 0; i < sorted.size(); ++i)
    if (!sorted[i].is_default) {
      if (first == sorted.size()) first = i;
      last = i;
    }
  if (j == first) return "low";
  if (j == last) return "high";
  return label_of(sorted[j].value);
}

ExperimentResult ablation_experiment(const ExperimentSettings& s) {
  const Budget b = budget_for(s, true);
  const bool tiny = s.profile == ExperimentProfile::Tiny;
  const TrainerOptions defaults = base_options(b);
  const double default_k = defaults.replay.unroll_steps, default_n = defaults.replay.td_steps,
               default_c1 = defaults.agent.puct.c1, default_tau = defaults.temperature.initial;
  // Each knob's ablated values; the default's own value is the default row.
  const auto ablated = [](std::vector<double> v, double def) {
    v.erase(std::remove(v.begin(), v.end(), def), v.end());
    return v;
  };
  const std::vector<double> sims = ablated(
      s.sweep("muzero-ablation", "ablation_simulations",
              tiny ? std::vector<double>{2, 16} : std::vector<double>{5, b.simulations * 2.0}),
      b.simulations);
  const std::vector<double> ks =
      ablated(s.sweep("muzero-ablation", "unroll_steps", {1, 10}), default_k);
  const std::vector<double> ns =
      ablated(s.sweep("muzero-ablation", "td_steps", {1, 10}), default_n);
  std::vector<double> taus =
      ablated(s.sweep("muzero-ablation", "temperature", {0, 0.25}), default_tau);
  std::reverse(taus.begin(), taus.end());  // from the default's 1 down to greedy
  const std::vector<double> c1s = ablated(s.sweep("muzero-ablation", "c1", {0.25, 5}), default_c1);

  std::vector<Variant> variants;
  variants.push_back({"default", "default", 0.0, [](TrainerOptions&) {}});
  for (const double v : sims) {
    const int n = static_cast<int>(v);
    variants.push_back({"simulations", "sims=" + std::to_string(n), double(n),
                        [n](TrainerOptions& o) { o.agent.puct.simulations = n; }});
  }
  for (const double v : ks) {
    const int k = static_cast<int>(v);
    variants.push_back({"unroll_steps", "K=" + std::to_string(k), double(k),
                        [k](TrainerOptions& o) { o.replay.unroll_steps = k; }});
  }
  for (const double v : ns) {
    const int n = static_cast<int>(v);
    variants.push_back({"td_steps", "n=" + std::to_string(n), double(n),
                        [n](TrainerOptions& o) { o.replay.td_steps = n; }});
  }
  for (const double t : taus)
    variants.push_back({"temperature", "tau=" + label_of(t), t, [t](TrainerOptions& o) {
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
  for (const double c1 : c1s)
    variants.push_back(
        {"c1", "c1=" + label_of(c1), c1, [c1](TrainerOptions& o) { o.agent.puct.c1 = c1; }});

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

  const SettingStats& def = st[0];
  // The default and a knob's variants (the schedule aside), sorted by value.
  const auto points = [&](const std::string& group, double default_value) {
    std::vector<Point> p{{default_value, &def, true}};
    for (std::size_t i = 0; i < variants.size(); ++i)
      if (variants[i].group == group && variants[i].value >= 0.0)
        p.push_back({variants[i].value, &st[i], false});
    std::sort(p.begin(), p.end(), [](const Point& a, const Point& c) { return a.value < c.value; });
    return p;
  };
  {
    const std::vector<Point> p = points("simulations", b.simulations);
    FindingBuilder f;
    f << "Mean evaluation return over the run (area under the curve) is ";
    each_point(f, p, [&](std::size_t j, const Point& x) {
      const std::string name = role(p, j);
      f << f.num("auc_sims_" + name, x.stats->auc_median) << " with "
        << f.num("sims_" + name, x.value) << (j == 0 ? " simulations" : "");
    });
    f << ".";
    if (p.size() < 2) {
      r.findings.push_back(f.done());
    } else {
      bool up = true;
      for (std::size_t j = 1; j < p.size(); ++j)
        up = up && p[j].stats->auc_median >= p[j - 1].stats->auc_median;
      const bool down = p.back().stats->auc_median < p.front().stats->auc_median;
      r.findings.push_back(f.done(up ? "confirms" : (down ? "refutes" : "partly"),
                                  "more simulations give more reliable estimates and better play "
                                  "(Q3)"));
    }
  }
  {
    const std::vector<Point> k = points("unroll_steps", default_k);
    const std::vector<Point> n = points("td_steps", default_n);
    FindingBuilder f;
    f << "Unrolling ";
    each_point(f, k, [&](std::size_t j, const Point& x) {
      f << "K = " << label_of(x.value) << (x.is_default ? " (default)" : "")
        << (j == 0 ? " gives an area under the curve of " : " ")
        << f.num("auc_k" + label_of(x.value), x.stats->auc_median);
    });
    f << "; value targets with ";
    each_point(f, n, [&](std::size_t j, const Point& x) {
      f << "n = " << label_of(x.value) << (x.is_default ? " (default)" : "")
        << (j == 0 ? " give " : " ") << f.num("auc_n" + label_of(x.value), x.stats->auc_median);
    });
    f << ".";
    r.findings.push_back(f.done());
  }
  {
    // Constant temperatures from the default down, then the schedule.
    std::vector<Point> t{{default_tau, &def, true}};
    const SettingStats* sched = nullptr;
    for (std::size_t i = 0; i < variants.size(); ++i)
      if (variants[i].group == "temperature") {
        if (variants[i].value < 0.0)
          sched = &st[i];
        else
          t.push_back({variants[i].value, &st[i], false});
      }
    // "0.25" -> "025": the name of a number has no dot.
    const auto tag = [](double v) {
      std::string x = label_of(v);
      x.erase(std::remove(x.begin(), x.end(), '.'), x.end());
      return x;
    };
    FindingBuilder f;
    f << "Self-play at temperature " << label_of(default_tau)
      << " throughout (default) gives an area under the curve of "
      << f.num("auc_t" + tag(default_tau), def.auc_median);
    double best_const = def.auc_median, worst_const = def.auc_median;
    for (std::size_t j = 1; j < t.size(); ++j) {
      f << ", " << (t[j].value == 0.0 ? "greedy moves" : label_of(t[j].value) + " throughout")
        << " " << f.num("auc_t" + tag(t[j].value), t[j].stats->auc_median);
      best_const = std::max(best_const, t[j].stats->auc_median);
      worst_const = std::min(worst_const, t[j].stats->auc_median);
    }
    f << ", and lowering 1 to 0.25 over "
      << "training " << f.num("auc_sched", sched->auc_median) << ".";
    const char* verdict = sched->auc_median >= best_const
                              ? "confirms"
                              : (sched->auc_median > worst_const ? "partly" : "refutes");
    r.findings.push_back(f.done(verdict,
                                "temperature should start high to explore and be lowered over "
                                "training (Q8)"));
  }
  {
    const std::vector<Point> p = points("c1", default_c1);
    FindingBuilder f;
    double best = p[0].stats->auc_median, worst = best;
    each_point(f, p, [&](std::size_t j, const Point& x) {
      f << (j == 0 ? "With c1 = " : "with ") << label_of(x.value)
        << (x.is_default ? " (default)" : "") << (j == 0 ? " the area under the curve is " : " ")
        << f.num("auc_c1_" + role(p, j), x.stats->auc_median);
      best = std::max(best, x.stats->auc_median);
      worst = std::min(worst, x.stats->auc_median);
    });
    f << ".";
    const bool matters = best > 0.0 && (best - worst) > 0.2 * best;
    if (p.size() < 2)
      r.findings.push_back(f.done());
    else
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

std::vector<ExperimentParam> muzero_experiment_params(const std::string& name) {
  if (name != "muzero-agents" && name != "muzero-ablation")
    throw make_error("unknown MuZero experiment '", name,
                     "' (valid: ", join(muzero_experiment_names()), ")");
  std::vector<ExperimentParam> p{
      {"env_steps", "environment steps of each training run", 1, 1e7, true, false},
      {"eval_interval", "environment steps between greedy evaluations (at most env_steps)", 1, 1e7,
       true, false},
      {"eval_episodes", "episodes per greedy evaluation", 1, 1000, true, false},
      {"simulations", "pUCT simulations per move of the default agent", 1, 10000, true, false}};
  if (name == "muzero-ablation") {
    p.push_back(
        {"ablation_simulations", "simulations per move, one run each", 1, 10000, true, true});
    p.push_back({"unroll_steps", "unroll lengths K, one run each (default 5)", 1, 50, true, true});
    p.push_back({"td_steps", "n of the n-step value targets, one run each (default 50)", 1, 1000,
                 true, true});
    p.push_back({"temperature", "constant self-play temperatures, one run each (default 1)", 0, 10,
                 false, true});
    p.push_back({"c1", "pUCT c1 values, one run each (default 1.25)", 1e-3, 1000, false, true});
  }
  return p;
}

ExperimentResult run_muzero_experiment(const std::string& name, const ExperimentSettings& s) {
  s.validate();
  if (name == "muzero-agents" || name == "muzero-ablation")
    validate_params(name, s.params, muzero_experiment_params(name));
  if (name == "muzero-agents") return agents_experiment(s);
  if (name == "muzero-ablation") return ablation_experiment(s);
  throw make_error("unknown MuZero experiment '", name,
                   "' (valid: ", join(muzero_experiment_names()), ")");
}

}  // namespace lookahead::muzero
