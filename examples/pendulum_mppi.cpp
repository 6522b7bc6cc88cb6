// Swing Gymnasium's Pendulum-v1 up from hanging down, (pi, 0), and hold it,
// with MPC on model predictive path integral control (Mppi): one weighted
// update of the nominal controls per step, carried over by the warm start.
//
//   pendulum_mppi [HORIZON]   (default 20)
//
// Prints the total reward, the swing-up step and the median solve time per
// control step; exits 1 when the pendulum is not held upright at the end.
#include <iostream>
#include <memory>
#include <optional>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/solvers/sampling.hpp>

#include "swingup.hpp"

int main(int argc, char** argv) {
  using namespace lookahead;
  const std::optional<int> horizon =
      example::int_argument(argc, argv, "pendulum_mppi", "horizon", 20, 1);
  if (!horizon) return 2;
  try {
    MppiOptions options;           // the defaults, written out
    options.samples = 500;         // perturbed control sequences per iteration
    options.lambda = 1.0;          // temperature: small -> best sample, large -> average
    options.sigma = std::nullopt;  // unset: half the box half-width (1 N m here)
    options.iterations = 1;        // nominal updates per control step
    options.seed = 0;              // same seed, same numbers
    options.threads = 1;           // rollout threads; results do not depend on it
    const EpisodeMetrics m =
        example::swing_up(example::swingup_problem(*horizon), std::make_unique<Mppi>(options));
    return example::print_result("MPPI MPC", *horizon, m);
  } catch (const Error& e) {
    std::cerr << "pendulum_mppi: " << e.what() << "\n";
    return 2;
  }
}
