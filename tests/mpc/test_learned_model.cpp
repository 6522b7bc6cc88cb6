// Learned-model MPC: data collection, Ceres fits of the physical parameters
// and of the feature model, prediction errors, planning with the fit.
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <memory>

#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/pendulum.hpp>
#include <lookahead/mpc/learned_model.hpp>
#include <lookahead/mpc/pendulum_mpc.hpp>
#include <lookahead/solvers/least_squares.hpp>

using namespace lookahead;

namespace {

std::vector<Transition> pendulum_data(int episodes, int steps, std::uint64_t seed) {
  TimeLimit plant(std::make_unique<PendulumEnv>(), steps);
  return collect_random_transitions(plant, episodes, steps, seed);
}

}  // namespace

BOOST_AUTO_TEST_SUITE(learned_model)

BOOST_AUTO_TEST_CASE(least_squares_fits_a_curve_within_bounds) {
  // y = a exp(b t) sampled exactly at a = 2, b = -0.7: the fit must recover them.
  std::vector<double> t, y;
  for (int i = 0; i < 30; ++i) {
    t.push_back(0.1 * i);
    y.push_back(2.0 * std::exp(-0.7 * 0.1 * i));
  }
  LeastSquaresProblem p;
  p.num_parameters = 2;
  p.num_residuals = 30;
  p.evaluate = [&](const Vec& q, Vec& r, Mat* J) {
    r.resize(30);
    if (J) J->resize(30, 2);
    for (int i = 0; i < 30; ++i) {
      const double e = std::exp(q(1) * t[i]);
      r(i) = q(0) * e - y[i];
      if (J) {
        (*J)(i, 0) = e;
        (*J)(i, 1) = q(0) * t[i] * e;
      }
    }
    return true;
  };
  const LeastSquaresResult r = solve_least_squares(p, Vec{{1.0, 0.0}});
  BOOST_TEST(r.converged, r.message);
  BOOST_TEST(std::abs(r.parameters(0) - 2.0) < 1e-8);
  BOOST_TEST(std::abs(r.parameters(1) + 0.7) < 1e-8);
  // With a bound that excludes the truth, the fit sits on the bound.
  p.lower = Vec{{0.0, -0.5}};
  p.upper = Vec{{10.0, 0.0}};
  const LeastSquaresResult b = solve_least_squares(p, Vec{{1.0, 0.0}});
  BOOST_TEST(b.parameters(1) == -0.5, boost::test_tools::tolerance(1e-12));
  BOOST_CHECK_THROW(solve_least_squares(p, Vec::Zero(3)), Error);
}

BOOST_AUTO_TEST_CASE(physical_parameters_are_recovered) {
  const auto data = pendulum_data(5, 200, 7);
  BOOST_TEST(data.size() == 1000u);
  PendulumParams guess;
  guess.g = 5.0;
  guess.l = 2.0;
  const PendulumFit fit = fit_pendulum_parameters(data, guess);
  BOOST_TEST_MESSAGE("fit g = " << fit.params.g << ", l = " << fit.params.l << " from "
                                << fit.samples_used << " samples");
  BOOST_TEST(std::abs(fit.params.g - 10.0) < 1e-8);
  BOOST_TEST(std::abs(fit.params.l - 1.0) < 1e-9);
  BOOST_TEST(fit.samples_used < 1000);  // speed-clipped transitions are left out
  const GymPendulumDynamics model(fit.params), truth;
  const PredictionError e = prediction_error(model, pendulum_data(1, 200, 99), 20);
  BOOST_TEST(e.one_step_rmse < 1e-10);
  BOOST_TEST(prediction_error(truth, pendulum_data(1, 200, 99), 20).multi_step_rmse == 0.0);
}

BOOST_AUTO_TEST_CASE(feature_model_fits_and_its_jacobians_are_right) {
  const FeatureFit fit = fit_feature_model(pendulum_data(9, 200, 3), 0.05, 8.0);
  const PredictionError e = prediction_error(*fit.model, pendulum_data(1, 200, 42), 20);
  BOOST_TEST_MESSAGE("feature model: one-step RMSE " << e.one_step_rmse << ", 20-step "
                                                     << e.multi_step_rmse);
  BOOST_TEST(e.one_step_rmse < 1e-4);
  BOOST_TEST(e.multi_step_rmse < 1e-2);
  for (const Vec& x : {Vec{{0.3, -1.0}}, Vec{{3.0, 4.0}}, Vec{{-2.0, 0.5}}})
    BOOST_TEST(check_jacobians(*fit.model, x, Vec::Constant(1, 0.7)).ok(1e-7));
  BOOST_CHECK_THROW(FeatureDynamics(Vec::Zero(3), 0.05), Error);
  BOOST_CHECK_THROW(
      fit_feature_model(pendulum_data(2, 20, 0), 0.05, 8.0).model->step(Vec::Zero(3), Vec::Zero(1)),
      Error);
}

BOOST_AUTO_TEST_CASE(mpc_on_learned_models_matches_the_true_model_with_enough_data) {
  PendulumMpcConfig c;
  c.solver.iterations = 10;
  const double truth = run_pendulum_mpc(c).metrics.total_reward;
  for (const PendulumModel model : {PendulumModel::LearnedParams, PendulumModel::LearnedFeatures}) {
    c.model = model;
    const PendulumMpcRun r = run_pendulum_mpc(c);
    BOOST_TEST_MESSAGE(to_string(model)
                       << ": " << r.metrics.total_reward << " vs true model " << truth);
    BOOST_TEST(std::abs(r.metrics.total_reward - truth) < 0.01);
    BOOST_TEST(r.metrics.held_upright);
    BOOST_TEST(r.model.samples > 1500);
  }
  c.learn_noise = -1.0;
  BOOST_CHECK_THROW(run_pendulum_mpc(c), Error);
}

BOOST_AUTO_TEST_SUITE_END()
