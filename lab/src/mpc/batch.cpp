// mpc-batch: problems per second against batch size and threads.
#include <algorithm>
#include <cmath>

#include "common.hpp"

namespace lookahead::lab {

namespace {

using namespace mpc_common;

ExperimentResult run(const ExperimentSettings& s) {
  const MachineLoad load = machine_load();
  CsvTable t;
  t.header = {"batch", "threads", "problems_per_second", "batch_reward_mean", "wall_seconds"};
  const std::vector<int> bs =
      s.int_list("batch", by_profile<std::vector<int>>(s, {1, 4}, {1, 8, 32}, {1, 4, 16, 64}));
  std::vector<int> threads{1};
  if (s.threads > 1) threads.push_back(s.threads);
  const int total = static_cast<int>(bs.size() * threads.size());
  int done = 0;
  // Per run, the relative standard error of its throughput, from the spread
  // of its per-tick solve times (sd / mean / √ticks), and the ticks timed.
  std::vector<double> rel_se;
  std::vector<int> ticks;
  for (int b : bs)
    for (int th : threads) {
      PendulumMpcConfig c = base_config();
      c.solver.iterations = 5;
      c.solver.eps = 1e-2;
      c.batch = b;
      c.threads = th;
      const PendulumMpcRun r = run_pendulum_mpc(c);
      t.rows.push_back(
          {double(b), double(th), r.problems_per_second, r.batch_reward_mean, r.wall_seconds});
      std::vector<double> solve;
      for (const auto& ep : r.episodes)
        solve.insert(solve.end(), ep.solve_seconds.begin(), ep.solve_seconds.end());
      double m = 0.0;
      for (const double x : solve) m += x;
      m /= std::max<std::size_t>(1, solve.size());
      rel_se.push_back(m > 0 ? standard_error(solve) / m : 0.0);
      ticks.push_back(static_cast<int>(solve.size()));
      s.report_progress(++done, total);
    }
  ExperimentResult e = single_table(
      "Batches of closed-loop episodes (episode i > 0 from a random start): throughput per batch "
      "size and thread count",
      t);
  const std::size_t B = t.column("batch"), TH = t.column("threads"),
                    PPS = t.column("problems_per_second");
  const double pps1 = t.rows.front()[PPS];
  double best = pps1, best_b = 1, best_th = 1;
  std::size_t best_i = 0;
  for (std::size_t i = 0; i < t.rows.size(); ++i)
    if (t.rows[i][PPS] > best)
      best = t.rows[i][PPS], best_b = t.rows[i][B], best_th = t.rows[i][TH], best_i = i;
  FindingBuilder f;
  f << "One problem at a time ran " << f.num("pps_batch1", pps1)
    << " control steps per second; the best was " << f.num("pps_best", best) << " with batch "
    << f.num("best_batch", best_b) << " on " << f.num("best_threads", best_th) << " thread(s), x"
    << f.num("speedup", best / pps1)
    << ". A batch changes what is solved (more start states), not how well each is solved: "
       "its use is throughput on parallel hardware.";
  f.add({.name = "log_speedup",
         .what = "ln(best throughput / one problem's)",
         .effect = std::log(best / pps1),
         .standard_error = std::hypot(rel_se.front(), rel_se[best_i]),
         .n = std::min(ticks.front(), ticks[best_i])});
  e.findings.push_back(f.judged("batch-parallel"));
  add_load_note(e.findings.back(), load);
  return e;
}

// Throughput from 0, so that the ratios between the points read true.
Panel batch_panel(const Series& pps, const Series& more) {
  Panel p{"batch size", "problems per second", {only(pps, "threads", 1), more}, true};
  p.include_zero = true;
  return p;
}

ExperimentSpec make_spec() {
  ExperimentSpec s;
  s.name = "mpc-batch";
  s.family = "mpc";
  s.title = "Does N_BATCH matter?";
  s.questions = {"3.3"};
  s.params = {{"batch", "batch sizes [episodes]", 1, 4096, true, true}};
  const Series pps = line("batch", "problems_per_second", "1 thread");
  Series more = only(pps, "threads", 1, Series::Compare::Greater);
  more.title = "more threads";
  s.figures = {{"",
                "MPC: batches of closed-loop episodes (T = 10, 5 iterations)",
                {batch_panel(pps, more)}}};
  // Parallel hardware is the question.
  s.default_threads = 2;
  s.measures_time = true;  // throughput against threads
  s.run = run;
  return s;
}

const Registration registered{make_spec()};

}  // namespace

}  // namespace lookahead::lab
