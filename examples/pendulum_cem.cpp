// Swing Gymnasium's Pendulum-v1 up from hanging down, (pi, 0), and hold it,
// with MPC on the cross-entropy method (Cem): sampling only, no derivatives,
// so the same code plans with a learned or non-smooth model.
//
//   pendulum_cem [HORIZON]   (default 20)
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
      example::int_argument(argc, argv, "pendulum_cem", "horizon", 20, 1);
  if (!horizon) return 2;
  try {
    CemOptions options;               // the defaults, written out
    options.iterations = 5;           // Gaussian refits per control step
    options.samples = 500;            // control sequences drawn per iteration
    options.elite_fraction = 0.1;     // best 10% refit the Gaussian
    options.smoothing = 0.1;          // new = 0.1 old + 0.9 elite statistics
    options.init_std = std::nullopt;  // unset: half the box width (2 N m here)
    options.min_std = 1e-3;           // floor so the search never collapses
    options.seed = 0;                 // same seed, same numbers
    options.threads = 1;              // rollout threads; results do not depend on it
    const EpisodeMetrics m =
        example::swing_up(example::swingup_problem(*horizon), std::make_unique<Cem>(options));
    return example::print_result("CEM MPC", *horizon, m);
  } catch (const Error& e) {
    std::cerr << "pendulum_cem: " << e.what() << "\n";
    return 2;
  }
}
