#include "homework.hpp"

namespace lookahead::lab {

muzero::TemperatureSchedule homework_temperature_schedule() {
  muzero::TemperatureSchedule s;
  s.by = muzero::TemperatureSchedule::By::Episode;
  s.initial = 1.0;
  s.steps = {{250, 0.75}, {300, 0.65}, {350, 0.55}, {400, 0.3}, {450, 0.25}};
  return s;
}

muzero::TrainerOptions homework_trainer_options() {
  muzero::TrainerOptions o;
  o.agent.puct.simulations = 40;
  o.replay.unroll_steps = 7;
  o.replay.td_steps = 15;
  o.replay.discount = 0.99;
  o.agent.puct.discount = o.agent.gumbel.discount = o.agent.depth.discount = 0.99;
  // The homework's search normalises by plain min-max (no floor).
  o.agent.puct.min_max_range = o.agent.gumbel.min_max_range = 0.0;
  o.temperature = homework_temperature_schedule();
  // The short n = 15 bootstraps from stored root values that go stale:
  // reanalyse every target with the latest network (docs/rl.md).
  o.reanalyse_fraction = 1.0;
  o.replay.priority_alpha = 0.0;  // uniform replay, as measured (docs/rl.md)
  o.max_env_steps = 0;
  o.max_episodes = 100;
  o.solve_threshold = 200.0;
  return o;
}

}  // namespace lookahead::lab
