// The MuZero trainer on tiny budgets: it runs and logs consistently, a run
// stopped at a checkpoint and resumed equals the uninterrupted run bit for
// bit, the kept network, diagnostics and the lakes' defaults, and bad options
// name their field (checkpoint errors: test_checkpoint.cpp; reanalyse and
// resumes with priorities and a trajectory capacity: test_reanalyse.cpp).
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <filesystem>
#include <set>
#include <string>

#include <lookahead/dynamics/csv.hpp>
#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/registry.hpp>
#include <lookahead/rl/muzero/config.hpp>
#include <lookahead/rl/muzero/trainer.hpp>

#include "trainer_test_support.hpp"

using namespace lookahead;
using namespace lookahead::muzero;
using namespace lookahead::muzero::test;
namespace fs = std::filesystem;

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

BOOST_AUTO_TEST_CASE(the_consistency_term_trains_and_is_part_of_the_configuration) {
  // [train] consistency_loss_weight reaches the learner: the run differs from
  // the default one, it resumes exactly, and
  // a trainer without it refuses its checkpoint, naming the key.
  const auto env = cartpole();
  TrainerOptions o = tiny_options();
  o.max_env_steps = 150;
  const TrainerOptions parsed =
      parse_trainer_config("[train]\nconsistency_loss_weight = 2.5\n", "c.toml", "cartpole");
  BOOST_TEST(parsed.training.consistency_loss_weight == 2.5);
  BOOST_TEST(parse_trainer_config("", "c.toml", "cartpole").training.consistency_loss_weight ==
             0.0);
  const std::string range = error_of([] {
    parse_trainer_config("[train]\nconsistency_loss_weight = -1\n", "c.toml", "cartpole");
  });
  BOOST_TEST(range.find("train.consistency_loss_weight") != std::string::npos, range);
  Trainer plain(*env, o);
  plain.run();
  TrainerOptions with = o;
  with.training.consistency_loss_weight = 2.5;
  Trainer consistent(*env, with);
  consistent.run();
  BOOST_TEST((consistent.networks().all_parameters() - plain.networks().all_parameters()).norm() >
             0.0);
  const fs::path dir = temp_dir("consistency");
  check_exact_resume(*env, with, dir, [](const Trainer&, const Trainer&) {});
  const std::string mismatch = load_error(*env, o, dir);
  BOOST_TEST(mismatch.find("train.consistency_loss_weight") != std::string::npos, mismatch);
  fs::remove_all(dir);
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
    BOOST_TEST(r.loss_chance == 0.0);  // a deterministic model
    BOOST_TEST(std::isnan(r.code_perplexity));
  }
  const CsvTable t = read_csv((dir / "diagnostics.csv").string());
  const std::vector<std::string> header = {
      "training_step",       "env_steps",        "episode",         "learning_rate",
      "loss_total",          "loss_policy",      "loss_value",      "loss_reward",
      "gradient_norm",       "value_error_mean", "value_error_max", "root_error_mean",
      "target_mean",         "root_value_mean",  "weight_min",      "priority_min",
      "priority_q1",         "priority_median",  "priority_q3",     "priority_max",
      "priority_top10_mass", "visit_entropy",    "visit_max_share", "loss_afterstate_value",
      "loss_chance",         "loss_commitment",  "code_perplexity"};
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
  BOOST_TEST(c.keep_best);  // the kept network is deployed unless keep_best = false
  BOOST_TEST(!parse_trainer_config("[eval]\nkeep_best = false\n", "c.toml", "cartpole").keep_best);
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
