// The replay buffer: n-step targets worked by hand (termination, truncation,
// padding), batches at given positions, frame stacking, capacity in steps and
// in trajectories, seeded sampling (uniform exactly as before priorities
// existed), prioritised sampling against p^alpha, importance weights by hand,
// priority updates, full reanalyse's cursor and stored-search replacement,
// and malformed trajectories or options.
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <string>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/rl/muzero/replay_buffer.hpp>

#include "muzero_test_support.hpp"

using namespace lookahead;
using namespace lookahead::muzero;
using namespace lookahead::muzero::test;

namespace {

// Four steps, rewards 1..4, root values 10..40, 1-d observations 0..4.
Trajectory hand_trajectory(bool terminated) {
  Trajectory tr;
  for (int t = 0; t <= 4; ++t) tr.observations.push_back(Vec::Constant(1, t));
  tr.actions = {0, 1, 1, 0};
  tr.rewards = {1.0, 2.0, 3.0, 4.0};
  tr.root_values = {10.0, 20.0, 30.0, 40.0};
  for (int t = 0; t < 4; ++t) {
    Vec pi(2);
    pi << 0.1 * (t + 1), 1.0 - 0.1 * (t + 1);
    tr.policies.push_back(pi);
  }
  tr.terminated = terminated;
  tr.final_value = 100.0;
  return tr;
}

bool has(const Error& e, const std::string& part) {
  return std::string(e.what()).find(part) != std::string::npos;
}

}  // namespace

BOOST_AUTO_TEST_SUITE(rl_muzero_replay)

BOOST_AUTO_TEST_CASE(n_step_targets_by_hand) {
  const double g = 0.5;
  const Trajectory term = hand_trajectory(true);
  const Trajectory trunc = hand_trajectory(false);
  // Inside the episode both agree: z_0 = 1 + g 2 + g^2 v_2 = 1 + 1 + 7.5.
  BOOST_TEST(n_step_value_target(term, 0, 2, g) == 9.5);
  BOOST_TEST(n_step_value_target(trunc, 0, 2, g) == 9.5);
  BOOST_TEST(n_step_value_target(term, 1, 2, g) == 2.0 + 1.5 + 0.25 * 40.0);
  // t + n = T: the bootstrap would be at o_T. Terminated: nothing; truncated: final_value.
  BOOST_TEST(n_step_value_target(term, 2, 2, g) == 3.0 + 2.0);
  BOOST_TEST(n_step_value_target(trunc, 2, 2, g) == 3.0 + 2.0 + 0.25 * 100.0);
  // t + n > T: the sum stops at T and the bootstrap is gamma^(T - t).
  BOOST_TEST(n_step_value_target(term, 3, 2, g) == 4.0);
  BOOST_TEST(n_step_value_target(trunc, 3, 2, g) == 4.0 + 0.5 * 100.0);
  // A long horizon from 0: the whole discounted return.
  BOOST_TEST(n_step_value_target(term, 0, 10, g) == 1.0 + 1.0 + 0.75 + 0.5);
  BOOST_TEST(n_step_value_target(trunc, 0, 10, g) == 1.0 + 1.0 + 0.75 + 0.5 + 0.0625 * 100.0);
  // n = 1: one reward and the next root value.
  BOOST_TEST(n_step_value_target(term, 1, 1, g) == 2.0 + 0.5 * 30.0);
  // Padding positions are absorbing.
  BOOST_TEST(n_step_value_target(term, 4, 2, g) == 0.0);
  BOOST_TEST(n_step_value_target(trunc, 7, 2, g) == 0.0);
}

