// muzero-ablation: the default CartPole-v1 configuration with one knob
// changed at a time — simulations, unroll K, n-step, temperature schedule,
// c1 — with the final and area-under-curve return per setting.
#include <algorithm>
#include <functional>

#include "common.hpp"

namespace lookahead::lab {

namespace {

using namespace muzero_common;
using muzero::TrainerOptions;

// Measured on the project's machine at the default 2 threads.
constexpr ExpectedSeconds kExpected{2, 205, 3930};
constexpr int kDefaultThreads = 2;

struct Variant {
  std::string group;   // "simulations", "unroll_steps", ...
  std::string label;   // "sims=10"
  double value = 0.0;  // -1 for the temperature schedule
  std::function<void(TrainerOptions&)> apply;
};

// The defaults the knobs are changed from.
struct Defaults {
  double simulations, k, n, c1, tau;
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

// The default row, then each knob's ablated values (a value equal to the
// default's is the default row), then the temperature schedule.
std::vector<Variant> variants_for(const ExperimentSettings& s, const Budget& b, const Defaults& d) {
  const bool tiny = s.profile == ExperimentProfile::Tiny;
  const auto ablated = [](std::vector<double> v, double def) {
    v.erase(std::remove(v.begin(), v.end(), def), v.end());
    return v;
  };
  const std::vector<double> sims = ablated(
      s.sweep("muzero-ablation", "ablation_simulations",
              tiny ? std::vector<double>{2, 16} : std::vector<double>{5, b.simulations * 2.0}),
      d.simulations);
  const std::vector<double> ks = ablated(s.sweep("muzero-ablation", "unroll_steps", {1, 10}), d.k);
  const std::vector<double> ns = ablated(s.sweep("muzero-ablation", "td_steps", {1, 10}), d.n);
  std::vector<double> taus = ablated(s.sweep("muzero-ablation", "temperature", {0, 0.25}), d.tau);
  std::reverse(taus.begin(), taus.end());  // from the default's 1 down to greedy
  const std::vector<double> c1s = ablated(s.sweep("muzero-ablation", "c1", {0.25, 5}), d.c1);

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
                          o.temperature = muzero::TemperatureSchedule::constant(t);
                        }});
  variants.push_back({"temperature", "tau=1>0.25", -1.0, [b](TrainerOptions& o) {
                        o.temperature.by = muzero::TemperatureSchedule::By::TrainingStep;
                        o.temperature.initial = 1.0;
                        // Halfway and three quarters through the run, in training steps.
                        const auto total = static_cast<std::int64_t>(
                            o.training_ratio * static_cast<double>(b.env_steps));
                        o.temperature.steps = {{total / 2, 0.5}, {total * 3 / 4, 0.25}};
                      }});
  for (const double c1 : c1s)
    variants.push_back(
        {"c1", "c1=" + label_of(c1), c1, [c1](TrainerOptions& o) { o.agent.puct.c1 = c1; }});
  return variants;
}

std::vector<Finding> findings(const std::vector<Variant>& variants,
                              const std::vector<SettingStats>& st, const Defaults& d,
                              const std::vector<Curve>& all, int seeds) {
  std::vector<Finding> out;
  // Evidence of setting a's area under the curve against setting b's, over
  // the seeds (means of the per-seed areas).
  const auto aucs = [&](const SettingStats* x) {
    std::vector<double> v;
    for (const Curve& c : slice(all, static_cast<std::size_t>(x - st.data()), seeds))
      v.push_back(c.auc);
    return v;
  };
  const auto auc_gap = [&](std::string name, std::string what, const SettingStats* a,
                           const SettingStats* b) {
    return mean_difference(std::move(name), std::move(what), aucs(a), aucs(b));
  };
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
    const std::vector<Point> p = points("simulations", d.simulations);
    FindingBuilder f;
    f << "Mean evaluation return over the run (area under the curve) is ";
    each_point(f, p, [&](std::size_t j, const Point& x) {
      const std::string name = role(p, j);
      f << f.num("auc_sims_" + name, x.stats->auc_median) << " with "
        << f.num("sims_" + name, x.value) << (j == 0 ? " simulations" : "");
    });
    f << ".";
    if (p.size() < 2) {
      out.push_back(f.done());
    } else {
      f.add(auc_gap("auc_sims_gain", "mean area at the most simulations minus at the fewest",
                    p.back().stats, p.front().stats));
      out.push_back(f.judged("muzero-simulations"));
    }
  }
  {
    const std::vector<Point> k = points("unroll_steps", d.k);
    const std::vector<Point> n = points("td_steps", d.n);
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
    out.push_back(f.done());
  }
  {
    // Constant temperatures from the default down, then the schedule.
    std::vector<Point> t{{d.tau, &def, true}};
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
    f << "Self-play at temperature " << label_of(d.tau)
      << " throughout (default) gives an area under the curve of "
      << f.num("auc_t" + tag(d.tau), def.auc_median);
    const SettingStats* best_const = &def;
    for (std::size_t j = 1; j < t.size(); ++j) {
      f << ", " << (t[j].value == 0.0 ? "greedy moves" : label_of(t[j].value) + " throughout")
        << " " << f.num("auc_t" + tag(t[j].value), t[j].stats->auc_median);
      if (t[j].stats->auc_median > best_const->auc_median) best_const = t[j].stats;
    }
    f << ", and lowering 1 to 0.25 over "
      << "training " << f.num("auc_sched", sched->auc_median) << ".";
    f.add(auc_gap("auc_sched_gain", "mean area of the schedule minus the best constant's", sched,
                  best_const));
    out.push_back(f.judged("muzero-temperature"));
  }
  {
    const std::vector<Point> p = points("c1", d.c1);
    FindingBuilder f;
    const SettingStats *best = p[0].stats, *worst = best;
    each_point(f, p, [&](std::size_t j, const Point& x) {
      f << (j == 0 ? "With c1 = " : "with ") << label_of(x.value)
        << (x.is_default ? " (default)" : "") << (j == 0 ? " the area under the curve is " : " ")
        << f.num("auc_c1_" + role(p, j), x.stats->auc_median);
      if (x.stats->auc_median > best->auc_median) best = x.stats;
      if (x.stats->auc_median < worst->auc_median) worst = x.stats;
    });
    f << ".";
    if (p.size() < 2) {
      out.push_back(f.done());
    } else {
      f.add(auc_gap("auc_c1_range", "mean area at the best c1 minus at the worst", best, worst));
      out.push_back(f.judged("muzero-c-puct"));
    }
  }
  return out;
}

