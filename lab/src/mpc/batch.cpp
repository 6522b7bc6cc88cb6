// mpc-batch: problems per second against batch size and threads.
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
  for (const auto& row : t.rows)
    if (row[PPS] > best) best = row[PPS], best_b = row[B], best_th = row[TH];
  FindingBuilder f;
  f << "One problem at a time ran " << f.num("pps_batch1", pps1)
    << " control steps per second; the best was " << f.num("pps_best", best) << " with batch "
    << f.num("best_batch", best_b) << " on " << f.num("best_threads", best_th) << " thread(s), x"
    << f.num("speedup", best / pps1)
    << ". A batch changes what is solved (more start states), not how well each is solved: "
       "its use is throughput on parallel hardware.";
  e.findings.push_back(f.done(best / pps1 > 1.3 ? "confirms" : "refutes", "batch-parallel"));
  add_load_note(e.findings.back(), load);
  return e;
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
                {{"batch size", "problems per second", {only(pps, "threads", 1), more}, true}}}};
  // Parallel hardware is the question.
  s.default_threads = 2;
  s.measures_time = true;  // throughput against threads
  s.run = run;
  return s;
}

const Registration registered{make_spec()};

}  // namespace

}  // namespace lookahead::lab