BOOST_AUTO_TEST_CASE(batch_pads_past_the_end) {
  ReplayBuffer buffer(1, 2, {.unroll_steps = 3, .td_steps = 2, .discount = 0.5}, 1);
  buffer.add(hand_trajectory(false));
  Rng rng(7);
  const Batch b = buffer.make_batch({{0, 3}, {0, 0}}, rng);
  BOOST_TEST(b.batch_size() == 2);
  BOOST_TEST(b.unroll_steps() == 3);
  BOOST_TEST(b.observations(0, 0) == 3.0);
  BOOST_TEST(b.observations(0, 1) == 0.0);
  // Sample 0 starts at the last step: positions 3, 4, 5, 6.
  BOOST_TEST(b.target_values(0, 0) == 4.0 + 0.5 * 100.0);
  BOOST_TEST(b.target_values(1, 0) == 0.0);
  BOOST_TEST(b.target_values(3, 0) == 0.0);
  BOOST_TEST(b.target_rewards(0, 0) == 0.0);
  BOOST_TEST(b.target_rewards(1, 0) == 4.0);  // r_3, the step into the end
  BOOST_TEST(b.target_rewards(2, 0) == 0.0);
  BOOST_TEST(b.target_policies[0](0, 0) == 0.4);
  for (int k = 1; k <= 3; ++k) {
    BOOST_TEST(b.target_policies[std::size_t(k)](0, 0) == 0.5);
    BOOST_TEST(b.target_policies[std::size_t(k)](1, 0) == 0.5);
  }
  BOOST_TEST(b.actions(0, 0) == 0);  // a_3
  for (int k = 1; k < 3; ++k) BOOST_TEST((b.actions(k, 0) == 0 || b.actions(k, 0) == 1));
  // Sample 1 lies inside the episode: the stored actions, rewards, policies.
  BOOST_TEST(b.actions(0, 1) == 0);
  BOOST_TEST(b.actions(1, 1) == 1);
  BOOST_TEST(b.actions(2, 1) == 1);
  BOOST_TEST(b.target_rewards(1, 1) == 1.0);
  BOOST_TEST(b.target_rewards(3, 1) == 3.0);
  BOOST_TEST(b.target_values(0, 1) == 9.5);
  BOOST_TEST(b.target_values(3, 1) == 4.0 + 0.5 * 100.0);
  BOOST_TEST(std::fabs(b.target_policies[2](0, 1) - 0.3) < 1e-15);
  // The consistency targets: o_{t+k} while t+k <= T (o_4 = 4 is the last), masked after.
  BOOST_REQUIRE_EQUAL(b.next_observations.size(), 3u);
  BOOST_REQUIRE_EQUAL(b.next_mask.rows(), 3);
  BOOST_REQUIRE_EQUAL(b.next_mask.cols(), 2);
  BOOST_TEST(b.next_observations[0](0, 0) == 4.0);
  BOOST_TEST(b.next_mask(0, 0) == 1.0);
  for (int k = 1; k < 3; ++k) {
    BOOST_TEST(b.next_observations[std::size_t(k)](0, 0) == 0.0);
    BOOST_TEST(b.next_mask(k, 0) == 0.0);
  }
  for (int k = 0; k < 3; ++k) {
    BOOST_TEST(b.next_observations[std::size_t(k)](0, 1) == k + 1.0);
    BOOST_TEST(b.next_mask(k, 1) == 1.0);
  }
  BOOST_CHECK_THROW(buffer.make_batch({{0, 4}}, rng), Error);
  BOOST_CHECK_THROW(buffer.make_batch({{1, 0}}, rng), Error);
}

BOOST_AUTO_TEST_CASE(frames_are_stacked_oldest_first) {
  const Trajectory tr = hand_trajectory(true);
  const Vec s0 = stack_observations(tr, 0, 3);
  const Vec s2 = stack_observations(tr, 2, 3);
  BOOST_TEST((s0 - Vec::Zero(3)).norm() == 0.0);
  BOOST_TEST(s2(0) == 0.0);
  BOOST_TEST(s2(1) == 1.0);
  BOOST_TEST(s2(2) == 2.0);
  ReplayBuffer buffer(1, 2, {.unroll_steps = 1, .stack_frames = 2}, 3);
  buffer.add(tr);
  Rng rng(0);
  const Batch b = buffer.make_batch({{0, 1}}, rng);
  BOOST_TEST(b.observations.rows() == 2);
  BOOST_TEST(b.observations(0, 0) == 0.0);
  BOOST_TEST(b.observations(1, 0) == 1.0);
  // The next observation is stacked the same way: o_1, o_2.
  BOOST_TEST(b.next_observations[0].rows() == 2);
  BOOST_TEST(b.next_observations[0](0, 0) == 1.0);
  BOOST_TEST(b.next_observations[0](1, 0) == 2.0);
}

