// The MuZero trainer on tiny budgets: it runs and logs consistently, a run
// stopped at a checkpoint and resumed equals the uninterrupted run bit for
// bit (also with prioritised replay, reanalyse and a trajectory capacity),
// damaged, mismatched or other-version checkpoints are clear errors, a loaded
// checkpoint saves to the same bytes, a non-finite loss
// stops training with a status and leaves the last good checkpoint, and bad
// options name their field.
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <set>
#include <string>

#include <lookahead/dynamics/csv.hpp>
#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/hash.hpp>
#include <lookahead/dynamics/registry.hpp>
#include <lookahead/rl/muzero/config.hpp>
#include <lookahead/rl/muzero/trainer.hpp>

#include "trainer_test_support.hpp"

using namespace lookahead;
using namespace lookahead::muzero;
using namespace lookahead::muzero::test;
namespace fs = std::filesystem;

namespace {

// CartPole whose rewards become 1e300 from the `poison_from`-th reset on
// (counted across clones), so the training loss overflows.
class PoisonedCartPole final : public Environment {
 public:
  PoisonedCartPole(std::unique_ptr<Environment> inner, std::shared_ptr<int> resets, int from)
      : inner_(std::move(inner)), resets_(std::move(resets)), from_(from) {}
  Vec reset(std::uint64_t seed) override {
    poisoned_ = ++*resets_ >= from_;
    return inner_->reset(seed);
  }
  Step step(const Vec& action) override {
    Step s = inner_->step(action);
    if (poisoned_) s.reward = 1e300;
    return s;
  }
  ActionSpace action_space() const override { return inner_->action_space(); }
  int observation_dim() const override { return inner_->observation_dim(); }
  Vec observation() const override { return inner_->observation(); }
  Vec state() const override { return inner_->state(); }
  void set_state(const Vec& state) override { inner_->set_state(state); }
  std::unique_ptr<Environment> clone() const override {
    auto c = std::make_unique<PoisonedCartPole>(inner_->clone(), resets_, from_);
    c->poisoned_ = poisoned_;
    return c;
  }
  std::string name() const override { return inner_->name(); }
  int elapsed_steps() const override { return inner_->elapsed_steps(); }

 private:
  std::unique_ptr<Environment> inner_;
  std::shared_ptr<int> resets_;
  int from_;
  bool poisoned_ = false;
};

}  // namespace

BOOST_AUTO_TEST_SUITE(muzero_trainer)

BOOST_AUTO_TEST_CASE(tiny_run_trains_evaluates_and_logs) {
  const auto env = cartpole();
  TrainerOptions o = tiny_options();
  Trainer t(*env, o);
  int calls = 0;
  t.set_progress([&](const TrainerProgress& p) {
    ++calls;
    BOOST_TEST(p.row.episode == p.summary.episodes);
  });
  const TrainerSummary s = t.run();
  BOOST_TEST(trainer_status_name(s.status) == "env_step_limit");
  BOOST_TEST(s.env_steps >= 300);
  BOOST_TEST(calls == s.episodes);
  BOOST_REQUIRE_EQUAL(t.log().size(), static_cast<std::size_t>(s.episodes));
  // Env steps add up, and training keeps the ratio after every episode.
  std::int64_t steps = 0;
  int evals = 0;
  for (const LogRow& r : t.log()) {
    steps += r.episode_length;
    BOOST_TEST(r.env_steps == steps);
    BOOST_TEST(r.training_steps == static_cast<std::int64_t>(std::floor(0.5 * r.env_steps)));
    BOOST_TEST(r.episode_return == static_cast<double>(r.episode_length));  // CartPole pays 1
    if (!std::isnan(r.eval_mean_return)) ++evals;
    if (r.training_steps > 0) BOOST_TEST(std::isfinite(r.loss_total));
  }
  BOOST_TEST(evals == s.evaluations);
  BOOST_TEST(evals >= 3);  // at 100, 200, 300 steps (the first boundary past each)
  BOOST_TEST(s.training_steps == static_cast<std::int64_t>(std::floor(0.5 * s.env_steps)));
  BOOST_TEST(t.replay().num_steps() == s.env_steps);
  const CsvTable table = log_table(t.log());
  BOOST_TEST(table.rows.size() == t.log().size());
  BOOST_TEST(table.has_column("loss_value"));
  BOOST_TEST(table.has_column("eval_mean"));
}

