// Tabular dynamic programming against closed forms and the FrozenLake optima
// computed from Gymnasium's P tables.
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/frozen_lake.hpp>
#include <lookahead/solvers/tabular_dp.hpp>

#include "../test_support.hpp"

using namespace lookahead;
using lookahead::test::contains;
using lookahead::test::error_of;

namespace {

// State 0 (state 1 is the goal, state 2 a hole, both terminal):
//   action 0 "safe":  success 0.5, else stay in 0;
//   action 1 "risky": success 0.8, else the hole.
// Within h steps: V_h = 1 - 0.2 * 0.5^(h - 1): risky with one step left,
// safe with more. Without a limit V = 1 (safe forever); discounted, safe is
// worth 0.5 / (1 - 0.5 gamma), better than 0.8 only for gamma > 0.75.
TabularModel safe_or_risky() {
  std::vector<std::vector<TabularOutcome>> P(3 * 2);
  P[0] = {{0.5, 1, 1.0, true}, {0.5, 0, 0.0, false}};
  P[1] = {{0.8, 1, 1.0, true}, {0.2, 2, 0.0, true}};
  for (int s = 1; s < 3; ++s)
    for (int a = 0; a < 2; ++a) P[std::size_t(s * 2 + a)] = {{1.0, s, 0.0, false}};
  return TabularModel(3, 2, P);
}

// A deterministic corridor 0 -> 1 -> 2 (goal, terminal): action 0 stays,
// action 1 moves on.
TabularModel corridor() {
  std::vector<std::vector<TabularOutcome>> P(3 * 2);
  P[0] = {{1.0, 0, 0.0, false}};
  P[1] = {{1.0, 1, 0.0, false}};
  P[2] = {{1.0, 1, 0.0, false}};
  P[3] = {{1.0, 2, 1.0, true}};
  P[4] = {{1.0, 2, 0.0, false}};
  P[5] = {{1.0, 2, 0.0, false}};
  return TabularModel(3, 2, P);
}

TabularModel lake(const std::string& map) {
  FrozenLakeOptions options;
  options.slippery = true;
  const FrozenLakeEnv env(FrozenLakeMap::named(map), options);
  std::vector<std::vector<TabularOutcome>> P(std::size_t(env.num_states() * env.num_actions()));
  for (int s = 0; s < env.num_states(); ++s)
    for (int a = 0; a < env.num_actions(); ++a)
      for (const FrozenLakeTransition& t : env.transitions(s, a))
        P[std::size_t(s * env.num_actions() + a)].push_back(
            {t.prob, t.next_state, t.reward, t.terminated});
  return TabularModel(env.num_states(), env.num_actions(), P);
}

TabularDpOptions within(int horizon) {
  TabularDpOptions o;
  o.horizon = horizon;
  return o;
}

}  // namespace

BOOST_AUTO_TEST_SUITE(tabular_dp)

BOOST_AUTO_TEST_CASE(backward_induction_matches_the_closed_form_and_changes_policy) {
  const TabularDpResult r = TabularDp(within(30)).solve(safe_or_risky());
  BOOST_TEST(r.converged());
  BOOST_TEST(r.iterations == 30);
  BOOST_TEST(r.residual == 0.0);
  BOOST_TEST(r.backups == 30 * 3 * 2);
  BOOST_TEST(r.value.size() == 31u);
  BOOST_TEST(r.policy[0].empty());
  BOOST_TEST(r.value_at(0, 0) == 0.0);
  for (int h = 1; h <= 30; ++h) {
    BOOST_TEST(r.value_at(h, 0) == 1.0 - 0.2 * std::pow(0.5, h - 1),
               boost::test_tools::tolerance(1e-15));
    BOOST_TEST(r.action_at(h, 0) == (h == 1 ? 1 : 0));
  }
  // Q with the full horizon left: safe 0.5 + 0.5 V_29, risky 0.8.
  BOOST_TEST(r.q[0] == 0.5 + 0.5 * r.value_at(29, 0));
  BOOST_TEST(r.q[1] == 0.8, boost::test_tools::tolerance(1e-15));
}

