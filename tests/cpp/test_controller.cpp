// The control law on a case checked by hand, and Gamma's series against the exact integral.
#include <gtest/gtest.h>

#include <unsupported/Eigen/MatrixFunctions>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>

#include "controllers/odc/odc_controller.hpp"
#include "controllers/odc/series.hpp"
#include "plants/basic.hpp"

using namespace qsscontrol;

namespace {
// Double integrator x1' = x2, x2' = u; objective v = (x1 - 1)^2 on {u}.
struct DoubleIntegrator {
  Executor executor;
  std::unique_ptr<Qss2> qss;
  std::unique_ptr<OdcController> controller;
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
    controller = std::make_unique<OdcController>(*qss, config);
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
  EXPECT_THROW(gamma_series(Matrix::Identity(3, 3), Matrix::Ones(2, 1), 1.0, 3), std::invalid_argument);
  EXPECT_THROW(gamma_series(Matrix::Ones(2, 3), Matrix::Ones(2, 1), 1.0, 3), std::invalid_argument);
  EXPECT_THROW(gamma_series(Matrix::Identity(2, 2), Matrix::Ones(2, 1), std::nan(""), 3), std::invalid_argument);
  EXPECT_THROW(gamma_series(Matrix::Identity(2, 2), Matrix::Ones(2, 1), 1.0, 0), std::invalid_argument);
}

TEST(Controller, GammaSeriesMatchesTheExactIntegralForLargeN) {
  // gamma_series (used for plots and analysis) with 60 terms against the exact integral.
  // The 12-term kernel that the law runs is checked by LawRunsTwelveTermsOnATwelveStatePlant.
  Matrix A(3, 3), B(3, 2);
  A << -0.5, 1.0, 0.0, -1.0, -0.3, 0.2, 0.1, 0.0, -0.8;
  B << 1.0, 0.0, 0.0, 0.5, 0.3, 1.0;
  for (double tau : {0.01, 0.5, 2.0, 5.0}) {
    // exp([[A, B], [0, 0]] tau) holds int_0^tau exp(A s) ds B in its upper right block.
    Matrix augmented = Matrix::Zero(5, 5);
    augmented.topLeftCorner(3, 3) = A;
    augmented.topRightCorner(3, 2) = B;
    const Matrix exact = (augmented * tau).exp().topRightCorner(3, 2);
    EXPECT_LT((gamma_series(A, B, tau, 60) - exact).norm(), 1e-12 * std::max(1.0, exact.norm())) << tau;
  }
}

namespace {
// A linear plant under a controller with a fixed horizon, objectives and sets given.
struct LinearLoop {
  Executor executor;
  std::unique_ptr<Qss2> qss;
  std::unique_ptr<OdcController> controller;
  LinearLoop(const Matrix& A, const Matrix& B, const Vector& x0, const Vector& u0, ControllerConfig config) {
    Qss2Options options;
    options.dq_rel = Vector::Zero(A.rows());
    options.dq_min = Vector::Constant(A.rows(), 1e-3);
    qss = std::make_unique<Qss2>(std::make_shared<LinearPlant>(A, B), executor, x0, u0, options);
    controller = std::make_unique<OdcController>(*qss, std::move(config));
  }
};

std::shared_ptr<QuadraticObjective> quadratic(const char* name, std::vector<int> states, std::vector<double> weights,
                                              std::vector<double> references) {
  return std::make_shared<QuadraticObjective>(name, std::move(states), std::move(weights), std::move(references));
}
}  // namespace

TEST(Controller, LawWithTwoObjectivesAMultiInputSetAndANonDiagonalPByHand) {
  // Catches: a wrong factorial from the third series term on (the tau^3/6 term of c[0]);
  // 3 series terms instead of n (the -tau^4/24 term of c[2], n = 4); the objective weights
  // ignored (every E below carries a weight != 1); the off-diagonal entries of P dropped
  // (P(0,1) enters c[0] and c[1]); and P used beyond P[a_k, a_k] (P(0,2), P(1,2) must not
  // enter c[2]).
  //
  // x1' = x2, x2' = x3 + u2, x3' = u1 (a chain: A^3 = 0 on it), x4' = -x4 + u3.
  // Objective "chain": 2 (x1 - 1)^2 + 3 x2^2 + 0.5 x3^2 on {u1, u2};
  // objective "lag": 4 (x4 + 0.5)^2 on {u3}. tau = 0.8 (fixed), N = n = 4 terms (the paper's
  // choice: the first n terms of eq. 13).
  Matrix A = Matrix::Zero(4, 4), B = Matrix::Zero(4, 3);
  A(0, 1) = 1.0;
  A(1, 2) = 1.0;
  A(3, 3) = -1.0;
  B(2, 0) = 1.0;
  B(1, 1) = 1.0;
  B(3, 2) = 1.0;
  Vector x0(4), u0(3), u_f(3);
  x0 << 0.3, 0.4, -0.1, 0.5;
  u_f << 0.0, 0.2, -0.1;
  u0 << 0.3, -1.0, 0.3;  // u - u_f = (0.3, -1.2, 0.4)
  ControllerConfig config;
  config.objectives = {quadratic("chain", {0, 1, 2}, {2.0, 3.0, 0.5}, {1.0, 0.0, 0.0}),
                       quadratic("lag", {3}, {4.0}, {-0.5})};
  config.actuator_sets = {{0, 1}, {2}};
  config.rate_limit = (Vector(3) << 0.5, 1.0, 2.0).finished();
  config.lower = (Vector(3) << -1.0, -2.0, 0.0).finished();
  config.upper = (Vector(3) << 1.0, 2.0, 1.0).finished();
  config.P.resize(3, 3);
  config.P << 2.0, 0.8, 0.3, 0.8, 1.5, 0.2, 0.3, 0.2, 1.0;
  config.u_f = u_f;
  config.horizon.policy = Horizon::Policy::Fixed;
  config.horizon.length = 0.8;
  config.series_terms = 4;  // the paper's series (eq. 13), N = n
  LinearLoop loop(A, B, x0, u0, config);
  loop.controller->solve(0.0);
  const double tau = 0.8;
  // E_chain = (2*2*(0.3 - 1), 2*3*0.4, 2*0.5*(-0.1), 0) = (-2.8, 2.4, -0.1, 0).
  // E A = (0, -2.8, 2.4, 0), E A^2 = (0, 0, -2.8, 0), E A^3 = 0: three non-zero terms for u1,
  // E Gamma[:, u1] = tau (-0.1) + tau^2/2 (2.4) + tau^3/6 (-2.8); two for u2,
  // E Gamma[:, u2] = tau (2.4) + tau^2/2 (-2.8).
  // Penalty (u - u_f)^T P[a, a] over a = {u1, u2}: (0.3*2 - 1.2*0.8, 0.3*0.8 - 1.2*1.5) = (-0.36, -1.56).
  const double c_u1 = -0.1 * tau + 2.4 * tau * tau / 2 - 2.8 * tau * tau * tau / 6 + tau * (-0.36);  // 302/1875
  const double c_u2 = 2.4 * tau - 2.8 * tau * tau / 2 + tau * (-1.56);                             // -28/125
  // E_lag = (0, 0, 0, 2*4*(0.5 + 0.5)) = 8 at x4; A^k on x4 is (-1)^k: the four terms of
  // Gamma[x4, u3] are tau - tau^2/2 + tau^3/6 - tau^4/24. Penalty: 0.4 * P(2,2) only.
  const double gamma_lag = tau - tau * tau / 2 + std::pow(tau, 3) / 6 - std::pow(tau, 4) / 24;
  const double c_u3 = 8.0 * gamma_lag + tau * 0.4 * 1.0;  // 8824/1875
  const auto& c = loop.controller->last_c();
  ASSERT_EQ(c.size(), 2u);
  ASSERT_EQ(c[0].size(), 2);
  ASSERT_EQ(c[1].size(), 1);
  EXPECT_NEAR(c[0][0], 302.0 / 1875.0, 1e-14);
  EXPECT_NEAR(c[0][0], c_u1, 1e-14);
  EXPECT_NEAR(c[0][1], -28.0 / 125.0, 1e-14);
  EXPECT_NEAR(c[0][1], c_u2, 1e-14);
  EXPECT_NEAR(c[1][0], 8824.0 / 1875.0, 1e-13);
  EXPECT_NEAR(c[1][0], c_u3, 1e-13);
  // The slopes: c[u1] > 0 goes down, rate-limited: max(-0.5, (-1 - 0.3)/0.8) = -0.5;
  // c[u2] < 0 goes up, rate-limited: min(1, (2 + 1)/0.8) = 1; c[u3] > 0 goes down, limited
  // by the saturation over tau: max(-2, (0 - 0.3)/0.8) = -0.375.
  EXPECT_EQ(loop.qss->input_slope(0), -0.5);
  EXPECT_EQ(loop.qss->input_slope(1), 1.0);
  EXPECT_NEAR(loop.qss->input_slope(2), -0.375, 1e-15);
}

TEST(Controller, LawRunsTwelveTermsOnATwelveStatePlant) {
  // The kernel the law runs for n = 12 (series_row_12, the one the AUV uses), through
  // OdcController::solve, against references computed here without it. Catches a wrong
  // factorial from the third term on, 3 terms instead of 12, ignored weights and dropped
  // off-diagonal entries of P.
  const int n = 12, m = 3;
  Matrix A(n, n), B(n, m);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) A(i, j) = 0.25 * std::sin(1.0 + 7.0 * i + 3.0 * j) - (i == j ? 0.4 : 0.0);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < m; ++j) B(i, j) = std::cos(2.0 + 5.0 * i - 3.0 * j);
  Vector x0(n), u0(m), u_f(m);
  for (int i = 0; i < n; ++i) x0[i] = 0.1 * std::sin(0.7 * i + 0.2);
  u0 << 0.2, -0.3, 0.1;
  u_f << -0.1, 0.1, 0.0;
  Matrix P(m, m);
  P << 1.0, 0.4, 0.1, 0.4, 0.8, 0.2, 0.1, 0.2, 0.5;
  auto make_config = [&](double tau) {
    ControllerConfig config;
    config.objectives = {quadratic("a", {0, 4, 9}, {2.0, 0.5, 3.0}, {1.0, -0.5, 0.2}),
                         quadratic("b", {7, 11}, {5.0, 0.25}, {0.0, 1.0})};
    config.actuator_sets = {{0, 2}, {1}};
    config.rate_limit = Vector::Ones(m);
    config.lower = -Vector::Ones(m);
    config.upper = Vector::Ones(m);
    config.P = P;
    config.u_f = u_f;
    config.horizon.policy = Horizon::Policy::Fixed;
    config.horizon.length = tau;
    config.series_terms = 12;  // the paper's series (eq. 13), N = n = 12; 0 is the exact Gamma
    return config;
  };
  // The gradients E_k of the two objectives, written out.
  Matrix E = Matrix::Zero(2, n);
  E(0, 0) = 2 * 2.0 * (x0[0] - 1.0);
  E(0, 4) = 2 * 0.5 * (x0[4] + 0.5);
  E(0, 9) = 2 * 3.0 * (x0[9] - 0.2);
  E(1, 7) = 2 * 5.0 * (x0[7] - 0.0);
  E(1, 11) = 2 * 0.25 * (x0[11] - 1.0);
  const std::vector<std::vector<int>> sets = {{0, 2}, {1}};
  auto c_from = [&](const Matrix& gamma, double tau) {  // c over the sets, from a Gamma (n x m)
    std::vector<Vector> c(2);
    const Vector du = u0 - u_f;
    for (int k = 0; k < 2; ++k) {
      c[k].resize(static_cast<Eigen::Index>(sets[k].size()));
      for (std::size_t a = 0; a < sets[k].size(); ++a) {
        const int i = sets[k][a];
        double penalty = 0.0;
        for (int b : sets[k]) penalty += du[b] * P(b, i);
        c[k][a] = E.row(k).dot(gamma.col(i)) + tau * penalty;
      }
    }
    return c;
  };
  const double a_norm = A.norm();  // Frobenius, >= the 2-norm
  // (1) A short horizon, where the 12-term truncation is provably below the tolerance: the
  // remainder sum_{k>=12} A^k tau^(k+1)/(k+1)! B (|A| tau = 0.3) is at most
  // |B| tau (|A| tau)^12 / 13! / (1 - |A| tau / 14), here 5.6e-17, so
  // the law must agree with the exact integral (exp of [[A, B], [0, 0]] tau) to rounding.
  {
    const double tau = 0.3 / a_norm;
    const double remainder =
        B.norm() * tau * std::pow(a_norm * tau, 12) / 6227020800.0 / (1.0 - a_norm * tau / 14.0);
    ASSERT_LT(remainder, 1e-16);  // 5.6e-17
    Matrix augmented = Matrix::Zero(n + m, n + m);
    augmented.topLeftCorner(n, n) = A;
    augmented.topRightCorner(n, m) = B;
    const Matrix exact = (augmented * tau).exp().topRightCorner(n, m);
    const auto reference = c_from(exact, tau);
    LinearLoop loop(A, B, x0, u0, make_config(tau));
    loop.controller->solve(0.0);
    for (int k = 0; k < 2; ++k)
      for (Eigen::Index a = 0; a < reference[k].size(); ++a)
        EXPECT_NEAR(loop.controller->last_c()[k][a], reference[k][a], 1e-13 + E.row(k).norm() * remainder)
            << "objective " << k << " input " << a;
  }
  // (2) A long horizon (|A| tau = 8, tau = 3.1 s), where the truncation matters: the law must
  // be the sum of exactly 12 terms, formed here with explicit matrix powers. The 11- and
  // 13-term sums differ from it by 1e-6 and 1.4e-7 at least, the tolerance is 1e-11 (c is
  // about 6, the largest term about 400: rounding of order 1e-13), so this pins N = 12.
  {
    const double tau = 8.0 / a_norm;
    std::vector<Matrix> partial;  // partial[N] = sum_{k<N} A^k tau^(k+1)/(k+1)! B
    Matrix sum = Matrix::Zero(n, m), power = Matrix::Identity(n, n);
    double factor = 1.0;
    partial.push_back(sum);
    for (int k = 0; k < 13; ++k) {
      factor *= tau / (k + 1);
      sum += factor * power * B;
      power = power * A;
      partial.push_back(sum);
    }
    const auto twelve = c_from(partial[12], tau);
    const auto eleven = c_from(partial[11], tau);
    const auto thirteen = c_from(partial[13], tau);
    LinearLoop loop(A, B, x0, u0, make_config(tau));
    loop.controller->solve(0.0);
    for (int k = 0; k < 2; ++k)
      for (Eigen::Index a = 0; a < twelve[k].size(); ++a) {
        EXPECT_NEAR(loop.controller->last_c()[k][a], twelve[k][a], 1e-11) << "objective " << k << " input " << a;
        EXPECT_GT(std::abs(twelve[k][a] - eleven[k][a]), 1e-8);
        EXPECT_GT(std::abs(twelve[k][a] - thirteen[k][a]), 1e-8);
      }
    // The default, series_terms = 0: the exact integral (exp of [[A, B], [0, 0]] tau).
    Matrix augmented = Matrix::Zero(n + m, n + m);
    augmented.topLeftCorner(n, n) = A;
    augmented.topRightCorner(n, m) = B;
    const auto exact = c_from((augmented * tau).exp().topRightCorner(n, m), tau);
    ControllerConfig config = make_config(tau);
    config.series_terms = 0;
    LinearLoop exact_loop(A, B, x0, u0, config);
    exact_loop.controller->solve(0.0);
    for (int k = 0; k < 2; ++k)
      for (Eigen::Index a = 0; a < exact[k].size(); ++a)
        EXPECT_NEAR(exact_loop.controller->last_c()[k][a], exact[k][a], 1e-10 * std::abs(exact[k][a]))
            << "objective " << k << " input " << a;
  }
}