BOOST_AUTO_TEST_CASE(capacity_is_in_steps) {
  ReplayBuffer buffer(1, 2, {.capacity_steps = 10}, 0);
  for (int i = 0; i < 3; ++i) buffer.add(hand_trajectory(true));
  BOOST_TEST(buffer.num_trajectories() == 2u);  // 12 steps > 10: the oldest went
  BOOST_TEST(buffer.num_steps() == 8);
  ReplayBuffer tiny(1, 2, {.capacity_steps = 1}, 0);
  tiny.add(hand_trajectory(true));
  BOOST_TEST(tiny.num_trajectories() == 1u);  // the newest always stays
}

BOOST_AUTO_TEST_CASE(sampling_is_seeded) {
  const auto fill = [](std::uint64_t seed) {
    ReplayBuffer buffer(5, 2, {.unroll_steps = 3, .td_steps = 4, .discount = 0.9}, seed);
    Rng world(11);
    for (int i = 0; i < 6; ++i) buffer.add(chain_trajectory(5, 12, 0.9, world));
    return buffer;
  };
  ReplayBuffer a = fill(42);
  ReplayBuffer b = fill(42);
  ReplayBuffer c = fill(43);
  for (int round = 0; round < 3; ++round) {
    const Batch ba = a.sample(16);
    const Batch bb = b.sample(16);
    const Batch bc = c.sample(16);
    BOOST_TEST((ba.observations == bb.observations));
    BOOST_TEST((ba.actions == bb.actions));
    BOOST_TEST((ba.target_values == bb.target_values));
    BOOST_TEST((ba.target_rewards == bb.target_rewards));
    BOOST_TEST(!(ba.observations == bc.observations && ba.actions == bc.actions));
  }
  BOOST_CHECK_THROW(a.sample(0), Error);
  ReplayBuffer empty(5, 2, {}, 0);
  BOOST_CHECK_THROW(empty.sample(4), Error);
}

BOOST_AUTO_TEST_CASE(sampling_covers_every_step) {
  // Uniform over steps: a 4-step and a 1-step trajectory are hit 4:1.
  ReplayBuffer buffer(1, 2, {.unroll_steps = 1}, 5);
  buffer.add(hand_trajectory(true));
  Trajectory one = hand_trajectory(true);
  one.observations.resize(2);
  one.actions.resize(1);
  one.rewards.resize(1);
  one.root_values.resize(1);
  one.policies.resize(1);
  buffer.add(one);
  int counts[5] = {0, 0, 0, 0, 0};
  const int draws = 20000;
  for (int i = 0; i < draws / 100; ++i) {
    const Batch b = buffer.sample(100);
    for (int j = 0; j < 100; ++j) {
      // Observation t is the step; both trajectories' step 0 show 0.
      ++counts[static_cast<int>(b.observations(0, j))];
    }
  }
  // Steps 1..3 exist only in the long trajectory: each 1/5 of the draws.
  for (int t = 1; t <= 3; ++t) BOOST_TEST(std::fabs(counts[t] / double(draws) - 0.2) < 0.02);
  BOOST_TEST(std::fabs(counts[0] / double(draws) - 0.4) < 0.02);
}

BOOST_AUTO_TEST_CASE(malformed_trajectories_are_errors) {
  ReplayBuffer buffer(1, 2, {}, 0);
  Trajectory tr = hand_trajectory(true);
  tr.observations.pop_back();
  BOOST_CHECK_EXCEPTION(buffer.add(tr), Error,
                        [](const Error& e) { return has(e, "observations"); });
  tr = hand_trajectory(true);
  tr.actions[2] = 2;
  BOOST_CHECK_EXCEPTION(buffer.add(tr), Error, [](const Error& e) { return has(e, "action 2"); });
  tr = hand_trajectory(true);
  tr.rewards[1] = std::nan("");
  BOOST_CHECK_EXCEPTION(buffer.add(tr), Error, [](const Error& e) { return has(e, "reward 1"); });
  tr = hand_trajectory(true);
  tr.policies[0] = Vec::Ones(3);
  BOOST_CHECK_EXCEPTION(buffer.add(tr), Error, [](const Error& e) { return has(e, "policy 0"); });
  BOOST_CHECK_EXCEPTION(ReplayBuffer(1, 2, {.td_steps = 0}, 0), Error,
                        [](const Error& e) { return has(e, "td_steps"); });
  BOOST_TEST(buffer.num_trajectories() == 0u);
}