BOOST_AUTO_TEST_CASE(resume_equals_uninterrupted_run_bit_for_bit) {
  const auto env = cartpole();
  const fs::path dir = temp_dir("resume");
  check_exact_resume(*env, tiny_options(), dir, [](const Trainer&, const Trainer&) {});
  BOOST_TEST(fs::exists(dir / "log.csv"));
  fs::remove_all(dir);
}

BOOST_AUTO_TEST_CASE(float32_searches_are_seeded_and_part_of_the_configuration) {
  // Searching in float32 gives a run of its own, the same on every run with
  // the seed; a float64 trainer refuses its checkpoint, naming the key.
  const auto env = cartpole();
  TrainerOptions o = tiny_options();
  o.search_precision = nn::Precision::Float32;
  Trainer a(*env, o), b(*env, o);
  BOOST_TEST((a.networks().search_precision() == nn::Precision::Float32));
  a.run();
  b.run();
  BOOST_TEST(
      (a.networks().all_parameters() - b.networks().all_parameters()).cwiseAbs().maxCoeff() == 0.0);
  Trainer f64(*env, tiny_options());
  f64.run();
  BOOST_TEST(
      (a.networks().all_parameters() - f64.networks().all_parameters()).cwiseAbs().maxCoeff() >
      0.0);
  const fs::path dir = temp_dir("float32");
  a.save_checkpoint(dir.string());
  const std::string mismatch = load_error(*env, tiny_options(), dir);
  BOOST_TEST(mismatch.find("agent.search_precision") != std::string::npos, mismatch);
  fs::remove_all(dir);
}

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

BOOST_AUTO_TEST_CASE(keep_best_deploys_the_best_evaluated_network) {
  // The deployed weights are those of the last evaluation at the best mean:
  // evaluated again from that evaluation's seed they score exactly that
  // mean, and the final evaluation is theirs on the held-out seed.
  const auto env = cartpole();
  TrainerOptions o = tiny_options();
  o.keep_best = true;
  o.max_env_steps = 600;
  Trainer t(*env, o);
  const TrainerSummary s = t.run();
  std::int64_t k = -1, kept_k = -1, kept_at = 0;
  double best = -1.0;
  for (const LogRow& r : t.log()) {
    if (std::isnan(r.eval_mean_return)) continue;
    ++k;
    if (r.eval_mean_return >= best) {
      best = r.eval_mean_return;
      kept_k = k;
      kept_at = r.env_steps;
    }
  }
  BOOST_REQUIRE(kept_k >= 0);
  BOOST_TEST(s.best_eval_mean_return == best);
  BOOST_REQUIRE(s.kept_at_env_steps.has_value());
  BOOST_TEST(*s.kept_at_env_steps == kept_at);
  MuZeroNetworks kept = t.networks();
  kept.set_all_parameters(t.deployed_parameters());
  const EvaluationResult again =
      evaluate(kept, *env, o.agent, o.eval_episodes, 1,
               derive_seed(o.seed, 5, static_cast<std::uint64_t>(kept_k)));
  BOOST_TEST(again.mean_return == best);
  const EvaluationResult held_out =
      evaluate(kept, *env, o.agent, o.eval_episodes, 1, derive_seed(o.seed, 9));
  BOOST_TEST(s.final_eval_mean_return == held_out.mean_return);
  BOOST_TEST(s.final_eval_std_return == held_out.std_return);
  // Training went on from the current weights, which moved past the kept ones
  // unless the last evaluation was the kept one.
  if (kept_at != s.env_steps)
    BOOST_TEST((t.deployed_parameters() - t.networks().all_parameters()).cwiseAbs().maxCoeff() >
               0.0);
  // The same options without keep_best give the same run (it only reads),
  // deploy the last weights and run no final evaluation.
  TrainerOptions off = o;
  off.keep_best = false;
  Trainer u(*env, off);
  const TrainerSummary su = u.run();
  check_same_run(t, u);
  BOOST_TEST(std::isnan(su.final_eval_mean_return));
  BOOST_TEST(!su.kept_at_env_steps.has_value());
  BOOST_TEST((u.deployed_parameters() - u.networks().all_parameters()).cwiseAbs().maxCoeff() ==
             0.0);
  // keep_best is part of the configuration; the kept weights survive a resume.
  const fs::path dir = temp_dir("keep_best");
  check_exact_resume(*env, o, dir, [](const Trainer& whole, const Trainer& resumed) {
    BOOST_TEST(
        (whole.deployed_parameters() - resumed.deployed_parameters()).cwiseAbs().maxCoeff() == 0.0);
    BOOST_TEST(whole.summary().final_eval_mean_return == resumed.summary().final_eval_mean_return);
    BOOST_TEST(*whole.summary().kept_at_env_steps == *resumed.summary().kept_at_env_steps);
  });
  const std::string mismatch = load_error(*env, off, dir);
  BOOST_TEST(mismatch.find("eval.keep_best") != std::string::npos, mismatch);
  fs::remove_all(dir);
}