TEST(Controller, AtLeastHorizonIsTheTimeToTheNextEventWhenThatIsLonger) {
  // Catches the at_least horizon replaced by fixed. x' = u with u = 0.5 from x = 0, dQ = 0.2:
  // the quantised trajectory starts flat (q = 0), so |x - q| = 0.5 t reaches the quantum at
  // t = 0.4 s, the time to the first integrator event (by hand).
  auto horizon_of = [](Horizon::Policy policy, double length) {
    Matrix A = Matrix::Zero(1, 1), B = Matrix::Ones(1, 1);
    Executor executor;
    Qss2Options options;
    options.dq_rel = Vector::Zero(1);
    options.dq_min = Vector::Constant(1, 0.2);
    Qss2 qss(std::make_shared<LinearPlant>(A, B), executor, Vector::Zero(1), Vector::Constant(1, 0.5), options);
    ControllerConfig config;
    config.objectives = {quadratic("x", {0}, {1.0}, {1.0})};
    config.actuator_sets = {{0}};
    config.rate_limit = Vector::Ones(1);
    config.lower = -Vector::Ones(1);
    config.upper = Vector::Ones(1);
    config.P = Matrix::Identity(1, 1);
    config.u_f = Vector::Zero(1);
    config.horizon.policy = policy;
    config.horizon.length = length;
    OdcController controller(qss, config);
    controller.solve(0.0);
    return controller.last_horizon();
  };
  EXPECT_NEAR(horizon_of(Horizon::Policy::AtLeast, 0.1), 0.4, 1e-12);  // max(0.4, 0.1)
  EXPECT_EQ(horizon_of(Horizon::Policy::AtLeast, 1.0), 1.0);            // max(0.4, 1.0)
  EXPECT_EQ(horizon_of(Horizon::Policy::Fixed, 0.1), 0.1);
  EXPECT_NEAR(horizon_of(Horizon::Policy::Literal, 0.1), 0.4, 1e-12);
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
      OdcController controller(qss, config);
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
  // The horizon's one validator (horizon.hpp) speaks for the controller as for a scenario.
  expect_error([](ControllerConfig& c) { c.horizon.length = 0.0; },
               "controller: horizon.length: the horizon length must lie in (0, 600] s");
  expect_error([](ControllerConfig& c) { c.horizon.max_length = 0.1; },
               "controller: horizon.max_length: the horizon cap 0.1 s must be >= horizon.length = 1.8 s");
}

