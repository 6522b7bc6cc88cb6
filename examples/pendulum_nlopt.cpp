// Swing Gymnasium's Pendulum-v1 up from hanging down, (pi, 0), and hold it,
// with MPC on NLopt (NloptShooting): L-BFGS over the 20 controls with the
// problem's exact adjoint gradient and the torque box as bounds.
//
//   pendulum_nlopt [HORIZON]   (default 20)
//
// Prints the total reward, the swing-up step and the median solve time per
// control step; exits 1 when the pendulum is not held upright at the end.
#include <iostream>
#include <memory>
#include <optional>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/solvers/nlopt_shooting.hpp>

#include "swingup.hpp"

int main(int argc, char** argv) {
  using namespace lookahead;
  const std::optional<int> horizon =
      example::int_argument(argc, argv, "pendulum_nlopt", "horizon", 20, 1);
  if (!horizon) return 2;
  try {
    NloptShootingOptions options;
    // The algorithm is chosen by name: derivative-free "LN_BOBYQA", "LN_COBYLA",
    // "LN_SBPLX", gradient-based "LD_SLSQP", "LD_MMA", ... work too
    // (nlopt_algorithm_names() lists them all; LN_BOBYQA with the same 50
    // evaluations also swings up, total reward -379.8 at about 190 us per step).
    options.algorithm = "LD_LBFGS";
    options.max_evaluations = 50;  // cost (+ gradient) evaluations per control step
    options.xtol_rel = 1e-8;       // stop when the controls change less than this, relative
    options.ftol_rel = 1e-12;      // stop when the cost changes less than this, relative
    const EpisodeMetrics m = example::swing_up(example::swingup_problem(*horizon),
                                               std::make_unique<NloptShooting>(options));
    return example::print_result("NLopt LD_LBFGS MPC", *horizon, m);
  } catch (const Error& e) {
    std::cerr << "pendulum_nlopt: " << e.what() << "\n";
    return 2;
  }
}