BOOST_AUTO_TEST_CASE(prioritised_replay_changes_the_run) {
  // alpha > 0 must actually change what is trained on (and alpha = 0 is the default run).
  const auto env = cartpole();
  TrainerOptions o = tiny_options();
  o.max_env_steps = 150;
  Trainer plain(*env, o);
  plain.run();
  o.replay.priority_alpha = 1.0;
  Trainer prioritised(*env, o);
  prioritised.run();
  o.replay.priority_alpha = 0.0;
  o.reanalyse_fraction = 1.0;
  Trainer reanalysed(*env, o);
  reanalysed.run();
  const Vec p = plain.networks().all_parameters();
  BOOST_TEST((prioritised.networks().all_parameters() - p).norm() > 0.0);
  BOOST_TEST((reanalysed.networks().all_parameters() - p).norm() > 0.0);
  BOOST_TEST(plain.summary().reanalysed_targets == 0);
}

BOOST_AUTO_TEST_CASE(diagnostics_change_no_number_and_have_their_columns) {
  // Diagnostics only read: a run with them equals one without, bit for bit
  // (log, weights, priorities); the file beside log.csv has its columns and
  // one row every `interval` training steps.
  const auto env = cartpole();
  TrainerOptions o = tiny_options();
  o.replay.priority_alpha = 0.5;
  o.max_env_steps = 200;
  Trainer plain(*env, o);
  plain.run();
  BOOST_TEST(plain.diagnostics().empty());
  const fs::path dir = temp_dir("diagnostics");
  o.diagnostics_interval = 3;
  o.checkpoint_dir = dir.string();
  Trainer diagnosed(*env, o);
  diagnosed.run();
  check_same_run(plain, diagnosed);
  for (std::size_t i = 0; i < plain.replay().num_trajectories(); ++i)
    BOOST_TEST(plain.replay().priorities(i) == diagnosed.replay().priorities(i));
  const auto& rows = diagnosed.diagnostics();
  BOOST_TEST(static_cast<std::int64_t>(rows.size()) == diagnosed.summary().training_steps / 3);
  BOOST_REQUIRE(!rows.empty());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const DiagnosticsRow& r = rows[i];
    BOOST_TEST(r.training_step == 3 * static_cast<std::int64_t>(i + 1));
    BOOST_TEST(r.learning_rate == o.training.adam.learning_rate);
    BOOST_TEST(std::isfinite(r.loss_total));
    BOOST_TEST(r.gradient_norm > 0.0);
    BOOST_TEST(r.value_error_max >= r.value_error_mean);
    BOOST_TEST(r.root_error_mean >= 0.0);
    BOOST_TEST(r.priority_min <= r.priority_q1);
    BOOST_TEST(r.priority_q1 <= r.priority_median);
    BOOST_TEST(r.priority_median <= r.priority_q3);
    BOOST_TEST(r.priority_q3 <= r.priority_max);
    BOOST_TEST(r.priority_top10_mass > 0.0);
    BOOST_TEST(r.priority_top10_mass <= 1.0);
    BOOST_TEST(r.weight_min > 0.0);
    BOOST_TEST(r.weight_min <= 1.0);
    // Two actions: entropy in [0, log 2], the largest share in [1/2, 1].
    BOOST_TEST(r.visit_entropy >= 0.0);
    BOOST_TEST(r.visit_entropy <= std::log(2.0) + 1e-12);
    BOOST_TEST(r.visit_max_share >= 0.5);
    BOOST_TEST(r.visit_max_share <= 1.0);
  }
  const CsvTable t = read_csv((dir / "diagnostics.csv").string());
  const std::vector<std::string> header = {
      "training_step",       "env_steps",        "episode",         "learning_rate",
      "loss_total",          "loss_policy",      "loss_value",      "loss_reward",
      "gradient_norm",       "value_error_mean", "value_error_max", "root_error_mean",
      "target_mean",         "root_value_mean",  "weight_min",      "priority_min",
      "priority_q1",         "priority_median",  "priority_q3",     "priority_max",
      "priority_top10_mass", "visit_entropy",    "visit_max_share"};
  BOOST_TEST(t.header == header, boost::test_tools::per_element());
  BOOST_TEST(t.rows.size() == rows.size());
  // Off (the default) writes no file.
  const fs::path off = temp_dir("diagnostics_off");
  o.diagnostics_interval = 0;
  o.checkpoint_dir = off.string();
  Trainer(*env, o).run();
  BOOST_TEST(!fs::exists(off / "diagnostics.csv"));
  BOOST_TEST(fs::exists(off / "log.csv"));
  o.diagnostics_interval = -1;
  const std::string bad = error_of([&] { o.validate(); });
  BOOST_TEST(bad.find("diagnostics_interval = -1") != std::string::npos, bad);
  // The configuration key: read as given, refused out of range by name.
  BOOST_TEST(parse_trainer_config("", "c.toml", "cartpole").diagnostics_interval == 0);
  BOOST_TEST(parse_trainer_config("[log]\ndiagnostics_interval = 25\n", "c.toml", "cartpole")
                 .diagnostics_interval == 25);
  const std::string range = error_of(
      [] { parse_trainer_config("[log]\ndiagnostics_interval = -2\n", "c.toml", "cartpole"); });
  BOOST_TEST(range.find("diagnostics_interval") != std::string::npos, range);
  const std::string unknown =
      error_of([] { parse_trainer_config("[log]\ninterval = 2\n", "c.toml", "cartpole"); });
  BOOST_TEST(unknown.find("interval") != std::string::npos, unknown);
  fs::remove_all(dir);
  fs::remove_all(off);
}

