// MuZero learns CartPole-v1 for real. What it checks: with the default
// configuration (TrainerOptions{}) and seed 1, the greedy evaluation over 20
// episodes reaches a mean return of at least 200 within 5,000 environment
// steps, and the log's evaluation returns rise from the first evaluation to
// the best one. Tens of seconds in Release: labelled slow.
#include <boost/test/unit_test.hpp>

#include <cmath>

#include <lookahead/dynamics/registry.hpp>
#include <lookahead/rl/muzero/trainer.hpp>

using namespace lookahead;
using namespace lookahead::muzero;

BOOST_AUTO_TEST_CASE(default_config_learns_cartpole_v1) {
  EnvSpec spec;
  spec.name = "cartpole";
  const auto env = make_environment(spec);
  TrainerOptions o;
  o.seed = 1;
  o.max_env_steps = 5000;
  o.solve_threshold = 200.0;
  o.stop_when_solved = true;
  Trainer trainer(*env, o);
  const TrainerSummary s = trainer.run();
  double first = std::nan("");
  for (const LogRow& r : trainer.log())
    if (!std::isnan(r.eval_mean_return) && std::isnan(first)) first = r.eval_mean_return;
  BOOST_TEST_MESSAGE("first evaluation " << first << ", best " << s.best_eval_mean_return
                                         << ", eval >= 200 at " << s.env_steps_to_solve.value_or(-1)
                                         << " env steps");
  BOOST_TEST(s.env_steps_to_solve.has_value());
  BOOST_TEST(s.best_eval_mean_return >= 200.0);
  BOOST_TEST(s.best_eval_mean_return > first);
}
