// Swing Gymnasium's Pendulum-v1 up from hanging down, (pi, 0), and hold it,
// with MPC on random shooting (RandomShooting): draw control sequences
// uniformly in the torque box, keep the cheapest. The simplest planner that
// needs no derivatives; the shifted plan of the last step is always one of
// the candidates, so a good plan, once found, is kept until a better one is.
// Measured: 1000 samples swing up and hold from seeds 0 to 7 (100 do too,
// later and at a higher cost); the total reward trails CEM's, which refits
// its samples to the best ones.
//
//   pendulum_random_shooting [HORIZON]   (default 20)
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
      example::int_argument(argc, argv, "pendulum_random_shooting", "horizon", 20, 1);
  if (!horizon) return 2;
  try {
    RandomShootingOptions options;  // the defaults, written out
    options.samples = 1000;         // control sequences drawn per control step
    options.sigma_unbounded = 1.0;  // only for unbounded controls; the torque box is [-2, 2]
    options.seed = 0;               // same seed, same numbers
    options.threads = 1;            // rollout threads; results do not depend on it
    const EpisodeMetrics m = example::swing_up(example::swingup_problem(*horizon),
                                               std::make_unique<RandomShooting>(options));
    return example::print_result("random-shooting MPC", *horizon, m);
  } catch (const Error& e) {
    std::cerr << "pendulum_random_shooting: " << e.what() << "\n";
    return 2;
  }
}