BOOST_AUTO_TEST_CASE(capacity_in_trajectories_drops_the_oldest) {
  ReplayBuffer buffer(1, 2, {.capacity_trajectories = 2}, 0);
  for (int i = 0; i < 3; ++i) {
    Trajectory tr = hand_trajectory(true);
    tr.rewards[0] = 100.0 + i;  // marks the trajectory
    buffer.add(tr);
    if (i == 1) buffer.update_priorities({{1, 2}}, Vec::Constant(1, 7.0));
  }
  BOOST_TEST(buffer.num_trajectories() == 2u);
  BOOST_TEST(buffer.num_steps() == 8);
  BOOST_TEST(buffer.trajectory(0).rewards[0] == 101.0);  // the first one went
  BOOST_TEST(buffer.trajectory(1).rewards[0] == 102.0);
  // The priority set on (1, 2) moved with its trajectory to (0, 2); the newest
  // trajectory was added at the running maximum.
  BOOST_TEST(buffer.priorities(0)[2] == 7.0 + 1e-6);
  BOOST_TEST(buffer.priorities(0)[1] == 1.0);
  BOOST_TEST(buffer.priorities(1)[0] == 7.0 + 1e-6);
  BOOST_TEST(buffer.max_priority() == 7.0 + 1e-6);
  // Both limits: whichever is exceeded drops; the newest always stays.
  ReplayBuffer both(1, 2, {.capacity_steps = 10, .capacity_trajectories = 5}, 0);
  for (int i = 0; i < 4; ++i) both.add(hand_trajectory(true));
  BOOST_TEST(both.num_trajectories() == 2u);
  ReplayBuffer one(1, 2, {.capacity_trajectories = 1}, 0);
  for (int i = 0; i < 3; ++i) one.add(hand_trajectory(true));
  BOOST_TEST(one.num_trajectories() == 1u);
  BOOST_TEST(one.num_steps() == 4);
}

BOOST_AUTO_TEST_CASE(reanalyse_cursor_cycles_in_storage_order_and_follows_drops) {
  ReplayBuffer empty(1, 2, {}, 0);
  BOOST_TEST(empty.next_reanalyse_positions(3).empty());
  ReplayBuffer buffer(1, 2, {.capacity_trajectories = 2}, 0);
  buffer.add(hand_trajectory(true));
  buffer.add(hand_trajectory(false));
  const auto as_pairs = [](const std::vector<SamplePosition>& ps) {
    std::vector<std::pair<std::size_t, std::size_t>> out;
    for (const SamplePosition& p : ps) out.emplace_back(p.trajectory, p.step);
    return out;
  };
  using P = std::vector<std::pair<std::size_t, std::size_t>>;
  BOOST_TEST((as_pairs(buffer.next_reanalyse_positions(3)) == P{{0, 0}, {0, 1}, {0, 2}}));
  // On through the newest and round to the oldest again.
  BOOST_TEST((as_pairs(buffer.next_reanalyse_positions(6)) ==
              P{{0, 3}, {1, 0}, {1, 1}, {1, 2}, {1, 3}, {0, 0}}));
  BOOST_TEST(buffer.reanalyse_cursor() == 1u);
  // More than is stored: positions repeat in the same order.
  BOOST_TEST(buffer.next_reanalyse_positions(17).size() == 17u);
  BOOST_TEST(buffer.reanalyse_cursor() == 2u);
  // Dropping the oldest trajectory (4 steps): a cursor at step 6 stays on
  // the same step, now flat index 2; one inside the dropped one goes to 0.
  buffer.set_reanalyse_cursor(6);
  buffer.add(hand_trajectory(true));
  BOOST_TEST(buffer.reanalyse_cursor() == 2u);
  BOOST_TEST((as_pairs(buffer.next_reanalyse_positions(1)) == P{{0, 2}}));
  buffer.set_reanalyse_cursor(1);
  buffer.add(hand_trajectory(true));
  BOOST_TEST(buffer.reanalyse_cursor() == 0u);
  BOOST_CHECK_EXCEPTION(buffer.set_reanalyse_cursor(9), Error,
                        [](const Error& e) { return has(e, "beyond the 8 stored steps"); });
}

