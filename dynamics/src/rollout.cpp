#include <lookahead/dynamics/rollout.hpp>

#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <sstream>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/frozen_lake.hpp>

namespace lookahead {

namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

bool is_ode(const std::string& n) {
  return n == "pendulum-ode" || n == "pendulum-ode-gym";
}

void check_actions(const std::vector<double>& actions) {
  for (std::size_t i = 0; i < actions.size(); ++i)
    if (!std::isfinite(actions[i]))
      throw make_error("action ", i + 1, " = ", actions[i], " is not finite");
}

// A state or a derived number that overflowed is an Error naming the step,
// never an `inf` in the table.
void check_finite(const std::string& world, std::size_t step, double action, const Vec& state,
                  double value, const char* what) {
  if (state.allFinite() && std::isfinite(value)) return;
  std::ostringstream os;
  os.precision(17);
  for (Eigen::Index i = 0; i < state.size(); ++i) os << (i ? ", " : "") << state(i);
  throw make_error(world, ": action ", step, " = ", action, " leads to the state (", os.str(),
                   ") with ", what, " ", value, ": not finite (an overflow)");
}

RolloutResult rollout_ode(const RolloutSpec& spec) {
  const auto& name = spec.env.name;
  if (!spec.env.map.empty() || spec.env.slippery || spec.env.time_limit)
    throw make_error(name, ": map, slippery and time limit do not apply to an ODE world");
  if (!spec.uniforms.empty()) throw make_error(name, ": uniforms apply to frozenlake only");
  auto get = [&spec](const char* key, double fallback) {
    const auto it = spec.env.params.find(key);
    return it == spec.env.params.end() ? fallback : it->second;
  };
  std::shared_ptr<const ContinuousDynamics> model;
  std::function<double(const Vec&)> energy;
  if (name == "pendulum-ode") {
    check_parameter_names(name, spec.env.params, {"g", "m", "l", "b"});
    PendulumOdeParams p;
    p.g = get("g", p.g);
    p.m = get("m", p.m);
    p.l = get("l", p.l);
    p.b = get("b", p.b);
    auto m = std::make_shared<PendulumOde>(p);
    energy = [m](const Vec& x) { return m->energy(x); };
    model = m;
  } else {
    check_parameter_names(name, spec.env.params, {"g", "m", "l"});
    GymPendulumOdeParams p;
    p.g = get("g", p.g);
    p.m = get("m", p.m);
    p.l = get("l", p.l);
    auto m = std::make_shared<GymPendulumOde>(p);
    energy = [m](const Vec& x) { return m->energy(x); };
    model = m;
  }
  const CvodeDynamics f(model, spec.dt, spec.cvode);
  Vec x = Vec::Zero(2);
  if (spec.init) {
    if (spec.init->size() != 2)
      throw make_error(name, ": init has ", spec.init->size(),
                       " values, expected 2 (theta, thetadot)");
    x = *spec.init;
  }
  // Times as i / rate when dt is the inverse of an integer rate (the reference
  // files' t_i = i / 100.0), else i * dt: both avoid accumulating round-off.
  const double rate = 1.0 / spec.dt;
  const bool integer_rate = std::abs(rate - std::round(rate)) < 1e-9 * rate;
  auto time_of = [&](std::size_t i) {
    return integer_rate ? static_cast<double>(i) / std::round(rate)
                        : static_cast<double>(i) * spec.dt;
  };
  RolloutResult r;
  r.table.header = {"t", "theta", "thetadot", "energy"};
  if (!std::isfinite(energy(x)))
    throw make_error(name, ": the start state (", x(0), ", ", x(1), ") has energy ", energy(x),
                     ": not finite (an overflow)");
  r.table.rows.push_back({0.0, x(0), x(1), energy(x)});
  for (std::size_t i = 0; i < spec.actions.size(); ++i) {
    const double u = spec.actions[i];
    try {
      x = f.step(x, Vec::Constant(1, u));
    } catch (const IntegrationError& e) {
      throw IntegrationError(make_error(name, ": action ", i + 1, " = ", u, ": ", e.what()).what(),
                             e.flag(), e.flag_name());
    }
    const double e = energy(x);
    check_finite(name, i + 1, u, x, e, "energy");
    r.table.rows.push_back({time_of(i + 1), x(0), x(1), e});
  }
  r.steps = static_cast<int>(spec.actions.size());
  r.final_state = x;
  return r;
}

}  // namespace

