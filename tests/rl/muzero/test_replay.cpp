// The replay buffer: n-step targets worked by hand (termination, truncation,
// padding), batches at given positions, frame stacking, capacity, seeded
// sampling and malformed trajectories.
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

BOOST_AUTO_TEST_SUITE_END()
