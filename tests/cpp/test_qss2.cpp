// The C++ side of the QSS2 validation: the same checks as tests/test_qss2.py, without Python.
#include <gtest/gtest.h>

#include <unsupported/Eigen/MatrixFunctions>
#include <cmath>
#include <functional>
#include <memory>

#include "plants/basic.hpp"
#include "simulation.hpp"

using namespace qsscontrol;

namespace {

SimulationOptions options_for(int n, double t_end, double dq_rel, double dq_min,
                              std::vector<double> samples = {}) {
  SimulationOptions options;
  options.t_end = t_end;
  options.qss.dq_rel = Vector::Constant(n, dq_rel);
  options.qss.dq_min = Vector::Constant(n, dq_min);
  options.sample_times = std::move(samples);
  return options;
}

// Classical RK4 with a small fixed step: a reference accurate to ~1e-12 on these problems.
Vector rk4(const std::function<Vector(const Vector&)>& f, Vector x, double t_end, double h) {
  const int steps = static_cast<int>(std::round(t_end / h));
  h = t_end / steps;
  for (int s = 0; s < steps; ++s) {
    const Vector k1 = f(x), k2 = f(x + 0.5 * h * k1), k3 = f(x + 0.5 * h * k2), k4 = f(x + h * k3);
    x += h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  return x;
}

double slope(const std::vector<double>& x, const std::vector<double>& y) {
  double mx = 0, my = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    mx += std::log(x[i]) / x.size();
    my += std::log(y[i]) / y.size();
  }
  double sxy = 0, sxx = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sxy += (std::log(x[i]) - mx) * (std::log(y[i]) - my);
    sxx += (std::log(x[i]) - mx) * (std::log(x[i]) - mx);
  }
  return sxy / sxx;
}

}  // namespace

TEST(Qss2, LinearErrorStaysWithinKofmanBound) {
  Matrix A(2, 2);
  A << 0, 1, -2, -3;
  Vector x0(2);
  x0 << 1, 0;
  // Eigenvalues -1 and -2 are real, so the bound is |V| |V^-1| dQ.
  Matrix V(2, 2);
  V << 1, 1, -1, -2;
  const Matrix amplification = V.cwiseAbs() * V.inverse().cwiseAbs();
  for (double dq : {1e-2, 1e-3, 1e-4}) {
    std::vector<double> samples;
    for (int k = 0; k <= 200; ++k) samples.push_back(0.05 * k);
    Simulation sim(std::make_shared<LinearPlant>(A, Matrix(2, 0)), x0, Vector(), options_for(2, 10.0, 0.0, dq, samples));
    sim.run();
    const Vector bound = amplification * Vector::Constant(2, dq);
    const auto& t = sim.sampler().times();
    const auto& x = sim.sampler().values();
    ASSERT_EQ(t.size(), samples.size());
    for (std::size_t s = 0; s < t.size(); ++s) {
      const Vector exact = (A * t[s]).exp() * x0;
      for (int i = 0; i < 2; ++i) ASSERT_LE(std::abs(x[2 * s + i] - exact[i]), bound[i]) << "t=" << t[s];
    }
  }
}

TEST(Qss2, VanDerPolFirstOrderAccuracyAndSquareRootEventGrowth) {
  auto plant = std::make_shared<VanDerPol>(1.0);
  Vector x0(2);
  x0 << 2, 0;
  const Vector reference = rk4([&](const Vector& x) { return plant->evaluate(x, Vector()); }, x0, 100.0, 1e-3);
  std::vector<double> quanta{1e-2, 1e-3, 1e-4, 1e-5}, errors, counts;
  for (double dq : quanta) {
    Simulation sim(plant, x0, Vector(), options_for(2, 100.0, dq, 1e-3 * dq, {100.0}));
    sim.run();
    const auto& x = sim.sampler().values();
    errors.push_back(std::max(std::abs(x[0] - reference[0]), std::abs(x[1] - reference[1])));
    counts.push_back(sim.executor().counters().per_kind[0]);
  }
  EXPECT_NEAR(slope(quanta, errors), 1.0, 0.2);
  EXPECT_NEAR(slope(quanta, counts), -0.5, 0.05);
}