BOOST_AUTO_TEST_CASE(damaged_and_mismatched_checkpoints_are_errors) {
  const auto env = cartpole();
  const fs::path dir = temp_dir("damaged");
  TrainerOptions o = tiny_options();
  o.max_env_steps = 100;
  o.checkpoint_dir = dir.string();
  {
    Trainer t(*env, o);
    t.run();
  }
  const fs::path file = dir / "checkpoint.bin";
  const std::string good = read_text_file(file.string());
  Trainer fresh(*env, o);
  BOOST_CHECK_NO_THROW(fresh.load_checkpoint(dir.string()));

  // A flipped byte in the middle.
  std::string flipped = good;
  flipped[flipped.size() / 2] = static_cast<char>(flipped[flipped.size() / 2] ^ 0x5a);
  write_file_atomic(file.string(), flipped);
  Trainer t1(*env, o);
  BOOST_TEST(error_of([&] { t1.load_checkpoint(dir.string()); }).find("checksum") !=
             std::string::npos);
  // Truncated.
  write_file_atomic(file.string(), good.substr(0, good.size() - 100));
  BOOST_TEST(error_of([&] { t1.load_checkpoint(dir.string()); }).find("truncated") !=
             std::string::npos);
  // Another format version (checked before the checksum).
  std::string old_version = good;
  const std::uint32_t one = 1;
  std::memcpy(old_version.data() + 8, &one, sizeof one);
  write_file_atomic(file.string(), old_version);
  const std::string version_error = error_of([&] { t1.load_checkpoint(dir.string()); });
  BOOST_TEST(version_error.find("unsupported checkpoint version 1") != std::string::npos,
             version_error);
  // Not a checkpoint.
  write_file_atomic(file.string(), std::string(200, 'x'));
  BOOST_TEST(error_of([&] { t1.load_checkpoint(dir.string()); }).find("magic") !=
             std::string::npos);
  // Another configuration: the field that differs is named.
  write_file_atomic(file.string(), good);
  TrainerOptions other = o;
  other.replay.td_steps = 7;
  Trainer t2(*env, other);
  const std::string mismatch = error_of([&] { t2.load_checkpoint(dir.string()); });
  BOOST_TEST(mismatch.find("replay.td_steps") != std::string::npos, mismatch);
  TrainerOptions seed = o;
  seed.seed = 4;
  Trainer t3(*env, seed);
  BOOST_TEST(error_of([&] { t3.load_checkpoint(dir.string()); }).find("'seed'") !=
             std::string::npos);
  // A run without the min-max floor (as every run before it was the default):
  // refused with what loads it.
  TrainerOptions plain = o;
  plain.agent.puct.min_max_range = plain.agent.gumbel.min_max_range = 0.0;
  Trainer t4(*env, plain);
  BOOST_TEST(error_of([&] { t4.load_checkpoint(dir.string()); }).find("not set here") !=
             std::string::npos);
  {
    const fs::path old_dir = temp_dir("plain_min_max");
    plain.checkpoint_dir = old_dir.string();
    Trainer before(*env, plain);
    before.run();
    Trainer now(*env, o);
    const std::string why = error_of([&] { now.load_checkpoint(old_dir.string()); });
    BOOST_TEST(why.find("'agent.min_max_range' is missing there") != std::string::npos, why);
    BOOST_TEST(why.find("min_max_range = 0") != std::string::npos, why);
    fs::remove_all(old_dir);
  }
  // A failed load leaves the trainer as it was; a good file still loads after all that.
  BOOST_TEST(t1.summary().episodes == 0);
  BOOST_CHECK_NO_THROW(t1.load_checkpoint(dir.string()));
  BOOST_TEST(t1.summary().env_steps >= 100);
  // Missing.
  BOOST_TEST(error_of([&] {
               t1.load_checkpoint((dir / "nowhere").string());
             }).find("no checkpoint") != std::string::npos);
  BOOST_TEST(!Trainer::has_checkpoint((dir / "nowhere").string()));
  // A loop of links and a device: Errors naming the file, never an exception
  // of the file system or a read without end.
  fs::remove(file);
  fs::create_symlink("loop", file);
  fs::create_symlink("checkpoint.bin", dir / "loop");
  BOOST_TEST(Trainer::has_checkpoint(dir.string()));
  const std::string loop = error_of([&] { t1.load_checkpoint(dir.string()); });
  BOOST_TEST(loop.find("symbolic links") != std::string::npos, loop);
  BOOST_TEST(loop.find("checkpoint.bin") != std::string::npos, loop);
  const std::string save = error_of([&] { t1.save_checkpoint(dir.string()); });
  BOOST_TEST(save.find("loop of symbolic links") != std::string::npos, save);
  fs::remove(file);
  fs::create_symlink("/dev/zero", file);
  BOOST_TEST(error_of([&] { t1.load_checkpoint(dir.string()); }).find("not a regular file") !=
             std::string::npos);
  fs::remove_all(dir);
}

