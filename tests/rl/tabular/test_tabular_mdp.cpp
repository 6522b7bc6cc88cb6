#include <boost/test/unit_test.hpp>

#include <optional>
#include <string>
#include <vector>

#include <lookahead/dynamics/csv.hpp>
#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/frozen_lake.hpp>
#include <lookahead/rl/tabular/tabular_mdp.hpp>

using lookahead::Error;
using lookahead::FrozenLakeEnv;
using lookahead::FrozenLakeMap;
using lookahead::FrozenLakeOptions;
using namespace lookahead::tabular;

namespace {

TabularMdp lake(const std::string& map, bool slippery) {
  FrozenLakeOptions options;
  options.slippery = slippery;
  return TabularMdp::from_frozen_lake(FrozenLakeEnv(FrozenLakeMap::named(map), options));
}

// The facts were computed from Gymnasium's own P tables; check that the
// table we plan on is that table, so the oracle facts test our DP, not the lake.
void check_against_reference(const TabularMdp& mdp, const std::string& file) {
  const auto table = lookahead::read_csv(std::string(LOOKAHEAD_REFERENCE_DIR) + "/" + file);
  std::vector<std::size_t> seen(static_cast<std::size_t>(mdp.num_states() * mdp.num_actions()), 0);
  const std::size_t cs = table.column("state"), ca = table.column("action"),
                    cp = table.column("prob"), cn = table.column("next_state"),
                    cr = table.column("reward"), ct = table.column("terminated");
  std::size_t total = 0;
  for (const auto& row : table.rows) {
    const int s = static_cast<int>(row[cs]);
    const int a = static_cast<int>(row[ca]);
    auto& k = seen[static_cast<std::size_t>(s * mdp.num_actions() + a)];
    const MdpOutcome& o = mdp.outcomes(s, a).at(k++);
    BOOST_TEST(o.prob == row[cp]);
    BOOST_TEST(o.next_state == static_cast<int>(row[cn]));
    BOOST_TEST(o.reward == row[cr]);
    BOOST_TEST(o.terminated == (row[ct] != 0.0));
    ++total;
  }
  std::size_t ours = 0;
  for (int s = 0; s < mdp.num_states(); ++s) {
    for (int a = 0; a < mdp.num_actions(); ++a) ours += mdp.outcomes(s, a).size();
  }
  BOOST_TEST(ours == total);
}

}  // namespace

BOOST_AUTO_TEST_SUITE(tabular_mdp)

BOOST_AUTO_TEST_CASE(frozen_lake_tables_match_gymnasium) {
  check_against_reference(lake("4x4", true), "frozenlake_P_4x4_slippery.csv");
  check_against_reference(lake("8x8", true), "frozenlake_P_8x8_slippery.csv");
  check_against_reference(lake("8x8", false), "frozenlake_P_8x8_nonslippery.csv");
}

BOOST_AUTO_TEST_CASE(slippery_4x4_optimum_without_limit_is_14_over_17) {
  const TabularMdp mdp = lake("4x4", true);
  // Undiscounted value iteration on the 0/1 reward is the success probability.
  ValueIterationOptions vi;
  vi.gamma = 1.0;
  vi.tolerance = 1e-14;
  const auto result = value_iteration(mdp, vi);
  BOOST_TEST((result.status == OracleStatus::Converged));
  BOOST_TEST(result.V[0] == 14.0 / 17.0, boost::test_tools::tolerance(1e-6));
  BOOST_TEST(optimal_success_probability(mdp, std::nullopt) == 14.0 / 17.0,
             boost::test_tools::tolerance(1e-9));
  // Discounting towards 1 approaches the same value from below.
  vi.gamma = 0.99999;
  vi.tolerance = 1e-13;
  const double discounted = value_iteration(mdp, vi).V[0];
  BOOST_TEST(discounted < 14.0 / 17.0);
  BOOST_TEST(discounted == 14.0 / 17.0, boost::test_tools::tolerance(1e-3));
  // So does the finite horizon as it grows.
  BOOST_TEST(finite_horizon_success(mdp, 5000).start_value == 14.0 / 17.0,
             boost::test_tools::tolerance(1e-6));
}

BOOST_AUTO_TEST_CASE(slippery_4x4_optimum_within_100_steps) {
  BOOST_TEST(optimal_success_probability(lake("4x4", true), 100) == 0.744190,
             boost::test_tools::tolerance(1e-6 / 0.744190));
}

