// Integrate a pendulum (angle from hanging down) with SUNDIALS CVODE through
// lookahead's CvodeDynamics, and check the result against two exact facts:
//
// * Energy. Without damping, a constant torque u does work u (theta - theta0),
//   so E(x) - u theta stays at its initial value; its drift over the run is
//   the integration error.
// * Jacobians. At an equilibrium (theta*, 0) held by u* = m g l sin(theta*),
//   the state stays put, so one interval's dx+/dx is exactly exp(A dt) and
//   dx+/du = integral_0^dt exp(A s) ds B, with A, B the linearisation
//   there: both blocks of the exponential of [[A, B], [0, 0]] dt. CVODES
//   forward sensitivities give the Jacobians; the exponential checks them.
//
// Prints the trajectory as CSV, both errors, and "CVODE matches the exact
// energy and Jacobians" only when the drift is below 1e-6 and the Jacobian
// error below 1e-8 (at rtol = atol = 1e-10 they come out near 5e-8 and 1e-10:
// the energy error accumulates over 100 intervals, the Jacobians' is one
// interval's); exits 1 otherwise.
#include <algorithm>
#include <cmath>
#include <iostream>
#include <memory>

#include <unsupported/Eigen/MatrixFunctions>

#include <lookahead/dynamics/cvode_dynamics.hpp>
#include <lookahead/dynamics/error.hpp>

int main() {
  using namespace lookahead;
  try {
    const PendulumOdeParams p{.g = 9.81, .m = 1.0, .l = 1.0, .b = 0.0};
    auto model = std::make_shared<PendulumOde>(p);
    const CvodeDynamics f(model, 0.05, CvodeOptions{.rtol = 1e-10, .atol = 1e-10});

    // Energy: 5 s from theta = 1 rad at rest under a constant 0.2 N m.
    const Vec u = Vec::Constant(1, 0.2);
    Vec x{{1.0, 0.0}};
    const double invariant0 = model->energy(x) - u(0) * x(0);
    double drift = 0.0;
    std::cout << "t,theta,thetadot,energy,energy - u theta\n";
    for (int k = 0; k <= 100; ++k) {
      const double invariant = model->energy(x) - u(0) * x(0);
      drift = std::max(drift, std::abs(invariant - invariant0));
      if (k % 10 == 0)
        std::cout << k * f.dt() << "," << x(0) << "," << x(1) << "," << model->energy(x) << ","
                  << invariant << "\n";
      x = f.step(x, u);
    }

    // Jacobians at theta* = 0.5 rad, against the exponential of the linearisation.
    const double theta_star = 0.5;
    const Vec x_star{{theta_star, 0.0}};
    const Vec u_star = Vec::Constant(1, p.m * p.g * p.l * std::sin(theta_star));
    Mat Fx, Fu;
    f.jacobians(x_star, u_star, Fx, Fu);
    const double inertia = p.m * p.l * p.l;
    Mat augmented = Mat::Zero(3, 3);  // [[A, B], [0, 0]]
    augmented(0, 1) = 1.0;
    augmented(1, 0) = -(p.g / p.l) * std::cos(theta_star);
    augmented(1, 1) = -p.b / inertia;
    augmented(1, 2) = 1.0 / inertia;
    const Mat exact = (augmented * f.dt()).exp();
    const double jacobian_error = std::max((Fx - exact.topLeftCorner(2, 2)).cwiseAbs().maxCoeff(),
                                           (Fu - exact.topRightCorner(2, 1)).cwiseAbs().maxCoeff());
    std::cout << "dx+/dx =\n" << Fx << "\ndx+/du =\n" << Fu << "\n";

    std::cout << "largest drift of E - u theta over 5 s: " << drift
              << "\nlargest Jacobian error against exp(A dt): " << jacobian_error << "\n";
    if (!(drift < 1e-6 && jacobian_error < 1e-8)) {
      std::cout << "CVODE does not match the exact values\n";
      return 1;
    }
    std::cout << "CVODE matches the exact energy and Jacobians\n";
    return 0;
  } catch (const Error& e) {
    std::cerr << "cvode_pendulum: " << e.what() << "\n";
    return 2;
  }
}