TEST(Qss2, LotkaVolterraMatchesQssSolver) {
  // qss-solver's QSS2: requantisations and its maximum errors in x1 and x2 over the run.
  // Source: the project's issue 2 (test 3), the public qss-solver engine (QSS2, numerical
  // derivatives) on x' = 0.1 x1 - 0.1 x1 x2, 0.1 x1 x2 - 0.1 x2 from (0.5, 0.5) to t = 300,
  // dQmin = 1e-6. The same numbers and tolerances as tests/test_qss2.py (reasons there).
  struct Case {
    double dq_rel, count, error1, error2;
  };
  const Case cases[] = {{1e-3, 1077, 3.2e-3, 4.5e-3}, {1e-4, 3416, 4.7e-4, 6.0e-4}, {1e-5, 10814, 5.0e-5, 6.4e-5}};
  // Measured here: 1077 / 3416 / 10812 events (at most 0.02 % off); errors sampled once a
  // second 0.990-1.015x (x1) and 0.994-1.030x (x2) qss-solver's. Counts to 0.1 % (five
  // times the largest difference), errors within 0.95-1.10x: qss-solver's carry two
  // significant digits (up to 1.6 % rounding) and a maximum depends on where it is sampled.
  const double count_tolerance = 1e-3, low = 0.95, high = 1.10;
  auto plant = std::make_shared<LotkaVolterra>();
  Vector x0(2);
  x0 << 0.5, 0.5;
  // The reference: RK4 with 1 ms steps (error ~1e-13 here) sampled every second.
  std::vector<double> samples;
  std::vector<Vector> reference;
  Vector x = x0;
  for (int k = 0; k <= 300; ++k) {
    samples.push_back(k);
    reference.push_back(x);
    x = rk4([&](const Vector& y) { return plant->evaluate(y, Vector()); }, x, 1.0, 1e-3);
  }
  for (const Case& c : cases) {
    Simulation sim(plant, x0, Vector(), options_for(2, 300.0, c.dq_rel, 1e-6, samples));
    sim.run();
    const auto& events = sim.qss().events_per_state();
    EXPECT_NEAR(events[0] + events[1], c.count, count_tolerance * c.count) << "dq_rel=" << c.dq_rel;
    double e1 = 0, e2 = 0;
    for (std::size_t s = 0; s < samples.size(); ++s) {
      e1 = std::max(e1, std::abs(sim.sampler().values()[2 * s] - reference[s][0]));
      e2 = std::max(e2, std::abs(sim.sampler().values()[2 * s + 1] - reference[s][1]));
    }
    EXPECT_GE(e1, low * c.error1) << "dq_rel=" << c.dq_rel;
    EXPECT_LE(e1, high * c.error1) << "dq_rel=" << c.dq_rel;
    EXPECT_GE(e2, low * c.error2) << "dq_rel=" << c.dq_rel;
    EXPECT_LE(e2, high * c.error2) << "dq_rel=" << c.dq_rel;
  }
}

TEST(Qss2, NumericalJacobianOfALinearPlantIsItsMatrices) {
  Matrix A(3, 3), B(3, 1);
  A << 0, 1, 0, -2, -3, 0.5, 0, 0.2, -1;
  B << 0, 1, 0.3;
  Vector x0(3);
  x0 << 1, 0, -1;
  auto options = options_for(3, 5.0, 1e-4, 1e-6, {5.0});
  options.qss.jacobian = JacobianMode::Numerical;
  Simulation sim(std::make_shared<LinearPlant>(A, B), x0, Vector::Constant(1, 0.7), options);
  sim.run();
  const Matrix& J = sim.qss().jacobian();
  EXPECT_LT((J.leftCols(3) - A).cwiseAbs().maxCoeff(), 1e-7);
  EXPECT_LT((J.rightCols(1) - B).cwiseAbs().maxCoeff(), 1e-7);
}