BOOST_AUTO_TEST_CASE(search_statistics_are_replaced_and_checked) {
  ReplayBuffer buffer(1, 2, {.td_steps = 2, .discount = 1.0}, 0);
  buffer.add(hand_trajectory(false));
  Vec pi(2);
  pi << 0.25, 0.75;
  buffer.set_search_statistics({0, 2}, 33.0, pi);
  BOOST_TEST(buffer.trajectory(0).root_values[2] == 33.0);
  BOOST_TEST(buffer.trajectory(0).policies[2](1) == 0.75);
  // The value target bootstraps from the new root value: z_0 = 1 + 2 + 33.
  BOOST_TEST(n_step_value_target(buffer.trajectory(0), 0, 2, 1.0) == 36.0);
  buffer.set_final_value(0, 7.0);
  BOOST_TEST(n_step_value_target(buffer.trajectory(0), 3, 2, 1.0) == 4.0 + 7.0);
  const auto refused = [&](const SamplePosition& p, double v, const Vec& policy,
                           const std::string& part) {
    BOOST_CHECK_EXCEPTION(buffer.set_search_statistics(p, v, policy), Error,
                          [&](const Error& e) { return has(e, part); });
  };
  refused({0, 4}, 1.0, pi, "step 4 of a 4-step trajectory");
  refused({1, 0}, 1.0, pi, "trajectory 1 of 1");
  refused({0, 0}, std::nan(""), pi, "root value nan is not finite");
  refused({0, 0}, 1.0, Vec::Constant(3, 1.0 / 3.0), "a policy of 3 entries for 2 actions");
  refused({0, 0}, 1.0, Vec::Constant(2, 0.6), "not a distribution");
  Vec negative(2);
  negative << -0.5, 1.5;
  refused({0, 0}, 1.0, negative, "not a distribution");
  BOOST_CHECK_THROW(buffer.set_final_value(0, INFINITY), Error);
  BOOST_CHECK_THROW(buffer.set_final_value(1, 0.0), Error);
  // Nothing refused was stored.
  BOOST_TEST(buffer.trajectory(0).root_values[0] == 10.0);
  BOOST_TEST(buffer.trajectory(0).final_value == 7.0);
}

BOOST_AUTO_TEST_CASE(uniform_sampling_is_the_old_draw) {
  // alpha = 0 must spend the generator exactly as the buffer did before
  // priorities: every position by below(N) over the steps in storage order,
  // then the padding actions from the same generator. beta changes nothing.
  for (const double beta : {1.0, 0.3}) {
    ReplayBuffer buffer(
        5, 2, {.unroll_steps = 3, .td_steps = 4, .discount = 0.9, .priority_beta = beta}, 42);
    Rng world(11);
    for (int i = 0; i < 6; ++i) buffer.add(chain_trajectory(5, 12, 0.9, world));
    Rng ref(42);
    for (int round = 0; round < 3; ++round) {
      std::vector<SamplePosition> positions(16);
      for (SamplePosition& p : positions) {
        std::uint64_t u = ref.below(static_cast<std::uint64_t>(buffer.num_steps()));
        std::size_t i = 0;
        while (u >= buffer.trajectory(i).steps()) u -= buffer.trajectory(i++).steps();
        p = {i, static_cast<std::size_t>(u)};
      }
      const Batch expected = buffer.make_batch(positions, ref);
      const Batch got = buffer.sample(16);
      BOOST_TEST((got.observations == expected.observations));
      BOOST_TEST((got.actions == expected.actions));
      BOOST_TEST((got.target_values == expected.target_values));
      BOOST_TEST((got.target_rewards == expected.target_rewards));
      for (std::size_t k = 0; k < got.target_policies.size(); ++k)
        BOOST_TEST((got.target_policies[k] == expected.target_policies[k]));
      BOOST_TEST((got.weights.array() == 1.0).all());
      for (std::size_t b = 0; b < 16; ++b) {
        BOOST_TEST(got.positions[b].trajectory == positions[b].trajectory);
        BOOST_TEST(got.positions[b].step == positions[b].step);
      }
    }
  }
}