BOOST_AUTO_TEST_CASE(a_version_2_checkpoint_loads_exactly) {
  // A version-2 file is a version-3 file without full reanalyse's cursor and
  // counter, keep_best's final evaluation and kept weights (checkpoint.cpp's
  // layout). Cut those out of a run's file (neither mechanism on, so they
  // hold 0, NaN and nothing), mark it version 2, and the loaded state must
  // save to the original version-3 bytes again.
  const auto env = cartpole();
  TrainerOptions o = tiny_options();
  o.max_env_steps = 150;
  const fs::path dir = temp_dir("version2");
  o.checkpoint_dir = dir.string();
  Trainer t(*env, o);
  t.run();
  const fs::path file = dir / "checkpoint.bin";
  const std::string v3 = read_text_file(file.string());
  // From the end: checksum 8, kept weights (u32 flag, u64 count 0) 12, the
  // log (u64 count, 13 fields of 8 per row), the next evaluation 8, then the
  // summary's tail: final mean and std 16 and the kept-at optional 12.
  const std::size_t rows = t.log().size();
  const std::size_t end = v3.size() - 8;
  const std::size_t log_start = end - 12 - (8 + rows * 13 * 8);
  const std::size_t summary_end = log_start - 8;
  const std::size_t tail_start = summary_end - 28;
  // The summary: 6 counters, the searches counter, then wall, eval, best (3 x
  // 8) and three optionals (3 x 12) before the tail; the cursor just before it.
  const std::size_t searches_at = tail_start - 36 - 24 - 8;
  const std::size_t summary_start = searches_at - 48;
  const std::size_t cursor_at = summary_start - 8;
  std::string v2 = v3.substr(0, cursor_at) + v3.substr(summary_start, searches_at - summary_start) +
                   v3.substr(searches_at + 8, tail_start - (searches_at + 8)) +
                   v3.substr(summary_end, end - 12 - summary_end);
  const std::uint32_t two = 2;
  std::memcpy(v2.data() + 8, &two, sizeof two);
  const std::uint64_t total = v2.size() + 8;
  std::memcpy(v2.data() + 12, &total, sizeof total);
  const std::uint64_t sum = fnv1a64(v2);
  v2.append(reinterpret_cast<const char*>(&sum), sizeof sum);
  write_file_atomic(file.string(), v2);
  Trainer old(*env, o);
  old.load_checkpoint(dir.string());
  BOOST_TEST(old.summary().episodes == t.summary().episodes);
  BOOST_TEST(old.summary().reanalysed_searches == 0);
  BOOST_TEST(std::isnan(old.summary().final_eval_mean_return));
  BOOST_TEST(!old.summary().kept_at_env_steps.has_value());
  BOOST_TEST(old.replay().reanalyse_cursor() == 0u);
  old.save_checkpoint(dir.string());
  BOOST_TEST((read_text_file(file.string()) == v3));
  fs::remove_all(dir);
}

