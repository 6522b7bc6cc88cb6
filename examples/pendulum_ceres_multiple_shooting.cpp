// Swing Gymnasium's Pendulum-v1 up from hanging down, (pi, 0), and hold it,
// with MPC on Ceres multiple shooting (CeresMultipleShooting): the states
// x_1..x_N are unknowns next to the controls, tied to the dynamics by
// penalised defects, so every residual touches one stage and the Jacobian is
// block sparse instead of single shooting's dense one. The shifted plan's
// states warm-start the next solve along with its controls.
//
// It needs a larger budget than single shooting. Measured at defect weight
// 1e4: T = 20 swings up with 20 to 100 iterations per step (10 leave it
// hanging), T = 25 needs 50, and T = 30 or 40 stay near hanging even with
// 100, where single shooting swings up at each of these horizons with 20.
//
//   pendulum_ceres_multiple_shooting [HORIZON]   (default 20)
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
      example::int_argument(argc, argv, "pendulum_ceres_multiple_shooting", "horizon", 20, 1);
  if (!horizon) return 2;
  try {
    CeresShootingOptions options;
    options.max_iterations = 50;          // LM iterations per control step (the per-tick budget)
    options.function_tolerance = 1e-12;   // stop when the relative cost change is below this
    options.gradient_tolerance = 1e-12;   // stop when the projected gradient is below this
    options.parameter_tolerance = 1e-10;  // stop when the relative step is below this
    options.defect_weight = 1e4;  // penalty on x_{k+1} - F(x_k, u_k): defects shrink like 1/weight
    const EpisodeMetrics m = example::swing_up(example::swingup_problem(*horizon),
                                               std::make_unique<CeresMultipleShooting>(options));
    return example::print_result("Ceres multiple-shooting MPC", *horizon, m);
  } catch (const Error& e) {
    std::cerr << "pendulum_ceres_multiple_shooting: " << e.what() << "\n";
    return 2;
  }
}
