// Integrate the damped pendulum (angle from hanging down) with SUNDIALS CVODE
// through lookahead's CvodeDynamics, and print the state, the energy and the
// Jacobian of one control interval from CVODES sensitivities.
#include <iostream>
#include <memory>

#include <lookahead/dynamics/cvode_dynamics.hpp>

int main() {
  using namespace lookahead;
  auto model =
      std::make_shared<PendulumOde>(PendulumOdeParams{.g = 9.81, .m = 1.0, .l = 1.0, .b = 0.1});
  const CvodeDynamics f(model, 0.05, CvodeOptions{.rtol = 1e-10, .atol = 1e-10});
  Vec x{{1.0, 0.0}};
  std::cout << "t,theta,thetadot,energy\n";
  for (int k = 0; k <= 100; ++k) {
    if (k % 10 == 0)
      std::cout << k * f.dt() << "," << x(0) << "," << x(1) << "," << model->energy(x) << "\n";
    x = f.step(x, Vec::Constant(1, 0.2));
  }
  Mat Fx, Fu;
  f.jacobians(x, Vec::Constant(1, 0.2), Fx, Fu);
  std::cout << "dx+/dx =\n" << Fx << "\ndx+/du =\n" << Fu << "\n";
  return 0;
}