BOOST_AUTO_TEST_CASE(a_loaded_checkpoint_saves_the_same_bytes) {
  // Every field written is read back: saving the loaded state reproduces the file.
  const auto env = cartpole();
  TrainerOptions o = tiny_options();
  o.max_env_steps = 150;
  o.reanalyse_fraction = 0.5;
  o.solve_threshold = 10.0;  // likely solved, so the optional fields are set too
  const fs::path first = temp_dir("resave_first");
  const fs::path second = temp_dir("resave_second");
  {
    Trainer t(*env, o);
    t.run();
    t.save_checkpoint(first.string());
  }
  Trainer back(*env, o);
  back.load_checkpoint(first.string());
  back.save_checkpoint(second.string());
  BOOST_TEST((read_text_file((first / "checkpoint.bin").string()) ==
              read_text_file((second / "checkpoint.bin").string())));
  BOOST_TEST((read_text_file((first / "log.csv").string()) ==
              read_text_file((second / "log.csv").string())));
  fs::remove_all(first);
  fs::remove_all(second);
}

BOOST_AUTO_TEST_CASE(non_finite_loss_stops_and_keeps_the_last_good_checkpoint) {
  const fs::path dir = temp_dir("nan");
  auto resets = std::make_shared<int>(0);
  EnvSpec spec;
  spec.name = "cartpole";
  const PoisonedCartPole env(make_environment(spec), resets, 4);
  TrainerOptions o = tiny_options();
  o.networks.value_support = 0;  // scalar heads: the squared error overflows to inf
  o.networks.reward_support = 0;
  o.max_env_steps = 5000;
  o.eval_interval_steps = 0;
  o.checkpoint_dir = dir.string();
  o.checkpoint_interval_episodes = 1;
  Trainer t(env, o);
  const TrainerSummary s = t.run();
  BOOST_TEST(trainer_status_name(s.status) == "non_finite_loss");
  BOOST_TEST(!s.message.empty());
  BOOST_TEST(s.episodes == 4);
  // The file on disk is from episode 3, the last one trained without overflow.
  Trainer back(env, o);
  back.load_checkpoint(dir.string());
  BOOST_TEST(back.summary().episodes == 3);
  BOOST_TEST(back.networks().all_parameters().allFinite());
  fs::remove_all(dir);
}

