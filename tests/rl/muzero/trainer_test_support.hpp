#pragma once
// The MuZero trainer tests' shared pieces (test_trainer.cpp,
// test_checkpoint.cpp, test_selfplay.cpp): a tiny CartPole configuration,
// temporary directories, error text, and the
// checks that two runs are one and that a resumed run is the uninterrupted one.
#include <boost/test/unit_test.hpp>

#include <filesystem>
#include <functional>
#include <memory>
#include <string>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/registry.hpp>
#include <lookahead/rl/muzero/trainer.hpp>

namespace lookahead::muzero::test {

namespace fs = std::filesystem;

inline std::unique_ptr<Environment> cartpole() {
  EnvSpec spec;
  spec.name = "cartpole";
  return make_environment(spec);
}

// Small and fast: a few hundred steps of CartPole in well under a second.
inline TrainerOptions tiny_options() {
  TrainerOptions o;
  o.networks.latent_size = 8;
  o.networks.representation_hidden = {16};
  o.networks.dynamics_hidden = {16};
  o.networks.prediction_hidden = {16};
  o.networks.value_support = 5;
  o.networks.reward_support = 2;
  o.replay.unroll_steps = 3;
  o.replay.td_steps = 5;
  o.agent.puct.simulations = 6;
  o.batch_size = 8;
  o.training_ratio = 0.5;
  o.max_env_steps = 300;
  o.eval_interval_steps = 100;
  o.eval_episodes = 2;
  o.seed = 3;
  return o;
}

inline fs::path temp_dir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("lookahead_test_muzero_" + name);
  fs::remove_all(p);
  return p;
}

inline std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

// The error of loading the checkpoint in `dir` into a trainer with `options`.
inline std::string load_error(const Environment& env, const TrainerOptions& options,
                              const fs::path& dir) {
  Trainer t(env, options);
  return error_of([&] { t.load_checkpoint(dir.string()); });
}

inline bool same_row(const LogRow& a, const LogRow& b) {
  const auto same = [](double x, double y) { return (std::isnan(x) && std::isnan(y)) || x == y; };
  return a.episode == b.episode && a.env_steps == b.env_steps &&
         a.training_steps == b.training_steps && a.episode_length == b.episode_length &&
         same(a.episode_return, b.episode_return) && same(a.temperature, b.temperature) &&
         same(a.loss_total, b.loss_total) && same(a.loss_policy, b.loss_policy) &&
         same(a.loss_value, b.loss_value) && same(a.loss_reward, b.loss_reward) &&
         same(a.eval_mean_return, b.eval_mean_return);
}

// Two runs that must be one: the same log, row by row, and the same weights.
inline void check_same_run(const Trainer& a, const Trainer& b) {
  BOOST_REQUIRE_EQUAL(a.log().size(), b.log().size());
  for (std::size_t i = 0; i < b.log().size(); ++i)
    BOOST_TEST(same_row(a.log()[i], b.log()[i]), "log row " << i);
  BOOST_TEST(
      (a.networks().all_parameters() - b.networks().all_parameters()).cwiseAbs().maxCoeff() == 0.0);
}

// Runs `o` to 600 env steps in one go, and again as 250 steps checkpointed
// to `dir` and resumed to 600; checks that both agree exactly (counters, log,
// parameters, replay) and hands both trainers to `more` for further checks.
inline void check_exact_resume(Environment& env, TrainerOptions o, const fs::path& dir,
                               const std::function<void(const Trainer&, const Trainer&)>& more) {
  o.max_env_steps = 600;
  Trainer whole(env, o);
  whole.run();

  TrainerOptions first = o;
  first.max_env_steps = 250;
  first.checkpoint_dir = dir.string();
  {
    Trainer part(env, first);
    part.run();
    BOOST_TEST(part.summary().env_steps < whole.summary().env_steps);
  }
  Trainer resumed(env, first);
  resumed.load_checkpoint(dir.string());
  resumed.set_budget(600, 0, 0.0);
  resumed.run();

  BOOST_TEST(resumed.summary().env_steps == whole.summary().env_steps);
  BOOST_TEST(resumed.summary().episodes == whole.summary().episodes);
  BOOST_TEST(resumed.summary().training_steps == whole.summary().training_steps);
  BOOST_TEST(resumed.summary().evaluations == whole.summary().evaluations);
  BOOST_TEST(resumed.summary().reanalysed_targets == whole.summary().reanalysed_targets);
  BOOST_TEST(resumed.summary().reanalysed_searches == whole.summary().reanalysed_searches);
  BOOST_TEST(resumed.replay().reanalyse_cursor() == whole.replay().reanalyse_cursor());
  check_same_run(resumed, whole);
  BOOST_TEST(resumed.replay().num_steps() == whole.replay().num_steps());
  more(whole, resumed);
}

}  // namespace lookahead::muzero::test
