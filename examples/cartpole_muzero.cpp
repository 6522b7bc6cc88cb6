// MuZero on CartPole-v1: learn a model and a policy from self-play with pUCT
// search over the learned model, then evaluate the greedy agent.
//
//   cartpole_muzero [env_steps [seed]]     (defaults: 10000 steps, seed 1)
//
// Prints one line per evaluation during training and the returns of 20
// greedy evaluation episodes at the end, then "learned to balance" only when
// their mean is at least 200 steps; exits 1 when it is below. Random actions
// keep the pole up for about 20 steps and CartPole-v1 counts 475 as solved;
// 200 is in between, within reach of a short run (seed 101 scores 500 after
// 1,593 env steps).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/registry.hpp>
#include <lookahead/rl/muzero/trainer.hpp>

int main(int argc, char** argv) {
  using namespace lookahead;
  try {
    muzero::TrainerOptions options;  // the default CartPole configuration
    options.max_env_steps = argc > 1 ? std::stoll(argv[1]) : 10000;
    options.seed = argc > 2 ? std::stoull(argv[2]) : 1;
    options.stop_when_solved = true;
    EnvSpec spec;
    spec.name = "cartpole";
    const auto env = make_environment(spec);
    muzero::Trainer trainer(*env, options);
    trainer.set_progress([](const muzero::TrainerProgress& p) {
      if (!std::isnan(p.row.eval_mean_return))
        std::printf("env steps %6lld  episodes %4lld  training steps %6lld  %6.1f s  eval %.1f\n",
                    static_cast<long long>(p.row.env_steps), static_cast<long long>(p.row.episode),
                    static_cast<long long>(p.row.training_steps), p.row.wall_seconds,
                    p.row.eval_mean_return);
    });
    const muzero::TrainerSummary s = trainer.run();
    std::printf("stopped: %s after %lld env steps, %.1f s\n",
                muzero::trainer_status_name(s.status).c_str(), static_cast<long long>(s.env_steps),
                s.wall_seconds);
    const muzero::EvaluationResult e =
        muzero::evaluate(trainer.networks(), *env, options.agent, 20, options.replay.stack_frames,
                         options.seed + 1000);
    std::printf("greedy returns:");
    for (double r : e.returns) std::printf(" %.0f", r);
    std::printf("\nmean return %.1f\n", e.mean_return);
    constexpr double kBalanced = 200.0;
    if (!(e.mean_return >= kBalanced)) {
      std::printf("greedy mean return below %.0f: not learned yet\n", kBalanced);
      return 1;
    }
    std::printf("greedy mean return at least %.0f: learned to balance\n", kBalanced);
    return 0;
  } catch (const Error& e) {
    std::fprintf(stderr, "cartpole_muzero: %s\n", e.what());
    return 2;
  }
}
