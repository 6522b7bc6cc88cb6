// Reanalyse on tiny budgets: value targets rebootstrapped by the network
// (reanalyse_fraction, the target network) and full reanalyse's searches;
// each resumes bit for bit and is part of the configuration.
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <filesystem>
#include <string>

#include <lookahead/rl/muzero/config.hpp>
#include <lookahead/rl/muzero/trainer.hpp>

#include "trainer_test_support.hpp"

using namespace lookahead;
using namespace lookahead::muzero;
using namespace lookahead::muzero::test;
namespace fs = std::filesystem;

BOOST_AUTO_TEST_SUITE(muzero_reanalyse)

BOOST_AUTO_TEST_CASE(resume_with_priorities_and_reanalyse_is_exact) {
  const auto env = cartpole();
  const fs::path dir = temp_dir("resume_per");
  TrainerOptions o = tiny_options();
  o.replay.priority_alpha = 0.8;
  o.replay.priority_beta = 0.6;
  o.replay.capacity_trajectories = 12;  // drops trajectories (and their priorities) on the way
  o.reanalyse_fraction = 0.5;
  check_exact_resume(*env, o, dir, [](const Trainer& whole, const Trainer& resumed) {
    // The new paths ran: priorities moved off the initial 1, targets were
    // reanalysed, old trajectories were dropped.
    BOOST_TEST(whole.replay().max_priority() > 1.0);
    BOOST_TEST(whole.summary().reanalysed_targets > 0);
    BOOST_TEST(whole.replay().num_trajectories() == 12u);
    BOOST_TEST(whole.summary().episodes > 12);
    BOOST_TEST(resumed.replay().max_priority() == whole.replay().max_priority());
    BOOST_REQUIRE_EQUAL(resumed.replay().num_trajectories(), whole.replay().num_trajectories());
    for (std::size_t i = 0; i < whole.replay().num_trajectories(); ++i)
      BOOST_TEST(resumed.replay().priorities(i) == whole.replay().priorities(i),
                 boost::test_tools::per_element());
  });

  // The options are part of the configuration: another alpha is named.
  TrainerOptions other = o;
  other.checkpoint_dir = dir.string();
  other.replay.priority_alpha = 0.5;
  const std::string mismatch = load_error(*env, other, dir);
  BOOST_TEST(mismatch.find("replay.priority_alpha") != std::string::npos, mismatch);
  fs::remove_all(dir);
}

BOOST_AUTO_TEST_CASE(full_reanalyse_stores_a_fresh_greedy_search) {
  // One round of 20 episodes with training held off (warm-up past the
  // budget): the network never changes and the round's single reanalyse
  // searches the first half of the stored steps, position i by an agent
  // seeded derive_seed(derive_seed(seed, 8, 0), 0, i). So each refreshed
  // position must hold exactly what such a greedy search of that network
  // finds there; the others keep self-play's noisy 6-simulation search.
  const auto env = cartpole();
  TrainerOptions o = tiny_options();
  o.warmup_steps = 1'000'000;
  o.eval_interval_steps = 0;
  o.max_env_steps = 0;
  o.max_episodes = 20;
  o.episodes_per_round = 20;
  o.reanalyse_search_rate = 0.5;
  o.reanalyse_simulations = 9;
  Trainer t(*env, o);
  const TrainerSummary s = t.run();
  BOOST_TEST(s.training_steps == 0);
  BOOST_TEST(s.reanalysed_searches == static_cast<std::int64_t>(std::floor(0.5 * s.env_steps)));
  AgentOptions greedy = o.agent;
  greedy.puct.simulations = 9;
  Agent agent(greedy);
  const ReplayBuffer& replay = t.replay();
  const std::size_t refreshed = replay.reanalyse_cursor();
  BOOST_REQUIRE(refreshed == static_cast<std::size_t>(s.reanalysed_searches));
  const std::uint64_t base = derive_seed(o.seed, 8, 0);
  std::size_t flat = 0, same = 0, checked = 0;
  for (std::size_t i = 0; i < replay.num_trajectories(); ++i) {
    const Trajectory& tr = replay.trajectory(i);
    BOOST_TEST(tr.terminated);  // no o_T searched in between
    for (std::size_t step = 0; step < tr.steps(); ++step, ++flat) {
      agent.begin_episode(derive_seed(base, 0, flat));
      const Decision d = agent.act(t.networks(), stack_observations(tr, step, 1), 0.0);
      const bool fresh = std::abs(d.root_value - tr.root_values[step]) < 1e-9 &&
                         (d.policy - tr.policies[step]).cwiseAbs().maxCoeff() < 1e-12;
      if (flat < refreshed) {
        BOOST_TEST(fresh, "refreshed position " << flat << ": " << d.root_value << " vs "
                                                << tr.root_values[step] << ", policy "
                                                << d.policy.transpose() << " vs "
                                                << tr.policies[step].transpose());
        ++checked;
      } else {
        same += fresh;
      }
    }
  }
  BOOST_TEST(checked == refreshed);
  // Self-play searched with root noise and 6 simulations: few coincide.
  BOOST_TEST(same < (flat - refreshed) / 4);

  // The rate and simulations are part of the configuration.
  const fs::path dir = temp_dir("reanalyse_search");
  t.save_checkpoint(dir.string());
  TrainerOptions other = o;
  other.reanalyse_simulations = 10;
  const std::string mismatch = load_error(*env, other, dir);
  BOOST_TEST(mismatch.find("replay.reanalyse_simulations") != std::string::npos, mismatch);
  other.reanalyse_search_rate = 0.0;
  const std::string off = load_error(*env, other, dir);
  BOOST_TEST(off.find("replay.reanalyse_search_rate") != std::string::npos, off);
  fs::remove_all(dir);
}

