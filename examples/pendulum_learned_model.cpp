// MPC without the model: collect random-torque transitions from the
// Pendulum-v1 plant, fit a model by Ceres least squares, and swing the plant
// up with iLQR MPC planning on the fitted model.
//
//   pendulum_learned_model [EPISODES]   (default 10 episodes of 200 steps)
//
// Two models: the Gym step with its physical parameters g and l fitted
// (starting far off, at g = 5, l = 2), and a generic quadratic feature model
// (FeatureDynamics). Prints each fit, its prediction error on a held-out
// episode, and the closed-loop total reward next to MPC on the true model;
// exits 1 when the learned-feature MPC does not hold the pendulum up.
#include <iostream>
#include <memory>
#include <optional>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/pendulum.hpp>
#include <lookahead/mpc/learned_model.hpp>
#include <lookahead/solvers/box_ilqr.hpp>

#include "swingup.hpp"

namespace {

using namespace lookahead;

// iLQR MPC (T = 10, 10 iterations per step) with `model` inside, on a fresh
// Pendulum-v1 plant from hanging down.
EpisodeMetrics swing_up(std::shared_ptr<const DiscreteDynamics> model) {
  BoxIlqrOptions options;
  options.lqr_iter = 10;  // iterations per control step
  return example::swing_up(example::swingup_problem(std::move(model), 10),
                           std::make_unique<BoxIlqr>(options));
}

}  // namespace

int main(int argc, char** argv) {
  const std::optional<int> arg =
      example::int_argument(argc, argv, "pendulum_learned_model", "episodes", 10, 2);
  if (!arg) return 2;
  const int episodes = *arg;
  try {
    // Data: uniform random torques on the plant; the last episode is held out.
    TimeLimit plant(std::make_unique<PendulumEnv>(), 200);
    const std::vector<Transition> data = collect_random_transitions(plant, episodes, 200, 1000);
    std::vector<Transition> train, test;
    for (const Transition& t : data) (t.episode + 1 < episodes ? train : test).push_back(t);

    PendulumParams guess;
    guess.g = 5.0;
    guess.l = 2.0;
    const PendulumFit params = fit_pendulum_parameters(train, guess);
    const auto param_model = std::make_shared<GymPendulumDynamics>(params.params);
    const FeatureFit features = fit_feature_model(train, 0.05, 8.0);
    const PredictionError pe = prediction_error(*param_model, test, 20);
    const PredictionError fe = prediction_error(*features.model, test, 20);
    std::cout << "data: " << train.size() << " training transitions, " << test.size()
              << " held out\n"
              << "physical fit: g = " << params.params.g << ", l = " << params.params.l
              << "; one-step RMSE " << pe.one_step_rmse << ", 20-step RMSE " << pe.multi_step_rmse
              << "\n"
              << "feature fit: " << FeatureDynamics::kFeatures << " weights; one-step RMSE "
              << fe.one_step_rmse << ", 20-step RMSE " << fe.multi_step_rmse << "\n";

    const EpisodeMetrics truth = swing_up(std::make_shared<GymPendulumDynamics>());
    const EpisodeMetrics with_params = swing_up(param_model);
    const EpisodeMetrics with_features = swing_up(features.model);
    std::cout << "MPC total reward: true model " << truth.total_reward << ", fitted parameters "
              << with_params.total_reward << ", feature model " << with_features.total_reward
              << "\n";
    if (!with_features.held_upright) {
      std::cout << "the feature-model MPC did not hold the pendulum up\n";
      return 1;
    }
    std::cout << "swing-up at step " << with_features.swing_up_step << " with the feature model\n";
  } catch (const Error& e) {
    std::cerr << "pendulum_learned_model: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
