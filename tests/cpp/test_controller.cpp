// The control law on a case checked by hand, and Gamma's series against the exact integral.
#include <gtest/gtest.h>

#include <unsupported/Eigen/MatrixFunctions>
#include <cmath>
#include <cstdio>
#include <memory>

#include "controller.hpp"
#include "plants/basic.hpp"

using namespace qsscontrol;

namespace {
// Double integrator x1' = x2, x2' = u; objective v = (x1 - 1)^2 on {u}.
struct DoubleIntegrator {
  Executor executor;
  std::unique_ptr<Qss2> qss;
  std::unique_ptr<Controller> controller;
  DoubleIntegrator(double u0, double lower, double upper, double horizon, double p = 0.5, double x2 = 0.0) {
    Matrix A(2, 2), B(2, 1);
    A << 0, 1, 0, 0;
    B << 0, 1;
    Qss2Options options;
    options.dq_rel = Vector::Zero(2);
    options.dq_min = Vector::Constant(2, 1e-3);
    qss = std::make_unique<Qss2>(std::make_shared<LinearPlant>(A, B), executor, Vector2d(0.0, x2), Vector::Constant(1, u0), options);
    ControllerConfig config;
    config.objectives = {std::make_shared<QuadraticObjective>("position", std::vector<int>{0}, std::vector<double>{1.0}, std::vector<double>{1.0})};
    config.actuator_sets = {{0}};
    config.rate_limit = Vector::Constant(1, 2.0);
    config.lower = Vector::Constant(1, lower);
    config.upper = Vector::Constant(1, upper);
    config.P = Matrix::Constant(1, 1, p);
    config.u_f = Vector::Zero(1);
    config.horizon.policy = Horizon::Policy::Fixed;
    config.horizon.length = horizon;
    controller = std::make_unique<Controller>(*qss, config);
  }
  using Vector2d = Eigen::Vector2d;
};
}  // namespace

TEST(Controller, LawOnADoubleIntegratorByHand) {
  // E = dv/dx = (2 (0 - 1), 0) = (-2, 0). Gamma(tau) = [tau^2/2; tau] (A^2 = 0).
  // c = E Gamma + tau (u - u_f) P = -2 tau^2/2 + tau * 0.3 * 0.5 = -tau^2 + 0.15 tau.
  DoubleIntegrator plant(0.3, -1.0, 1.0, 0.5);
  plant.controller->solve(0.0);
  const double tau = 0.5;
  ASSERT_EQ(plant.controller->last_c()[0].size(), 1);
  EXPECT_NEAR(plant.controller->last_c()[0][0], -tau * tau + 0.15 * tau, 1e-12);
  // c < 0: the slope goes to its upper bound: min(rate 2, (1 - 0.3)/0.5 = 1.4) = 1.4.
  EXPECT_NEAR(plant.qss->input_slope(0), 1.4, 1e-12);
}

TEST(Controller, PenaltyWinsForShortHorizonsAndTheSlopeGoesDown) {
  // tau = 0.1: c = -0.01 + 0.015 > 0, so the lower bound max(-2, (-1 - 0.3)/0.1) = -2.
  DoubleIntegrator plant(0.3, -1.0, 1.0, 0.1);
  plant.controller->solve(0.0);
  EXPECT_NEAR(plant.controller->last_c()[0][0], -0.01 + 0.015, 1e-12);
  EXPECT_NEAR(plant.qss->input_slope(0), -2.0, 1e-12);
}

TEST(Controller, BoundsNearSaturationStopTheRampExactlyAtTheLimit) {
  // u = 0.9, upper 1, tau = 0.5: the upper bound is (1 - 0.9)/0.5 = 0.2, not the rate 2.
  DoubleIntegrator plant(0.9, -1.0, 1.0, 0.5, 0.01);
  plant.controller->solve(0.0);
  EXPECT_NEAR(plant.qss->input_slope(0), 0.2, 1e-12);
  // If no event re-solves earlier, the limit event stops the ramp exactly at 1.
  while (plant.executor.step(5.0)) {
    ASSERT_LE(plant.qss->input(0, plant.executor.now()), 1.0 + 1e-12);
  }
  EXPECT_LE(plant.qss->input(0, 5.0), 1.0 + 1e-12);
}

