#include <lookahead/rl/search/pendulum_search.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/pendulum.hpp>
#include <lookahead/rl/search/episode.hpp>
#include <lookahead/rl/search/puct.hpp>
#include <lookahead/rl/search/simulator_model.hpp>
#include <lookahead/solvers/box_ilqr.hpp>
#include <lookahead/solvers/cost.hpp>
#include <lookahead/solvers/pendulum_value_targets.hpp>
#include <lookahead/solvers/shooting_problem.hpp>

namespace lookahead::search {

DiscretizedActions::DiscretizedActions(std::unique_ptr<Environment> inner, std::vector<Vec> actions)
    : inner_(std::move(inner)), actions_(std::move(actions)) {
  if (!inner_) throw make_error("DiscretizedActions: no inner environment");
  const ActionSpace space = inner_->action_space();
  if (space.is_discrete())
    throw make_error("DiscretizedActions: ", inner_->name(), " already has action space ",
                     space.describe());
  if (actions_.empty())
    throw make_error("DiscretizedActions: the action set of ", inner_->name(), " is empty");
  for (std::size_t i = 0; i < actions_.size(); ++i) {
    if (actions_[i].size() != space.dim() || !actions_[i].allFinite())
      throw make_error("DiscretizedActions: action ", i, " has ", actions_[i].size(),
                       " finite entries, expected ", space.dim());
  }
}

Step DiscretizedActions::step(const Vec& action) {
  action_space().validate(action, "DiscretizedActions(" + inner_->name() + ")");
  return inner_->step(actions_[static_cast<std::size_t>(action(0))]);
}

ActionSpace DiscretizedActions::action_space() const {
  return ActionSpace::discrete(static_cast<int>(actions_.size()));
}

std::unique_ptr<Environment> DiscretizedActions::clone() const {
  return std::make_unique<DiscretizedActions>(inner_->clone(), actions_);
}

const Vec& DiscretizedActions::action(int i) const {
  if (i < 0 || i >= static_cast<int>(actions_.size()))
    throw make_error("DiscretizedActions: action ", i, " is not in [0, ", actions_.size(), ")");
  return actions_[static_cast<std::size_t>(i)];
}

std::vector<Vec> torque_set(int count, double max_torque) {
  if (count < 2) throw make_error("torque_set: count = ", count, " must be >= 2");
  if (!std::isfinite(max_torque) || max_torque <= 0)
    throw make_error("torque_set: max_torque = ", max_torque, " must be > 0");
  std::vector<Vec> out;
  for (int i = 0; i < count; ++i)
    out.push_back(Vec::Constant(1, -max_torque + 2.0 * max_torque * i / (count - 1)));
  return out;
}

PeriodicValueFunction load_pendulum_value(const std::string& path) {
  return PeriodicValueFunction::load(path, pendulum_dynamics_tag());
}

void PendulumValueFitOptions::validate() const {
  if (angles < 1) throw make_error("PendulumValueFitOptions: angles = ", angles, " must be >= 1");
  if (speeds < 1) throw make_error("PendulumValueFitOptions: speeds = ", speeds, " must be >= 1");
  if (horizon < 10)
    throw make_error("PendulumValueFitOptions: horizon = ", horizon, " must be >= 10");
  if (tail_stride < 0)
    throw make_error("PendulumValueFitOptions: tail_stride = ", tail_stride, " must be >= 0");
  if (iterations < 1)
    throw make_error("PendulumValueFitOptions: iterations = ", iterations, " must be >= 1");
  if (threads < 1)
    throw make_error("PendulumValueFitOptions: threads = ", threads, " must be >= 1");
  basis.validate();
}

namespace {

// An energy-pumping swing-up with a PD catch near the top, as a warm start:
// from rest at the bottom the cost's gradient in u is 0 by symmetry, so
// iLQR needs a trajectory that already swings.
std::vector<Vec> pumping_controls(const GymPendulumDynamics& f, const Vec& x0, int steps,
                                  double first_sign) {
  const PendulumParams& p = f.params();
  const double k = 3.0 * p.g / (2.0 * p.l);
  std::vector<Vec> u;
  Vec x = x0;
  for (int t = 0; t < steps; ++t) {
    const double th = angle_normalize(x(0));
    const double energy = 0.5 * x(1) * x(1) + k * (std::cos(th) - 1.0);
    double torque = 0.0;
    if (std::cos(th) > 0.85) {
      torque = -(10.0 * th + 2.0 * x(1));
    } else if (energy < 0.0) {
      const double s = x(1) == 0.0 ? first_sign : (x(1) > 0 ? 1.0 : -1.0);
      torque = p.max_torque * s;
    }
    torque = std::clamp(torque, -p.max_torque, p.max_torque);
    u.push_back(Vec::Constant(1, torque));
    x = f.step(x, u.back());
  }
  return u;
}

}  // namespace

PeriodicValueFunction fit_pendulum_value(const PendulumValueFitOptions& options,
                                         ValueFitReport* report) {
  options.validate();
  const PendulumParams params;
  const auto dynamics = std::make_shared<GymPendulumDynamics>(params);
  const auto cost = std::make_shared<QuadraticCost>(pendulum_swingup_cost());
  const ShootingProblem problem(dynamics, cost, nullptr, options.horizon,
                                Vec::Constant(1, -params.max_torque),
                                Vec::Constant(1, params.max_torque));
  // The best of BoxIlqr solves from three warm starts: no torque, and an
  // energy-pumping swing-up in either direction.
  const PendulumStartSolve solve = [&](const Vec& x0) {
    BoxIlqrOptions o;
    o.lqr_iter = options.iterations;
    BoxIlqr solver(o);
    SolveResult best;
    best.cost = std::numeric_limits<double>::infinity();
    for (const int warm : {0, 1, 2}) {
      Trajectory start;
      start.u = warm == 0
                    ? std::vector<Vec>(static_cast<std::size_t>(options.horizon), Vec::Zero(1))
                    : pumping_controls(*dynamics, x0, options.horizon, warm == 1 ? 1.0 : -1.0);
      SolveResult r = solver.solve(problem, x0, &start);
      if (std::isfinite(r.cost) && r.cost < best.cost) best = std::move(r);
    }
    return best;
  };
  const std::vector<ValueSample> samples =
      pendulum_value_targets(pendulum_value_grid(options.angles, options.speeds), options.horizon,
                             options.tail_stride, options.threads, solve);
  if (samples.size() < static_cast<std::size_t>(options.basis.size()))
    throw make_error("fit_pendulum_value: ", samples.size(), " samples for ", options.basis.size(),
                     " weights; use a larger grid");
  return fit_value_function(samples, options.basis, pendulum_dynamics_tag(), options.ridge, 0,
                            report);
}

void PendulumSearchOptions::validate() const {
  if (simulations < 1)
    throw make_error("PendulumSearchOptions: simulations = ", simulations, " must be >= 1");
  if (torques < 2) throw make_error("PendulumSearchOptions: torques = ", torques, " must be >= 2");
  if (!std::isfinite(discount) || discount < 0 || discount > 1)
    throw make_error("PendulumSearchOptions: discount = ", discount, " must be in [0, 1]");
  if (!std::isfinite(c1) || c1 <= 0)
    throw make_error("PendulumSearchOptions: c1 = ", c1, " must be > 0");
}

PendulumSearchEpisode run_pendulum_search(const PeriodicValueFunction& value, const Vec& init,
                                          int steps, const PendulumSearchOptions& options) {
  options.validate();
  if (steps < 1) throw make_error("run_pendulum_search: steps = ", steps, " must be >= 1");
  if (init.size() != 2 || !init.allFinite())
    throw make_error("run_pendulum_search: init has ", init.size(),
                     " entries, expected finite (theta, thetadot)");
  const PendulumParams params;
  const std::vector<Vec> torques = torque_set(options.torques, params.max_torque);
  DiscretizedActions env(std::make_unique<TimeLimit>(std::make_unique<PendulumEnv>(params), steps),
                         torques);
  env.reset(options.seed);
  env.set_state(init);
  SimulatorModelOptions mo;
  mo.discount = options.discount;
  mo.seed = options.seed;
  // −V: the value file holds the cost still to pay; a reward is −cost.
  mo.value_function = [&value](const Environment& e) { return -value.value(e.state()); };
  SimulatorModel model(env, mo);
  PuctOptions po;
  po.simulations = options.simulations;
  po.discount = options.discount;
  po.c1 = options.c1;
  po.dirichlet_fraction = 0.0;
  po.reuse_tree = options.reuse_tree;
  po.seed = options.seed;
  Puct puct(po);

  PendulumSearchEpisode out;
  const auto start = std::chrono::steady_clock::now();
  Vec a(1);
  for (int t = 0; t < steps; ++t) {
    const SearchResult r = puct.search(model, env);
    puct.advance(r.action);
    a(0) = r.action;
    const Step s = env.step(a);
    ++out.steps;
    out.total_reward += s.reward;
    const Vec x = env.state();
    out.theta.push_back(angle_normalize(x(0)));
    out.thetadot.push_back(x(1));
    out.torque.push_back(torques[static_cast<std::size_t>(r.action)](0));
    if (s.terminated || s.truncated) break;
  }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const std::size_t from = out.theta.size() > 50 ? out.theta.size() - 50 : 0;
  for (std::size_t i = from; i < out.theta.size(); ++i)
    out.final_max_abs_angle = std::max(out.final_max_abs_angle, std::fabs(out.theta[i]));
  return out;
}

}  // namespace lookahead::search