BOOST_AUTO_TEST_CASE(slippery_8x8_optima) {
  const TabularMdp mdp = lake("8x8", true);
  BOOST_TEST(optimal_success_probability(mdp, std::nullopt) == 1.0,
             boost::test_tools::tolerance(1e-6));
  BOOST_TEST(optimal_success_probability(mdp, 200) == 0.913220,
             boost::test_tools::tolerance(1e-6 / 0.913220));
  BOOST_TEST(optimal_success_probability(mdp, 100) == 0.640719,
             boost::test_tools::tolerance(1e-6 / 0.640719));
}

BOOST_AUTO_TEST_CASE(shortest_paths_on_non_slippery_lakes) {
  BOOST_TEST(shortest_success_steps(lake("8x8", false), 1000).value() == 14);
  BOOST_TEST(shortest_success_steps(lake("4x4", false), 1000).value() == 6);
  BOOST_TEST(optimal_success_probability(lake("8x8", false), 13) == 0.0);
  BOOST_TEST(optimal_success_probability(lake("8x8", false), 14) == 1.0);
}

BOOST_AUTO_TEST_CASE(policy_evaluation_matches_the_optimum_for_the_optimal_policy) {
  // The unlimited-horizon optimal policy is stationary, so evaluating it exactly
  // must give V*; within 100 steps it cannot beat the time-dependent optimum.
  const TabularMdp mdp = lake("4x4", true);
  ValueIterationOptions vi;
  vi.tolerance = 1e-14;
  const auto result = value_iteration(mdp, vi);
  BOOST_TEST(policy_success_probability(mdp, result.policy, std::nullopt) == 14.0 / 17.0,
             boost::test_tools::tolerance(1e-9));
  const double within_100 = policy_success_probability(mdp, result.policy, 100);
  BOOST_TEST(within_100 <= 0.744190 + 1e-6);
  BOOST_TEST(within_100 > 0.7);
  // Always LEFT stays in the start column's top cell forever: probability 0.
  const std::vector<int> left(16, 0);
  BOOST_TEST(policy_success_probability(lake("4x4", false), left, std::nullopt) == 0.0);
}

BOOST_AUTO_TEST_CASE(deterministic_policy_within_shortest_horizon) {
  // DOWN, DOWN, RIGHT, RIGHT, DOWN, RIGHT is a 6-step path on the 4x4 lake.
  const TabularMdp mdp = lake("4x4", false);
  std::vector<int> policy(16, 0);
  policy[0] = 1;
  policy[4] = 1;
  policy[8] = 2;
  policy[9] = 2;
  policy[10] = 1;
  policy[14] = 2;
  BOOST_TEST(policy_success_probability(mdp, policy, 6) == 1.0);
  BOOST_TEST(policy_success_probability(mdp, policy, 5) == 0.0);
}

BOOST_AUTO_TEST_CASE(bad_input_is_an_error_naming_it) {
  const TabularMdp mdp = lake("4x4", false);
  BOOST_CHECK_EXCEPTION(
      policy_success_probability(mdp, std::vector<int>(3, 0), 10), Error,
      [](const Error& e) { return std::string(e.what()).find("3") != std::string::npos; });
  std::vector<int> bad(16, 0);
  bad[5] = 4;
  BOOST_CHECK_EXCEPTION(policy_success_probability(mdp, bad, 10), Error, [](const Error& e) {
    return std::string(e.what()).find("policy[5] = 4") != std::string::npos;
  });
  ValueIterationOptions vi;
  vi.gamma = 1.5;
  BOOST_CHECK_EXCEPTION(value_iteration(mdp, vi), Error, [](const Error& e) {
    return std::string(e.what()).find("gamma = 1.5") != std::string::npos;
  });
  BOOST_CHECK_THROW(finite_horizon_success(mdp, -1), Error);
  std::vector<std::vector<MdpOutcome>> P(2, {MdpOutcome{0.5, 0, 0.0, false}});
  BOOST_CHECK_EXCEPTION(TabularMdp(1, 2, P, {false}, 0), Error, [](const Error& e) {
    return std::string(e.what()).find("sum to 0.5") != std::string::npos;
  });
}

BOOST_AUTO_TEST_SUITE_END()