BOOST_AUTO_TEST_CASE(value_iteration_reaches_the_discounted_fixed_point) {
  TabularDpOptions o;
  o.tolerance = 1e-14;
  o.gamma = 0.9;  // safe: 0.5 / (1 - 0.45)
  TabularDpResult r = TabularDp(o).solve(safe_or_risky());
  BOOST_TEST(r.converged());
  BOOST_TEST(r.residual < 1e-14);
  BOOST_TEST(!r.horizon.has_value());
  BOOST_TEST(r.value_at(123, 0) == 0.5 / 0.55, boost::test_tools::tolerance(1e-12));
  BOOST_TEST(r.action_at(1, 0) == 0);
  o.gamma = 0.5;  // safe: 0.5 / 0.75 < 0.8
  r = TabularDp(o).solve(safe_or_risky());
  BOOST_TEST(r.value[0][0] == 0.8, boost::test_tools::tolerance(1e-12));
  BOOST_TEST(r.policy[0][0] == 1);
  // Capped before the fixed point: MaxIterations, and the residual says how far.
  o.gamma = 1.0;
  o.max_iterations = 3;
  r = TabularDp(o).solve(safe_or_risky());
  BOOST_TEST((r.status == SolveStatus::MaxIterations));
  BOOST_TEST(r.iterations == 3);
  BOOST_TEST(r.residual == 0.05, boost::test_tools::tolerance(1e-12));  // V: 0.8, 0.9, 0.95
  BOOST_TEST(r.value[0][0] == 0.95, boost::test_tools::tolerance(1e-12));
}

BOOST_AUTO_TEST_CASE(evaluation_of_time_dependent_policies_is_exact) {
  const TabularModel m = safe_or_risky();
  const std::vector<int> safe{0, 0, 0}, risky{1, 0, 0};
  // Safe first, risky after: 0.5 + 0.5 * 0.8 within any horizon >= 2.
  for (const int h : {2, 3, 10}) {
    BOOST_TEST(TabularDp(within(h)).evaluate(m, {safe, risky}).value[0][0] == 0.9,
               boost::test_tools::tolerance(1e-15));
  }
  BOOST_TEST(TabularDp(within(1)).evaluate(m, {safe, risky}).value[0][0] == 0.5);
  BOOST_TEST(TabularDp(within(0)).evaluate(m, {safe, risky}).value[0][0] == 0.0);
  TabularDpOptions unlimited;
  unlimited.tolerance = 1e-13;
  const TabularDpResult tail = TabularDp(unlimited).evaluate(m, {safe, risky});
  BOOST_TEST(tail.converged());
  BOOST_TEST(tail.value[0][0] == 0.9, boost::test_tools::tolerance(1e-15));
  BOOST_TEST(TabularDp(unlimited).evaluate(m, {safe}).value[0][0] == 1.0,
             boost::test_tools::tolerance(1e-12));
  // The optimal plan as a step policy (step t uses the plan with H - t left)
  // is worth exactly the optimum.
  const TabularDpResult plan = TabularDp(within(12)).solve(m);
  StepPolicy steps;
  for (int t = 0; t < 12; ++t) steps.push_back(plan.policy[std::size_t(12 - t)]);
  BOOST_TEST(TabularDp(within(12)).evaluate(m, steps).value[0][0] == plan.value_at(12, 0));
}

BOOST_AUTO_TEST_CASE(unknown_pairs_take_the_unknown_value) {
  std::vector<std::vector<TabularOutcome>> P(3 * 2);
  P[0] = {{0.5, 1, 1.0, true}, {0.5, 0, 0.0, false}};  // action 1 of state 0 unknown
  const TabularModel m(3, 2, P);
  BOOST_TEST(!m.known(0, 1));
  TabularDpOptions o = within(4);
  o.unknown_value = 0.95;
  const TabularDpResult r = TabularDp(o).solve(m);
  BOOST_TEST(r.value_at(1, 0) == 0.95);
  BOOST_TEST(r.action_at(1, 0) == 1);
  // Safe pays 0.5 + 0.5 * 0.95 = 0.975 with two steps left.
  BOOST_TEST(r.value_at(2, 0) == 0.975);
  BOOST_TEST(r.action_at(2, 0) == 0);
  BOOST_TEST(tabular_backup(m, 0, 1, r.value[1], 1.0, 0.25) == 0.25);
}

