// Swing Gymnasium's Pendulum-v1 up from hanging down, (pi, 0), and hold it,
// with MPC on Ceres single shooting (CeresSingleShooting): the swing-up cost
// as a least-squares problem over the 20 controls, solved by Levenberg-Marquardt.
//
//   pendulum_ceres [HORIZON]   (default 20)
//
// Prints the total reward, the swing-up step and the median solve time per
// control step; exits 1 when the pendulum is not held upright at the end.
#include <iostream>
#include <memory>
#include <optional>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/solvers/ceres_shooting.hpp>

#include "swingup.hpp"

int main(int argc, char** argv) {
  using namespace lookahead;
  const std::optional<int> horizon =
      example::int_argument(argc, argv, "pendulum_ceres", "horizon", 20, 1);
  if (!horizon) return 2;
  try {
    CeresShootingOptions options;
    options.max_iterations = 20;          // LM iterations per control step (the per-tick budget)
    options.function_tolerance = 1e-12;   // stop when the relative cost change is below this
    options.gradient_tolerance = 1e-12;   // stop when the projected gradient is below this
    options.parameter_tolerance = 1e-10;  // stop when the relative step is below this
    const EpisodeMetrics m = example::swing_up(example::swingup_problem(*horizon),
                                               std::make_unique<CeresSingleShooting>(options));
    return example::print_result("Ceres single-shooting MPC", *horizon, m);
  } catch (const Error& e) {
    std::cerr << "pendulum_ceres: " << e.what() << "\n";
    return 2;
  }
}