BOOST_AUTO_TEST_CASE(resume_with_full_reanalyse_is_exact) {
  const auto env = cartpole();
  const fs::path dir = temp_dir("resume_reanalyse_search");
  TrainerOptions o = tiny_options();
  o.replay.priority_alpha = 0.5;
  o.replay.capacity_trajectories = 12;  // drops trajectories under the cursor
  o.reanalyse_search_rate = 1.5;        // more than one pass over the buffer
  check_exact_resume(*env, o, dir, [](const Trainer& whole, const Trainer& resumed) {
    BOOST_TEST(whole.summary().reanalysed_searches ==
               static_cast<std::int64_t>(std::floor(1.5 * whole.summary().env_steps)));
    BOOST_REQUIRE_EQUAL(resumed.replay().num_trajectories(), whole.replay().num_trajectories());
    for (std::size_t i = 0; i < whole.replay().num_trajectories(); ++i) {
      BOOST_TEST(
          resumed.replay().trajectory(i).root_values == whole.replay().trajectory(i).root_values,
          boost::test_tools::per_element());
      BOOST_TEST(resumed.replay().trajectory(i).final_value ==
                 whole.replay().trajectory(i).final_value);
    }
  });
  // Full reanalyse changes the run (against the same options without it).
  TrainerOptions plain = o;
  plain.reanalyse_search_rate = 0.0;
  plain.max_env_steps = 600;
  o.max_env_steps = 600;
  Trainer a(*env, o), b(*env, plain);
  a.run();
  b.run();
  BOOST_TEST((a.networks().all_parameters() - b.networks().all_parameters()).cwiseAbs().maxCoeff() >
             0.0);
  fs::remove_all(dir);
}

BOOST_AUTO_TEST_CASE(a_target_network_bootstraps_the_reanalysed_targets) {
  // [replay] target_network_interval: the reanalysed value targets bootstrap
  // from a copy refreshed every N training steps. N = 1 is the current
  // network exactly; N = 7 gives a run of its own that resumes exactly (its
  // copy is in the checkpoint), and a trainer without it
  // refuses its checkpoint, naming the key.
  const auto env = cartpole();
  TrainerOptions o = tiny_options();
  o.max_env_steps = 150;
  o.reanalyse_fraction = 1.0;
  Trainer current(*env, o);
  current.run();
  TrainerOptions every = o;
  every.target_network_interval = 1;
  Trainer copied(*env, every);
  copied.run();
  BOOST_TEST((copied.networks().all_parameters() - current.networks().all_parameters()).norm() ==
             0.0);
  BOOST_TEST(copied.summary().reanalysed_targets == current.summary().reanalysed_targets);
  TrainerOptions lagged = o;
  lagged.target_network_interval = 7;
  Trainer target(*env, lagged);
  target.run();
  BOOST_TEST((target.networks().all_parameters() - current.networks().all_parameters()).norm() >
             0.0);
  const fs::path dir = temp_dir("target_network");
  check_exact_resume(*env, lagged, dir, [](const Trainer&, const Trainer&) {});
  const std::string mismatch = load_error(*env, o, dir);
  BOOST_TEST(mismatch.find("replay.target_network_interval") != std::string::npos, mismatch);
  fs::remove_all(dir);

  // Configuration: read as given, refused out of range or without reanalyse.
  BOOST_TEST(parse_trainer_config("[replay]\nreanalyse_fraction = 0.5\ntarget_network_interval = "
                                  "200\n",
                                  "c.toml", "cartpole")
                 .target_network_interval == 200);
  const std::string range = error_of([] {
    parse_trainer_config("[replay]\nreanalyse_fraction = 1\ntarget_network_interval = -3\n",
                         "c.toml", "cartpole");
  });
  BOOST_TEST(range.find("replay.target_network_interval") != std::string::npos, range);
  TrainerOptions alone = tiny_options();
  alone.target_network_interval = 50;
  const std::string needs = error_of([&] { Trainer t(*env, alone); });
  BOOST_TEST(
      needs.find("target_network_interval = 50 needs reanalyse_fraction > 0") != std::string::npos,
      needs);
}

BOOST_AUTO_TEST_SUITE_END()