TEST(Controller, GammaRejectsShapesThatDoNotFit) {
  EXPECT_THROW(Controller::gamma(Matrix::Identity(3, 3), Matrix::Ones(2, 1), 1.0, 3), std::invalid_argument);
  EXPECT_THROW(Controller::gamma(Matrix::Ones(2, 3), Matrix::Ones(2, 1), 1.0, 3), std::invalid_argument);
  EXPECT_THROW(Controller::gamma(Matrix::Identity(2, 2), Matrix::Ones(2, 1), std::nan(""), 3), std::invalid_argument);
  EXPECT_THROW(Controller::gamma(Matrix::Identity(2, 2), Matrix::Ones(2, 1), 1.0, 0), std::invalid_argument);
}

TEST(Controller, GammaSeriesMatchesTheExactIntegralForLargeN) {
  Matrix A(3, 3), B(3, 2);
  A << -0.5, 1.0, 0.0, -1.0, -0.3, 0.2, 0.1, 0.0, -0.8;
  B << 1.0, 0.0, 0.0, 0.5, 0.3, 1.0;
  for (double tau : {0.01, 0.5, 2.0, 5.0}) {
    // exp([[A, B], [0, 0]] tau) holds int_0^tau exp(A s) ds B in its upper right block.
    Matrix augmented = Matrix::Zero(5, 5);
    augmented.topLeftCorner(3, 3) = A;
    augmented.topRightCorner(3, 2) = B;
    const Matrix exact = (augmented * tau).exp().topRightCorner(3, 2);
    EXPECT_LT((Controller::gamma(A, B, tau, 60) - exact).norm(), 1e-12 * std::max(1.0, exact.norm())) << tau;
  }
}

TEST(Controller, BadConfigurationIsRejectedWithAClearMessage) {
  auto expect_error = [](auto configure, const char* needle) {
    Matrix A(2, 2), B(2, 2);
    A << 0, 1, 0, 0;
    B << 0, 0, 1, 1;
    Executor executor;
    Qss2Options options;
    options.dq_rel = Vector::Zero(2);
    options.dq_min = Vector::Constant(2, 1e-3);
    Qss2 qss(std::make_shared<LinearPlant>(A, B), executor, Vector::Zero(2), Vector::Zero(2), options);
    ControllerConfig config;
    auto objective = std::make_shared<QuadraticObjective>("a", std::vector<int>{0}, std::vector<double>{1.0}, std::vector<double>{1.0});
    auto other = std::make_shared<QuadraticObjective>("b", std::vector<int>{1}, std::vector<double>{1.0}, std::vector<double>{0.0});
    config.objectives = {objective, other};
    config.actuator_sets = {{0}, {1}};
    config.rate_limit = Vector::Ones(2);
    config.lower = -Vector::Ones(2);
    config.upper = Vector::Ones(2);
    config.P = Matrix::Identity(2, 2);
    config.u_f = Vector::Zero(2);
    configure(config);
    try {
      Controller controller(qss, config);
      ADD_FAILURE() << "no error for " << needle;
    } catch (const std::invalid_argument& error) {
      EXPECT_NE(std::string(error.what()).find(needle), std::string::npos) << error.what();
    }
  };
  expect_error([](ControllerConfig& c) { c.actuator_sets = {{0, 1}, {1}}; }, "overlap");
  expect_error([](ControllerConfig& c) { c.actuator_sets = {{0}, {}}; }, "has no actuator");
  expect_error([](ControllerConfig& c) { c.P(0, 1) = 0.5; }, "symmetric");
  expect_error([](ControllerConfig& c) { c.P(1, 1) = -1.0; }, "positive definite");
  expect_error([](ControllerConfig& c) { c.rate_limit[0] = 0.0; }, "rate limit");
  expect_error([](ControllerConfig& c) { c.lower[0] = 0.5; }, "outside its limits");
  expect_error([](ControllerConfig& c) { c.horizon.length = -1.0; }, "horizon");
  expect_error([](ControllerConfig& c) { c.horizon.max_length = 0.1; }, "max_length");
  expect_error([](ControllerConfig& c) { c.horizon.length = c.horizon.max_length = 1e200; }, "horizon length");
  expect_error([](ControllerConfig& c) { c.horizon.max_length = 1e5; }, "max_length");
}