BOOST_AUTO_TEST_CASE(previous_stage_ties_take_the_short_way) {
  // Undiscounted, any path within the limit is as good: the lowest index
  // waits (stays) while it can, the previous stage's choice moves at once.
  TabularDpOptions o = within(6);
  const TabularDpResult lowest = TabularDp(o).solve(corridor());
  o.tie_break = DpTieBreak::PreviousStage;
  const TabularDpResult previous = TabularDp(o).solve(corridor());
  for (int h = 1; h <= 6; ++h) {
    BOOST_TEST(lowest.value[std::size_t(h)] == previous.value[std::size_t(h)]);
    BOOST_TEST(lowest.action_at(h, 0) == (h == 2 ? 1 : 0));
    BOOST_TEST(lowest.action_at(h, 1) == (h == 1 ? 1 : 0));
    BOOST_TEST(previous.action_at(h, 0) == (h == 1 ? 0 : 1));
    BOOST_TEST(previous.action_at(h, 1) == 1);
  }
  // Judged within 2 steps from the start of a 6-step plan.
  StepPolicy steps, waits;
  for (int t = 0; t < 6; ++t) {
    steps.push_back(previous.policy[std::size_t(6 - t)]);
    waits.push_back(lowest.policy[std::size_t(6 - t)]);
  }
  BOOST_TEST(TabularDp(within(2)).evaluate(corridor(), steps).value[0][0] == 1.0);
  BOOST_TEST(TabularDp(within(2)).evaluate(corridor(), waits).value[0][0] == 0.0);
  BOOST_TEST(TabularDp(within(6)).evaluate(corridor(), waits).value[0][0] == 1.0);
}

BOOST_AUTO_TEST_CASE(frozen_lake_optima_within_the_time_limits) {
  BOOST_TEST(TabularDp(within(200)).solve(lake("8x8")).value_at(200, 0) == 0.913220,
             boost::test_tools::tolerance(1e-6 / 0.913220));
  BOOST_TEST(TabularDp(within(100)).solve(lake("4x4")).value_at(100, 0) == 0.744190,
             boost::test_tools::tolerance(1e-6 / 0.744190));
  TabularDpOptions o;
  o.tolerance = 1e-14;
  BOOST_TEST(TabularDp(o).solve(lake("4x4")).value[0][0] == 14.0 / 17.0,
             boost::test_tools::tolerance(1e-9));
}

BOOST_AUTO_TEST_CASE(options_and_models_are_validated_naming_the_field) {
  const auto bad = [](auto change) {
    TabularDpOptions o;
    change(o);
    return error_of([&] { (void)TabularDp(o); });
  };
  BOOST_TEST(contains(bad([](auto& o) { o.horizon = -1; }), "horizon = -1"));
  BOOST_TEST(contains(bad([](auto& o) { o.gamma = 1.5; }), "gamma = 1.5"));
  BOOST_TEST(contains(bad([](auto& o) { o.gamma = std::nan(""); }), "gamma = nan"));
  BOOST_TEST(contains(bad([](auto& o) { o.tolerance = 0.0; }), "tolerance = 0"));
  BOOST_TEST(contains(bad([](auto& o) { o.max_iterations = 0; }), "max_iterations = 0"));
  BOOST_TEST(
      contains(bad([](auto& o) { o.unknown_value = std::numeric_limits<double>::infinity(); }),
               "unknown_value = inf"));
  BOOST_TEST(bad([](auto&) {}) == "no error");

  using Table = std::vector<std::vector<TabularOutcome>>;
  BOOST_TEST(contains(error_of([] { (void)TabularModel(0, 1, Table{}); }), "num_states = 0"));
  BOOST_TEST(
      contains(error_of([] { (void)TabularModel(2, 2, Table(3)); }), "has 3 entries, expected 4"));
  BOOST_TEST(contains(error_of([] {
                        (void)TabularModel(1, 1, Table{{{1.5, 0, 0.0, false}}});
                      }),
                      "P[0][0] has prob = 1.5"));
  BOOST_TEST(contains(error_of([] {
                        (void)TabularModel(1, 1, Table{{{1.0, 3, 0.0, false}}});
                      }),
                      "next_state = 3"));
  BOOST_TEST(contains(error_of([] {
                        (void)TabularModel(1, 1, Table{{{0.5, 0, 0.0, false}}});
                      }),
                      "sum to 0.5"));
  BOOST_TEST(contains(error_of([] {
                        (void)TabularModel(1, 1, Table{{{1.0, 0, std::nan(""), false}}});
                      }),
                      "reward = nan"));
  BOOST_TEST(error_of([] { (void)TabularModel(1, 1, Table(1)); }) == "no error");  // unknown pair

  const TabularModel m = safe_or_risky();
  const TabularDp dp(within(3));
  BOOST_TEST(contains(error_of([&] { dp.evaluate(m, {}); }), "no steps"));
  BOOST_TEST(contains(error_of([&] {
                        dp.evaluate(m, {{0, 0, 0}, {0, 0}});
                      }),
                      "policy[1] has 2 entries, expected 3"));
  BOOST_TEST(contains(error_of([&] {
                        dp.evaluate(m, {{0, 0, 0}, {0, 2, 0}});
                      }),
                      "policy[1][1] = 2 outside [0, 2)"));
}

BOOST_AUTO_TEST_SUITE_END()