TEST(Qss2, NumericalJacobianColumnsMatchAnalyticAtTheirOperatingPoints) {
  auto plant = std::make_shared<VanDerPol>(1.0);
  Vector x0(2);
  x0 << 2, 0;
  auto options = options_for(2, 7.3, 1e-5, 1e-8, {7.3});
  options.qss.jacobian = JacobianMode::Numerical;
  Simulation sim(plant, x0, Vector(), options);
  sim.run();
  const Matrix& J = sim.qss().jacobian();
  for (int k = 0; k < 2; ++k) {
    const Vector point = sim.qss().jacobian_points().col(k);
    const Matrix exact = plant->jacobian(point, Vector());
    for (int j = 0; j < 2; ++j) EXPECT_NEAR(J(j, k), exact(j, k), 1e-6 * std::max(1.0, std::abs(exact(j, k))));
  }
}

TEST(Qss2, RunsAreBitIdentical) {
  auto plant = std::make_shared<VanDerPol>(1.0);
  Vector x0(2);
  x0 << 2, 0;
  Simulation a(plant, x0, Vector(), options_for(2, 20.0, 1e-4, 1e-7));
  Simulation b(plant, x0, Vector(), options_for(2, 20.0, 1e-4, 1e-7));
  a.run();
  b.run();
  EXPECT_EQ(a.sampler().times(), b.sampler().times());
  EXPECT_EQ(a.sampler().values(), b.sampler().values());
  EXPECT_EQ(a.qss().events_per_state(), b.qss().events_per_state());
}

TEST(Qss2, TimeToBandIsCancellationFree) {
  // A tiny curvature with a large slope: the naive formula loses the small root.
  const double tau = time_to_band(0.0, 1e8, 1e-8, 1e-6);
  EXPECT_NEAR(tau, 1e-14, 1e-26);
  EXPECT_EQ(time_to_band(0.0, 0.0, 0.0, 1e-3), kNever);
  EXPECT_EQ(time_to_band(1e-3, 1.0, 0.0, 1e-3), 0.0);  // already on the band: immediate
  EXPECT_NEAR(time_to_band(0.0, 0.0, 4.0, 1e-2), 0.05, 1e-15);
  EXPECT_NEAR(time_to_band(0.5e-3, -1.0, 0.0, 1e-3), 1.5e-3, 1e-15);  // the lower band
}

TEST(Qss2, BadOptionsThrow) {
  auto plant = std::make_shared<VanDerPol>(1.0);
  Vector x0(2);
  x0 << 2, 0;
  EXPECT_THROW(Simulation(plant, x0, Vector(), options_for(2, 1.0, 1e-3, 0.0)), std::invalid_argument);
  EXPECT_THROW(Simulation(plant, x0, Vector(), options_for(2, -1.0, 1e-3, 1e-6)), std::invalid_argument);
  EXPECT_THROW(Simulation(plant, Vector::Zero(3), Vector(), options_for(2, 1.0, 1e-3, 1e-6)), std::invalid_argument);
}

TEST(Qss2, ADivergingSolutionIsFollowedAndThenStopsWithAnError) {
  // x' = 5x grows by e^5 a second: the band roots must survive coefficients whose squares
  // overflow, and the run must end with an error once x itself leaves the doubles.
  Matrix A = Matrix::Constant(1, 1, 5.0);
  auto options = options_for(1, 1000.0, 1e-3, 1e-6, {50.0, 1000.0});
  Simulation sim(std::make_shared<LinearPlant>(A, Matrix(1, 0)), Vector::Ones(1), Vector(), options);
  try {
    sim.run();
    ADD_FAILURE() << "no error";
  } catch (const SimulationError& error) {
    EXPECT_NE(std::string(error.what()).find("not finite"), std::string::npos) << error.what();
  }
  // Before overflow the samples follow e^(5 t): on an unstable mode the relative error grows
  // like lambda t dq_rel = 0.25 at t = 50 s, and is of that order.
  ASSERT_GE(sim.sampler().times().size(), 1u);
  EXPECT_NEAR(sim.sampler().values()[0] / std::exp(250.0), 1.0, 0.25);
}
