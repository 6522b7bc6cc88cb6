#pragma once
// The homework's MuZero settings, as presets over the library's neutral
// defaults. examples/configs/muzero_cartpole_v0_homework.toml writes the same
// settings as a config file for `lookahead muzero train`.

#include <lookahead/rl/muzero/agent.hpp>
#include <lookahead/rl/muzero/trainer.hpp>

namespace lookahead::lab {

/// The homework's temperature schedule: 1.0 until episode 250, then 0.75,
/// 0.65, 0.55, 0.3 and 0.25 every 50 episodes (from 250, 300, 350, 400, 450).
muzero::TemperatureSchedule homework_temperature_schedule();

/// The homework's CartPole-v0 settings: 40 simulations, K = 7, n = 15,
/// gamma = 0.99, the homework's temperature schedule, at most 100 episodes,
/// solved at 200; every value target reanalysed and uniform replay.
muzero::TrainerOptions homework_trainer_options();

}  // namespace lookahead::lab
