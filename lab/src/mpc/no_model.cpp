// mpc-no-model: solvers that need no derivatives (and a mismatched model)
// against iLQR with the true model, each with its gap to the optimum.
#include "common.hpp"

namespace lookahead::lab {

namespace {

using namespace mpc_common;

struct Entry {
  std::string solver;
  PendulumModel model;
  bool derivatives;
  int iterations;  // 0: the solver's own
};

// The profile's planners; iLQR with the true model first (the findings'
// reference row).
std::vector<Entry> entries_for(const ExperimentSettings& s) {
  const PendulumModel gym = PendulumModel::GymStep;
  const std::vector<Entry> all = {{"ilqr", gym, true, 10},
                                  {"ilqr", PendulumModel::Cvode, true, 10},
                                  {"cem", gym, false, 0},
                                  {"mppi", gym, false, 0},
                                  {"random", gym, false, 0},
                                  {"nlopt:LN_BOBYQA", gym, false, 400},
                                  {"nlopt:LD_LBFGS", gym, true, 50},
                                  {"ceres", gym, true, 20}};
  return by_profile(s, std::vector<Entry>{all[0], all[3]},
                    std::vector<Entry>(all.begin(), all.begin() + 6), all);
}

ExperimentResult run(const ExperimentSettings& s) {
  CsvTable t;
  t.header = with_metrics({"needs_derivatives", "horizon", "gap_to_optimum"});
  const double best = reference_swingup_cost(base_config().init, base_config().steps);
  std::vector<Entry> entries = entries_for(s);
  const int horizon = static_cast<int>(s.number("horizon", 20));
  const int bobyqa = static_cast<int>(s.number("bobyqa_evaluations", 400));
  const int samples = static_cast<int>(s.number("samples", 0));  // 0: each planner's own
  for (Entry& e : entries)
    if (e.solver == "nlopt:LN_BOBYQA") e.iterations = bobyqa;
  for (std::size_t i = 0; i < entries.size(); ++i) {
    PendulumMpcConfig c = base_config();
    c.horizon = horizon;
    c.solver.name = entries[i].solver;
    c.model = entries[i].model;
    if (entries[i].iterations > 0) c.solver.iterations = entries[i].iterations;
    if (s.profile != ExperimentProfile::Full && c.solver.name == "cem") c.solver.samples = 200;
    if (samples > 0 &&
        (c.solver.name == "cem" || c.solver.name == "mppi" || c.solver.name == "random"))
      c.solver.samples = samples;
    const EpisodeMetrics m = run_pendulum_mpc(c).metrics;
    t.labels.push_back(entries[i].model == PendulumModel::Cvode ? entries[i].solver + "+cvode-model"
                                                                : entries[i].solver);
    t.rows.push_back(with_metrics(
        {entries[i].derivatives ? 1.0 : 0.0, double(c.horizon), (-m.total_reward - best) / best},
        m));
    s.report_progress(static_cast<int>(i + 1), static_cast<int>(entries.size()));
  }
  ExperimentResult e = single_table(
      "Closed-loop episode (T = " + std::to_string(horizon) +
          ") per solver; needs_derivatives = 1 when the solver uses the model's Jacobians",
      t);
  const std::size_t D = t.column("needs_derivatives"), G = t.column("gap_to_optimum"),
                    H = t.column("held_upright"), U = t.column("step_us_median");
  // The best solver that never touches a derivative, against iLQR (row 0).
  std::size_t bf = t.rows.size();
  for (std::size_t i = 0; i < t.rows.size(); ++i)
    if (t.rows[i][D] == 0 && (bf == t.rows.size() || t.rows[i][G] < t.rows[bf][G])) bf = i;
  if (bf < t.rows.size()) {
    FindingBuilder f;
    int held = 0, free = 0;
    for (const auto& row : t.rows)
      if (row[D] == 0) ++free, held += row[H] > 0;
    f << "The best derivative-free planner, " << t.labels[bf] << ", came within "
      << f.num("best_free_gap_percent", 100 * t.rows[bf][G])
      << "% of the optimal cost (iLQR: " << f.num("ilqr_gap_percent", 100 * t.rows[0][G])
      << "%) at " << f.num("best_free_step_us", t.rows[bf][U]) << " us per step against "
      << f.num("ilqr_step_us", t.rows[0][U]) << " us; " << f.num("held", held) << " of "
      << f.num("free", free)
      << " derivative-free planners swung up and held. Derivative-free is not model-free: each "
         "of them still simulates every candidate through the pendulum's model, so without the "
         "dynamics it is the learned models of mpc-learned that answer the question.";
    f.add({.name = "free_held",
           .what = "derivative-free planners that swung up and held, minus ½",
           .effect = held - 0.5,
           .deterministic = true});
    e.findings.push_back(f.judged("no-model-sampling"));
  }
  return e;
}

ExperimentSpec make_spec() {
  ExperimentSpec s;
  s.name = "mpc-no-model";
  s.family = "mpc";
  s.title = "Without access to the model dynamics, can MPC still be used?";
  s.questions = {"3.2"};
  s.params = {
      {"horizon", "planning horizon T of every planner [steps]", 1, 500, true, false},
      {"samples",
       "control sequences per iteration of CEM, MPPI and random shooting "
       "(default: each planner's, CEM 200 below the full profile)",
       1, 1e6, true, false},
      {"bobyqa_evaluations", "cost evaluations per tick of NLopt LN_BOBYQA", 1, 1e6, true, false}};
  s.figures = {{"",
                "MPC without the model's derivatives (T = 20)",
                {{"solver", "total reward", {points("total_reward", "total reward", {"label"})}},
                 {"solver",
                  "solve time per step [us]",
                  {points("step_us_median", "median", {"label"})},
                  false,
                  true}}}};
  s.expected_seconds = {1, 3, 5};
  s.run = run;
  return s;
}

const Registration registered{make_spec()};

}  // namespace

}  // namespace lookahead::lab