#include "plants/npsauv.hpp"
#include "scenario.hpp"

namespace {
// The paper's closed loop for `t_end` seconds, sampled once per second.
std::vector<double> paper_loop(bool prefetch, double t_end, std::int64_t* f_evaluations, double sample = 1.0) {
  const Scenario s = paper_scenario();
  auto plant = std::make_shared<NpsAuv>();
  Executor executor;
  Qss2Options options;
  options.dq_rel = Vector::Constant(12, s.dq_rel);
  options.dq_min = s.dq_min;
  Qss2 qss(plant, executor, s.x0, s.u0, options);
  Controller controller(qss, controller_config(s, *plant));
  qss.prefetch_input_columns(prefetch);
  std::vector<double> samples;
  for (double t = sample; t <= t_end + 1e-12; t += sample) {
    while (executor.step(t)) {
    }
    for (int i = 0; i < 12; ++i) samples.push_back(qss.state(i, t));
  }
  *f_evaluations = qss.f_evaluations();
  return samples;
}
}  // namespace

TEST(Controller, InputColumnsPrefetchedAtIntegratorEventsHalveThePlantPasses) {
  // With prefetching, a slope change right after an integrator event reuses that event's
  // plant pass: the held Jacobian is the same and (df/dz) zdot differs by the rounding of the
  // linear update. The bang-bang loop amplifies rounding (a 1e-15 change of u0 moves q by
  // several quanta within 20 s), so the trajectories are compared while rounding is all that
  // separates them: the first 6 s, sampled every 50 ms.
  std::int64_t with = 0, without = 0;
  const auto a = paper_loop(true, 6.0, &with, 0.05);
  const auto b = paper_loop(false, 6.0, &without, 0.05);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k)
    ASSERT_NEAR(a[k], b[k], 1e-10 * std::max(1.0, std::abs(b[k]))) << "t = " << 0.05 * (k / 12 + 1) << " state " << k % 12;
  EXPECT_LT(with, 0.6 * without);  // about one pass per integrator event instead of two
}

TEST(Scenario, ASpeedReferenceChangeMovesThePropellersPresetLevel) {
  // With P = 0.001 for n the penalty outweighs the speed objective: without u_f following the
  // reference the vehicle would settle at the trim speed of the old u_f (1.5 m/s).
  Scenario s = paper_scenario();
  s.t_end = 600.0;
  s.sample_period = 1.0;
  s.reference_changes.push_back({0.0, "speed", "u", 1.2});
  const ScenarioResult r = run_scenario(s);
  const double u_end = r.x[(r.t.size() - 1) * 12 + NpsAuv::kU];
  EXPECT_NEAR(u_end, 1.2, 0.01);
  s.reference_changes = {{0.0, "speed", "u", 2.5}};
  EXPECT_THROW(run_scenario(s), std::invalid_argument);  // beyond what 1500 rpm sustain
}

TEST(Scenario, SamplesEndAtTEndWhateverThePeriod) {
  Scenario s = paper_scenario();
  s.t_end = 10.0;
  s.sample_period = 0.7;
  const ScenarioResult r = run_scenario(s);
  ASSERT_EQ(r.t.size(), 16u);  // 0, 0.7, ..., 9.8 and 10
  EXPECT_EQ(r.t.back(), 10.0);
  EXPECT_NEAR(r.t[r.t.size() - 2], 9.8, 1e-12);
  s.sample_period = 1e-9;
  EXPECT_THROW(ScenarioRun{s}, std::invalid_argument);  // 1e10 samples would not fit
}
