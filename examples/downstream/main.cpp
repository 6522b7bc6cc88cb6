// Uses the installed lookahead package: a Pendulum-v1 rollout from hanging
// down with a constant torque, through the registry and the TimeLimit wrapper.
#include <iostream>
#include <numbers>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/registry.hpp>

int main() {
  try {
    auto env = lookahead::make_environment(lookahead::EnvSpec{.name = "pendulum"});
    env->reset(0);
    env->set_state(lookahead::Vec{{std::numbers::pi, 0.0}});
    double total = 0.0;
    int steps = 0;
    for (;;) {
      const lookahead::Step s = env->step(lookahead::Vec::Constant(1, 1.0));
      total += s.reward;
      ++steps;
      if (s.terminated || s.truncated) break;
    }
    std::cout << "downstream: " << env->name() << " " << steps << " steps, total reward " << total
              << "\n";
    return steps == 200 ? 0 : 1;
  } catch (const lookahead::Error& e) {
    std::cerr << "downstream: " << e.what() << "\n";
    return 2;
  }
}
