// Swing Gymnasium's Pendulum-v1 up from hanging down with an energy-pumping
// controller, then balance it, and write the torques as an actions CSV that
// `lookahead rollout --actions` replays.
//
//   pendulum_energy_swing [OUT.csv]   (default: stdout)
//
// With theta measured from upright, E = m l^2 thetadot^2 / 6 + m g l cos(theta) / 2
// and dE/dt = thetadot * u, so u = k (E_top - E) thetadot adds energy until the
// pendulum reaches the top; a PD law catches it there.
//
// Prints (on stderr, as stdout may hold the CSV) the total reward and
// "swing-up at step N" only when the pendulum is upright (|angle| < 0.1)
// from step N to the end and over at least the last 50 steps, as the MPC
// examples do; exits 1 otherwise.
#include <algorithm>
#include <cmath>
#include <iostream>
#include <numbers>

#include <lookahead/dynamics/csv.hpp>
#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/pendulum.hpp>

int main(int argc, char** argv) {
  using namespace lookahead;
  try {
    PendulumEnv env;
    env.reset(0);
    env.set_state(Vec{{std::numbers::pi, 0.0}});
    const PendulumParams& p = env.params();
    const double e_top = 0.5 * p.m * p.g * p.l;
    CsvTable actions;
    actions.header = {"step", "action"};
    constexpr int kSteps = 200;
    double total = 0.0;
    int upright_since = -1;  // first step of the current upright stretch; -1 while not upright
    for (int k = 1; k <= kSteps; ++k) {
      const double th = angle_normalize(env.state()(0));
      const double w = env.state()(1);
      double u;
      if (std::abs(th) < 0.6) {
        u = -(12.0 * th + 2.5 * w);  // balance near upright
      } else {
        const double energy = p.m * p.l * p.l * w * w / 6.0 + 0.5 * p.m * p.g * p.l * std::cos(th);
        u = std::abs(w) < 1e-6 ? p.max_torque : 4.0 * (e_top - energy) * w;
      }
      u = std::clamp(u, -p.max_torque, p.max_torque);
      total += env.step(Vec::Constant(1, u)).reward;
      actions.rows.push_back({static_cast<double>(k), u});
      if (std::abs(angle_normalize(env.state()(0))) >= 0.1) {
        upright_since = -1;
      } else if (upright_since < 0) {
        upright_since = k;
      }
    }
    const std::string csv = to_csv(actions);
    if (argc > 1) {
      write_file_atomic(argv[1], csv);
    } else {
      std::cout << csv;
    }
    std::cerr << "energy swing: total reward " << total << ", final angle from upright "
              << angle_normalize(env.state()(0)) << " rad\n";
    if (upright_since < 0 || upright_since > kSteps - 49) {
      std::cerr << "never swung up and held\n";
      return 1;
    }
    std::cerr << "swing-up at step " << upright_since << "\n";
  } catch (const Error& e) {
    std::cerr << "pendulum_energy_swing: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