BOOST_AUTO_TEST_CASE(invalid_options_name_the_field) {
  const auto env = cartpole();
  TrainerOptions o = tiny_options();
  o.batch_size = 0;
  BOOST_TEST(error_of([&] { Trainer t(*env, o); }).find("batch_size") != std::string::npos);
  o = tiny_options();
  o.training_ratio = -1.0;
  BOOST_TEST(error_of([&] { Trainer t(*env, o); }).find("training_ratio") != std::string::npos);
  o = tiny_options();
  o.max_env_steps = 0;
  o.max_episodes = 0;
  BOOST_TEST(error_of([&] { Trainer t(*env, o); }).find("max_episodes") != std::string::npos);
  o = tiny_options();
  o.replay.unroll_steps = 0;
  BOOST_TEST(error_of([&] { Trainer t(*env, o); }).find("unroll_steps") != std::string::npos);
  o = tiny_options();
  o.reanalyse_fraction = 1.5;
  BOOST_TEST(error_of([&] { Trainer t(*env, o); }).find("reanalyse_fraction = 1.5") !=
             std::string::npos);
  o = tiny_options();
  o.reanalyse_search_rate = 65.0;
  BOOST_TEST(error_of([&] { Trainer t(*env, o); }).find("reanalyse_search_rate = 65") !=
             std::string::npos);
  o = tiny_options();
  o.reanalyse_simulations = -1;
  BOOST_TEST(error_of([&] { Trainer t(*env, o); }).find("reanalyse_simulations = -1") !=
             std::string::npos);
  o = tiny_options();
  o.replay.priority_beta = 2.0;
  BOOST_TEST(error_of([&] { Trainer t(*env, o); }).find("priority_beta = 2") != std::string::npos);
  o = tiny_options();
  o.replay.capacity_trajectories = -3;
  BOOST_TEST(error_of([&] { Trainer t(*env, o); }).find("capacity_trajectories = -3") !=
             std::string::npos);
  o = tiny_options();
  o.agent.puct.simulations = 0;
  BOOST_TEST(error_of([&] { Trainer t(*env, o); }).find("simulations") != std::string::npos);
  EnvSpec pendulum;
  pendulum.name = "pendulum";
  BOOST_TEST(error_of([&] {
               Trainer t(*make_environment(pendulum), tiny_options());
             }).find("discrete") != std::string::npos);
}

BOOST_AUTO_TEST_CASE(frozen_lake_and_cartpole_v0_run) {
  for (const char* name : {"frozenlake", "cartpole-v0"}) {
    BOOST_TEST_CONTEXT(name) {
      EnvSpec spec;
      spec.name = name;
      const auto env = make_environment(spec);
      TrainerOptions o = tiny_options();
      o.max_env_steps = 120;
      Trainer t(*env, o);
      const TrainerSummary s = t.run();
      BOOST_TEST(s.env_steps >= 120);
      BOOST_TEST(s.evaluations >= 1);
      BOOST_TEST(s.solve_threshold == default_solve_threshold(env->name()));
    }
  }
}