BOOST_AUTO_TEST_CASE(prioritised_frequencies_follow_p_to_the_alpha) {
  const double alpha = 0.7;
  ReplayBuffer buffer(1, 2, {.unroll_steps = 1, .priority_alpha = alpha}, 9);
  buffer.add(hand_trajectory(true));
  buffer.add(hand_trajectory(false));
  const std::vector<double> p0 = {1.0, 2.0, 0.5, 4.0};
  const std::vector<double> p1 = {3.0, 0.25, 1.0, 8.0};
  buffer.set_priorities(0, p0);
  buffer.set_priorities(1, p1);
  double total = 0.0;
  for (double p : p0) total += std::pow(p, alpha);
  for (double p : p1) total += std::pow(p, alpha);
  std::vector<double> counts(8, 0.0);
  const int batches = 400, size = 100;
  for (int i = 0; i < batches; ++i) {
    const Batch b = buffer.sample(size);
    for (const SamplePosition& q : b.positions) counts[q.trajectory * 4 + q.step] += 1.0;
  }
  // Pearson's chi-square with 7 degrees of freedom: 24.3 is its 0.999 quantile.
  const double draws = batches * size;
  double chi2 = 0.0;
  for (std::size_t i = 0; i < 8; ++i) {
    const double p = i < 4 ? p0[i] : p1[i - 4];
    const double expected = draws * std::pow(p, alpha) / total;
    BOOST_TEST(std::fabs(buffer.probability({i / 4, i % 4}) - std::pow(p, alpha) / total) < 1e-15);
    chi2 += (counts[i] - expected) * (counts[i] - expected) / expected;
  }
  BOOST_TEST_MESSAGE("prioritised sampling chi-square (7 dof): " << chi2);
  BOOST_TEST(chi2 < 24.3);
  // The rarest position (p = 0.25) is still drawn.
  BOOST_TEST(counts[5] > 0.0);
}

BOOST_AUTO_TEST_CASE(importance_weights_by_hand) {
  // alpha = 1, priorities 1, 2, 3, 4: P = p / 10, N = 4, beta = 1/2:
  // w = (4 p / 10)^(-1/2), divided by the batch's largest w (its smallest p).
  ReplayBuffer buffer(1, 2, {.unroll_steps = 1, .priority_alpha = 1.0, .priority_beta = 0.5}, 3);
  buffer.add(hand_trajectory(true));
  buffer.set_priorities(0, {1.0, 2.0, 3.0, 4.0});
  BOOST_TEST(std::fabs(buffer.probability({0, 2}) - 0.3) < 1e-15);
  const Batch b = buffer.sample(64);
  std::size_t min_step = 3;
  for (const SamplePosition& q : b.positions) min_step = std::min(min_step, q.step);
  BOOST_REQUIRE(min_step == 0u);  // p = 1 drawn (probability 1 - 0.9^64 per batch)
  // Hand values: (0.4)^-1/2 = 1.5811388300841898 is the batch maximum.
  // (0.8, 1.2, 1.6)^-1/2 = 1.118033988749895, 0.9128709291752769, 0.7905694150420949.
  const double w[4] = {1.0, 1.118033988749895 / 1.5811388300841898,
                       0.9128709291752769 / 1.5811388300841898,
                       0.7905694150420949 / 1.5811388300841898};
  for (int j = 0; j < 64; ++j) {
    const double expected = w[b.positions[std::size_t(j)].step];
    BOOST_TEST(std::fabs(b.weights(0, j) - expected) < 1e-12);
  }
  BOOST_TEST(std::fabs(w[1] - std::sqrt(0.5)) < 1e-15);  // (1 / 2)^(1/2)
  BOOST_TEST(std::fabs(w[3] - 0.5) < 1e-15);             // (1 / 4)^(1/2)
  BOOST_TEST(b.weights.maxCoeff() == 1.0);
  // beta = 0: no correction.
  ReplayBuffer flat(1, 2, {.unroll_steps = 1, .priority_alpha = 1.0, .priority_beta = 0.0}, 3);
  flat.add(hand_trajectory(true));
  flat.set_priorities(0, {1.0, 2.0, 3.0, 4.0});
  BOOST_TEST((flat.sample(16).weights.array() == 1.0).all());
}

