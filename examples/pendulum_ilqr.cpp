// Swing Gymnasium's Pendulum-v1 up from hanging down, (pi, 0), and hold it,
// with MPC on box-constrained iLQR (BoxIlqr). With T = 10, lqr_iter = 5 and
// eps = 1e-2 it reproduces mpc.pytorch's total reward at those settings, -412.30.
//
//   pendulum_ilqr [HORIZON]   (default 10)
//
// Prints the total reward, the swing-up step and the median solve time per
// control step; exits 1 when the pendulum is not held upright at the end.
#include <iostream>
#include <memory>
#include <optional>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/solvers/box_ilqr.hpp>

#include "swingup.hpp"

int main(int argc, char** argv) {
  using namespace lookahead;
  const std::optional<int> horizon =
      example::int_argument(argc, argv, "pendulum_ilqr", "horizon", 10, 1);
  if (!horizon) return 2;
  try {
    BoxIlqrOptions options;
    options.lqr_iter = 5;              // iterations per control step (the per-tick budget)
    options.eps = 1e-2;                // converged when no control moves more than this
    options.linesearch_decay = 0.2;    // step length factor after a rejected step
    options.max_linesearch_iter = 10;  // step lengths tried per iteration
    const EpisodeMetrics m =
        example::swing_up(example::swingup_problem(*horizon), std::make_unique<BoxIlqr>(options));
    return example::print_result("iLQR MPC", *horizon, m);
  } catch (const Error& e) {
    std::cerr << "pendulum_ilqr: " << e.what() << "\n";
    return 2;
  }
}