#include "plants/npsauv.hpp"
#include "scenario.hpp"

namespace {
// The paper's preset as a bare QSS2 integrator and ODC controller on one executor.
struct PaperParts {
  Scenario s = paper_scenario();
  std::shared_ptr<NpsAuv> plant = std::make_shared<NpsAuv>();
  Executor executor;
  Qss2 qss;
  OdcController controller;
  static Qss2Options options_of(const Scenario& s) {
    Qss2Options options;
    options.dq_rel = Vector::Constant(12, s.dq_rel);
    options.dq_min = s.dq_min;
    return options;
  }
  PaperParts() : qss(plant, executor, s.x0, s.u0, options_of(s)), controller(qss, controller_config(s, *plant)) {}
};

// The paper's closed loop for `t_end` seconds, sampled once per second.
std::vector<double> paper_loop(bool prefetch, double t_end, std::int64_t* f_evaluations, double sample = 1.0) {
  PaperParts loop;
  loop.qss.prefetch_input_columns(prefetch);
  std::vector<double> samples;
  for (double t = sample; t <= t_end + 1e-12; t += sample) {
    while (loop.executor.step(t)) {
    }
    for (int i = 0; i < 12; ++i) samples.push_back(loop.qss.state(i, t));
  }
  *f_evaluations = loop.qss.f_evaluations();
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

namespace {
// After each event that made a calculation: whether A is, bit for bit, the A of the calculation
// before (registered after the controller's driver, so it sees the A the controller saw).
struct ModelWatch final : IntegratorObserver {
  const OdcController& controller;
  std::int64_t seen = 0, unchanged = 0;
  Matrix last;
  explicit ModelWatch(const OdcController& c) : controller(c) {}
  void after_event(Integrator& integrator, EventKind, int, double) override {
    if (controller.calculations() == seen) return;
    seen = controller.calculations();
    const Matrix A = integrator.jacobian().leftCols(integrator.n_states());
    if (last.size() != 0 && std::memcmp(A.data(), last.data(), sizeof(double) * A.size()) == 0) ++unchanged;
    last = A;
  }
};
}  // namespace

TEST(Controller, ACalculationAfterAnEventThatLeftAUnchangedReusesTheLadder) {
  // x, y and z feed nothing back: an event of one of them leaves A as it was, and the
  // calculation after it reuses the ladder (test_gamma.cpp shows that reuse is bit for bit).
  // The count is that of the calculations that saw the same A as the one before.
  PaperParts loop;
  ModelWatch watch(loop.controller);
  loop.qss.add_observer(&watch);
  while (loop.executor.step(20.0)) {
  }
  const GammaLadder& ladder = loop.controller.ladder();
  EXPECT_EQ(ladder.builds(), loop.controller.calculations());
  EXPECT_GT(watch.unchanged, 0);
  EXPECT_EQ(ladder.reuses(), watch.unchanged);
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