std::vector<std::string> rollout_world_names() {
  auto names = environment_names();
  names.insert(names.begin() + 1, {"pendulum-ode", "pendulum-ode-gym"});
  return names;
}

RolloutResult rollout(const RolloutSpec& spec) {
  check_actions(spec.actions);
  if (is_ode(spec.env.name)) return rollout_ode(spec);

  auto env = make_environment(spec.env);
  const std::string& name = spec.env.name;
  const bool frozen = name == "frozenlake" || name == "frozenlake8x8";
  if (!frozen && (!spec.uniforms.empty() || spec.reset_uniform))
    throw make_error(name, ": uniforms apply to frozenlake only");
  if (!spec.uniforms.empty() && spec.uniforms.size() < spec.actions.size())
    throw make_error(name, ": ", spec.uniforms.size(), " uniforms for ", spec.actions.size(),
                     " actions; give one uniform per step");

  env->reset(spec.seed);
  if (spec.init) env->set_state(*spec.init);

  // The FrozenLake under a possible TimeLimit, for prob/uniform and replayed draws.
  FrozenLakeEnv* lake = nullptr;
  if (frozen) {
    Environment* inner = env.get();
    if (auto* limited = dynamic_cast<TimeLimit*>(inner)) inner = &limited->inner();
    lake = dynamic_cast<FrozenLakeEnv*>(inner);
    if (!spec.uniforms.empty())
      lake->queue_uniforms(std::vector<double>(
          spec.uniforms.begin(), spec.uniforms.begin() + static_cast<long>(spec.actions.size())));
  }

  RolloutResult r;
  const Vec s0 = env->state();
  if (name == "pendulum") {
    r.table.header = {"step",   "theta",   "thetadot", "action",
                      "reward", "obs_cos", "obs_sin",  "obs_thdot"};
    const Vec o = env->observation();
    r.table.rows.push_back({0, s0(0), s0(1), kNan, kNan, o(0), o(1), o(2)});
  } else if (frozen) {
    r.table.header = {"step",       "state",     "action", "reward",
                      "terminated", "truncated", "prob",   "uniform"};
    r.table.rows.push_back({0, s0(0), -1, 0, 0, 0, 1,
                            spec.reset_uniform ? *spec.reset_uniform : lake->last_uniform()});
  } else {
    r.table.header = {"step",   "x",      "x_dot",      "theta",    "theta_dot",
                      "action", "reward", "terminated", "truncated"};
    r.table.rows.push_back({0, s0(0), s0(1), s0(2), s0(3), -1, kNan, 0, 0});
  }

  std::size_t k = 0;
  for (; k < spec.actions.size(); ++k) {
    const double a = spec.actions[k];
    const Step st = env->step(Vec::Constant(1, a));
    const Vec s = env->state();
    check_finite(name, k + 1, a, s, st.reward, "reward");
    const double step_no = static_cast<double>(k + 1);
    r.total_reward += st.reward;
    if (name == "pendulum") {
      r.table.rows.push_back({step_no, s(0), s(1), a, st.reward, st.observation(0),
                              st.observation(1), st.observation(2)});
    } else if (frozen) {
      r.table.rows.push_back({step_no, s(0), a, st.reward, double(st.terminated),
                              double(st.truncated), lake->last_prob(), lake->last_uniform()});
    } else {
      r.table.rows.push_back({step_no, s(0), s(1), s(2), s(3), a, st.reward, double(st.terminated),
                              double(st.truncated)});
    }
    if (st.terminated || st.truncated) {
      r.terminated = st.terminated;
      r.truncated = st.truncated;
      ++k;
      break;
    }
  }
  r.steps = static_cast<int>(k);
  r.unused_actions = spec.actions.size() - k;
  r.final_state = env->state();
  return r;
}

}  // namespace lookahead