Defaults defaults_of(const Budget& b) {
  const TrainerOptions defaults = base_options(b);
  return {double(b.simulations), double(defaults.replay.unroll_steps),
          double(defaults.replay.td_steps), defaults.agent.puct.c1, defaults.temperature.initial};
}

std::vector<TrainerOptions> trainers(const std::vector<Variant>& variants, const Budget& b) {
  std::vector<TrainerOptions> settings;
  for (const Variant& v : variants) {
    TrainerOptions o = base_options(b);
    v.apply(o);
    settings.push_back(o);
  }
  return settings;
}

// A variant's label as a cell id: "tau=1>0.25" becomes "tau=1-0.25".
std::string cell_name(std::string label) {
  std::replace(label.begin(), label.end(), '>', '-');
  return label;
}

std::vector<Cell> cells(const ExperimentSettings& s) {
  const Budget b = budget_for(s, true, "muzero-ablation");
  std::vector<std::string> names;
  for (const Variant& v : variants_for(s, b, defaults_of(b))) names.push_back(cell_name(v.label));
  return training_cells(names, b.seeds, kExpected.at(s.profile) * kDefaultThreads);
}

ExperimentResult run_cell(const ExperimentSettings& s, const Cell& cell) {
  const Budget b = budget_for(s, true, "muzero-ablation");
  return run_training_cell(trainers(variants_for(s, b, defaults_of(b)), b), b.seeds, s, cell);
}

ExperimentResult combine(const ExperimentSettings& s, const std::vector<ExperimentResult>& parts) {
  const Budget b = budget_for(s, true, "muzero-ablation");
  const Defaults d = defaults_of(b);
  const std::vector<Variant> variants = variants_for(s, b, d);
  const std::vector<Curve> all = curves_of(parts);
  std::vector<SettingStats> st;
  for (std::size_t i = 0; i < variants.size(); ++i) st.push_back(stats_of(slice(all, i, b.seeds)));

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
  ExperimentResult r;
  r.tables = {main};
  r.findings = findings(variants, st, d, all, b.seeds);
  return r;
}

// The final return's median with its quartiles over the seeds as bars.
Panel final_with_quartiles() {
  Panel p = labelled_panel("final_median", "final return (median, quartiles as bars)");
  p.series.front().style = Series::Style::ErrorBars;
  p.series.front().y_low = "final_q1";
  p.series.front().y_high = "final_q3";
  return p;
}

ExperimentSpec make_spec() {
  ExperimentSpec s;
  s.name = "muzero-ablation";
  s.family = "muzero";
  s.title =
      "Task 1: what do the number of simulations, the unroll length K, the n of the value "
      "targets, the temperature schedule and c1 do to MuZero's learning on CartPole-v1?";
  // The untested findings (K and n) answer the agent question; the others
  // test the claims of the simulations, exploration-constant and temperature
  // questions.
  s.questions = {"1.x", "1.3", "1.7", "1.8"};
  s.params = budget_params();
  s.params.push_back(
      {"ablation_simulations", "simulations per move, one run each", 1, 10000, true, true});
  s.params.push_back(
      {"unroll_steps", "unroll lengths K, one run each (default 5)", 1, 50, true, true});
  s.params.push_back({"td_steps", "n of the n-step value targets, one run each (default 50)", 1,
                      1000, true, true});
  s.params.push_back({"temperature", "constant self-play temperatures, one run each (default 1)", 0,
                      10, false, true});
  s.params.push_back(
      {"c1", "pUCT c1 values, one run each (default 1.25)", 1e-3, 1000, false, true});
  s.figures = {{"",
                "MuZero ablation on CartPole-v1 (one knob changed at a time)",
                {final_with_quartiles(),
                 labelled_panel("auc_median", "mean return over the run (median)")}}};
  // Independent training runs over (setting, seed): two leave no core idle.
  s.default_threads = kDefaultThreads;
  s.expected_seconds = kExpected;
  s.cells = cells;
  s.run_cell = run_cell;
  s.combine = combine;
  return s;
}

const Registration registered{make_spec()};

}  // namespace

}  // namespace lookahead::lab