BOOST_AUTO_TEST_CASE(the_lakes_default_to_their_discount_and_min_max_floor) {
  for (const char* name : {"frozenlake", "frozenlake8x8"}) {
    BOOST_TEST_CONTEXT(name) {
      const TrainerOptions o = parse_trainer_config("", "c.toml", name);
      BOOST_TEST(o.replay.discount == kFrozenLakeDiscount);
      BOOST_TEST(o.agent.puct.discount == kFrozenLakeDiscount);
      BOOST_TEST(o.agent.gumbel.discount == kFrozenLakeDiscount);
      BOOST_TEST(o.agent.depth.discount == kFrozenLakeDiscount);
      BOOST_TEST(o.agent.puct.min_max_range == kFrozenLakeMinMaxRange);
      BOOST_TEST(o.agent.gumbel.min_max_range == kFrozenLakeMinMaxRange);
      // A key given is used as given.
      const TrainerOptions p = parse_trainer_config(
          "[agent]\nmin_max_range = 0\n[replay]\ndiscount = 0.99\n", "c.toml", name);
      BOOST_TEST(p.agent.puct.min_max_range == 0.0);
      BOOST_TEST(p.agent.gumbel.min_max_range == 0.0);
      BOOST_TEST(p.agent.puct.discount == 0.99);
    }
  }
  // The slippery lakes: the registry's lake with slippery set, the same defaults.
  const EnvSpec spec = muzero_environment_spec("frozenlake8x8-slippery");
  BOOST_TEST(spec.name == "frozenlake8x8");
  BOOST_TEST(spec.slippery);
  BOOST_TEST(spec.one_hot);
  BOOST_TEST(!muzero_environment_spec("frozenlake").slippery);
  BOOST_TEST(parse_trainer_config("", "c.toml", "frozenlake-slippery").replay.discount ==
             kFrozenLakeDiscount);
  // "right" from the start square: always square 1 on the plain lake, also
  // square 8 (down) or 0 (up, into the wall) on the slippery one.
  for (const char* name : {"frozenlake8x8", "frozenlake8x8-slippery"}) {
    const auto env = make_muzero_environment(name);
    std::set<int> next;
    for (std::uint64_t seed = 0; seed < 40; ++seed) {
      env->reset(seed);
      const Vec o = env->step(Vec::Constant(1, 2.0)).observation;
      Eigen::Index at = 0;
      o.maxCoeff(&at);
      next.insert(static_cast<int>(at));
    }
    BOOST_TEST(next.size() == (std::string(name).ends_with("slippery") ? 3u : 1u), name);
  }
  BOOST_TEST(error_of([] { muzero_environment_spec("frozenlake4x4"); }).find("valid:") !=
             std::string::npos);
  const TrainerOptions c = parse_trainer_config("", "c.toml", "cartpole");
  BOOST_TEST(c.replay.discount == 0.997);
  BOOST_TEST(c.agent.puct.min_max_range == 1.0);
  const std::string e =
      error_of([] { parse_trainer_config("[agent]\nmin_max_range = -1\n", "c.toml", "cartpole"); });
  BOOST_TEST(e.find("min_max_range") != std::string::npos, e);
  BOOST_TEST(e.find("-1") != std::string::npos, e);
}

BOOST_AUTO_TEST_CASE(evaluate_is_greedy_and_seeded) {
  const auto env = cartpole();
  TrainerOptions o = tiny_options();
  Trainer t(*env, o);
  const EvaluationResult a = evaluate(t.networks(), *env, o.agent, 3, 1, 17);
  const EvaluationResult b = evaluate(t.networks(), *env, o.agent, 3, 1, 17);
  BOOST_REQUIRE_EQUAL(a.returns.size(), 3u);
  BOOST_TEST(a.returns == b.returns, boost::test_tools::per_element());
  BOOST_TEST(a.mean_return == (a.returns[0] + a.returns[1] + a.returns[2]) / 3.0);
  BOOST_CHECK_THROW(evaluate(t.networks(), *env, o.agent, 0, 1, 17), Error);
}

BOOST_AUTO_TEST_CASE(learner_state_round_trips_and_checks_sizes) {
  const auto env = cartpole();
  Trainer t(*env, tiny_options());
  MuZeroNetworks net = t.networks();
  Learner learner(net, TrainingOptions{});
  LearnerState s = learner.state();
  BOOST_TEST(s.steps == 0);
  s.dynamics.m.resize(3);
  const std::string e = error_of([&] { learner.set_state(s); });
  BOOST_TEST(e.find("dynamics") != std::string::npos, e);
  BOOST_TEST(e.find("m has 3 entries") != std::string::npos, e);
  // A good state round-trips through nn::Adam.
  const auto batch_env = cartpole();
  TrainerOptions o = tiny_options();
  o.max_env_steps = 60;
  Trainer trained(*batch_env, o);
  trained.run();
  MuZeroNetworks net2 = trained.networks();
  Learner other(net2, TrainingOptions{});
  LearnerState good = other.state();
  good.steps = 5;
  good.prediction.t = 5;
  good.prediction.m.setConstant(0.25);
  other.set_state(good);
  BOOST_TEST(other.steps() == 5);
  BOOST_TEST(other.state().prediction.t == 5);
  BOOST_TEST(other.state().prediction.m(0) == 0.25);
}

BOOST_AUTO_TEST_SUITE_END()