BOOST_AUTO_TEST_CASE(priority_updates_change_sampling) {
  ReplayBuffer buffer(1, 2, {.unroll_steps = 1, .priority_alpha = 1.0}, 21);
  buffer.add(hand_trajectory(true));
  buffer.add(hand_trajectory(true));
  const auto share_of = [&](std::size_t trajectory, std::size_t step) {
    int hits = 0;
    for (int i = 0; i < 100; ++i)
      for (const SamplePosition& q : buffer.sample(100).positions)
        hits += q.trajectory == trajectory && q.step == step;
    return hits / 10000.0;
  };
  // All at the initial maximum 1: uniform, 1/8 each.
  BOOST_TEST(std::fabs(share_of(1, 3) - 0.125) < 0.015);
  // Error 13 on (1, 3): p = 13 + 1e-6 against 7 ones, P = 13 / 20.
  buffer.update_priorities({{1, 3}}, Vec::Constant(1, -13.0));
  BOOST_TEST(buffer.priorities(1)[3] == 13.0 + 1e-6);
  BOOST_TEST(std::fabs(buffer.probability({1, 3}) - (13.0 + 1e-6) / (20.0 + 1e-6)) < 1e-14);
  BOOST_TEST(std::fabs(share_of(1, 3) - 0.65) < 0.02);
  // New steps come in at the running maximum.
  buffer.add(hand_trajectory(true));
  BOOST_TEST(buffer.priorities(2)[0] == 13.0 + 1e-6);
  // A position listed twice keeps the last error; bad updates change nothing.
  buffer.update_priorities({{0, 0}, {0, 0}}, Vec{{5.0, 2.0}});
  BOOST_TEST(buffer.priorities(0)[0] == 2.0 + 1e-6);
  BOOST_CHECK_EXCEPTION(buffer.update_priorities({{0, 1}, {3, 0}}, Vec{{1.0, 1.0}}), Error,
                        [](const Error& e) { return has(e, "trajectory 3"); });
  BOOST_CHECK_EXCEPTION(buffer.update_priorities({{0, 1}}, Vec::Constant(1, std::nan(""))), Error,
                        [](const Error& e) { return has(e, "not finite"); });
  BOOST_CHECK_THROW(buffer.update_priorities({{0, 1}}, Vec{{1.0, 2.0}}), Error);
  BOOST_TEST(buffer.priorities(0)[1] == 1.0);
  BOOST_CHECK_EXCEPTION(buffer.set_priorities(0, {1.0, 0.0, 1.0, 1.0}), Error,
                        [](const Error& e) { return has(e, "priority 1"); });
  BOOST_CHECK_THROW(buffer.set_priorities(0, {1.0}), Error);
}

BOOST_AUTO_TEST_CASE(bad_replay_options_name_the_field) {
  const auto message = [](const ReplayOptions& o) {
    try {
      ReplayBuffer b(1, 2, o, 0);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  BOOST_TEST(message({.capacity_trajectories = -1}).find("capacity_trajectories = -1") !=
             std::string::npos);
  BOOST_TEST(message({.priority_alpha = 1.5}).find("priority_alpha = 1.5") != std::string::npos);
  BOOST_TEST(message({.priority_alpha = std::nan("")}).find("priority_alpha") != std::string::npos);
  BOOST_TEST(message({.priority_beta = -0.25}).find("priority_beta = -0.25") != std::string::npos);
  BOOST_TEST(message({.priority_epsilon = 0.0}).find("priority_epsilon = 0") != std::string::npos);
  BOOST_TEST(message({.priority_alpha = 1.0, .priority_beta = 0.0}).empty());
}

BOOST_AUTO_TEST_SUITE_END()
