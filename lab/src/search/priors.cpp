// search-priors: good, uniform and misleading policy priors steering pUCT's
// root visits on the non-slippery 8x8 lake, and the closed-loop success.
#include <algorithm>
#include <array>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include <lookahead/dynamics/frozen_lake.hpp>
#include <lookahead/dynamics/parallel.hpp>
#include <lookahead/rl/search/episode.hpp>
#include <lookahead/rl/search/puct.hpp>
#include <lookahead/rl/search/simulator_model.hpp>

#include "common.hpp"

namespace lookahead::lab {

namespace {

using namespace search_common;
using search::EpisodeResult;
using search::Inference;
using search::Puct;
using search::PuctOptions;
using search::SearchResult;
using search::SimulatorModel;
using search::StateHandle;

// A SimulatorModel whose prior is replaced by a function of the lake state.
class PriorModel final : public search::SearchModel {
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

// Kind 0: uniform; 1 (good): 0.7 on the optimal actions; 2 (misleading):
// 0.7 on the worst.
std::function<void(int, std::vector<double>&)> make_prior(const LakeTruth& truth, int kind) {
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
}

ExperimentResult run(const ExperimentSettings& s) {
  ExperimentResult out;
  const double gamma = 0.95;
  const std::string map = "8x8";
  const LakeTruth truth = lake_truth(map, gamma, 30);
  const std::vector<int> counts =
      s.int_sweep("search-priors", "simulations",
                  by_profile(s, std::vector<int>{16, 64}, std::vector<int>{16, 64, 256, 1024},
                             std::vector<int>{16, 64, 256, 1024, 4096}),
                  2);
  const int seeds = s.seeds_or(by_profile(s, 3, 10, 20));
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
  std::array<std::vector<double>, 3> first_share;  // per seed, at the fewest simulations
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
        PriorModel model(sim, make_prior(truth, k));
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
    if (t.table.rows.empty()) first_share = share;
    t.table.rows.push_back({double(n), mean(share[0]), mean(share[1]), mean(share[2]),
                            mean(success[0]), mean(success[1]), mean(success[2])});
    s.report_progress(++done, static_cast<int>(counts.size()));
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
    << f.num("misleading_many", hi[3]) << ". The prior decides where the first simulations go";
  // How far the values pulled the misleading prior's share toward the
  // uniform prior's between the fewest and the most simulations (numbers
  // quoted above).
  if (lo[1] - lo[3] > 1e-9) {
    const double closed = (hi[3] - lo[3]) / (lo[1] - lo[3]);
    f << (closed >= 0.5 ? ", and the values catch up: the misleading prior's share moved more "
                          "than half the way to the uniform prior's"
                        : ", and the values do not catch up at these counts: the misleading "
                          "prior's share moved less than half the way to the uniform prior's");
  }
  f << ". Closed loop the good prior succeeded " << f.num("good_success", hi[5]) << ", uniform "
    << f.num("uniform_success", hi[4]) << ", misleading " << f.num("misleading_success", hi[6])
    << " of the time.";
  // Columns 1..3 are the priors 0 (uniform), 1 (good), 2 (misleading).
  f.add(mean_difference("good_vs_uniform",
                        "share under the good prior minus the uniform, at the fewest simulations",
                        first_share[1], first_share[0]));
  f.add(mean_difference("uniform_vs_misleading", "under the uniform minus the misleading",
                        first_share[0], first_share[2]));
  out.findings.push_back(f.judged("priors-steer"));
  return out;
}

ExperimentSpec make_spec() {
  ExperimentSpec s;
  s.name = "search-priors";
  s.family = "search";
  s.title = "Q5: how policy priors steer which moves pUCT explores";
  s.questions = {"1.5"};
  s.params = {{"simulations", "simulations per pUCT search", 1, 100000, true, true}};
  s.figures = {{"",
                "pUCT on the 8x8 lake: how the prior steers the root visits",
                {{"simulations",
                  "share of root visits on optimal actions",
                  {lp("simulations", "good_optimal_share", "good prior"),
                   lp("simulations", "uniform_optimal_share", "uniform prior"),
                   lp("simulations", "misleading_optimal_share", "misleading prior")},
                  true},
                 {"simulations",
                  "closed-loop success",
                  {lp("simulations", "good_success", "good prior"),
                   lp("simulations", "uniform_success", "uniform prior"),
                   lp("simulations", "misleading_success", "misleading prior")},
                  true}}}};
  s.expected_seconds = {1, 2, 28};
  s.run = run;
  return s;
}

const Registration registered{make_spec()};

}  // namespace

}  // namespace lookahead::lab
