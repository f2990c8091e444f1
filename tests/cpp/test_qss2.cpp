// The C++ side of the QSS2 validation: the same checks as tests/test_qss2.py, without Python.
#include <gtest/gtest.h>

#include <unsupported/Eigen/MatrixFunctions>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <memory>
#include <random>

#include "qss/qss2.hpp"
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
  // Source: the public qss-solver engine (QSS2, numerical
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

namespace {
// The band solve as it was before the sign shortcuts: both quadratics, both roots of each,
// every division done. time_to_band must return exactly (bit for bit) what this returns.
double plain_root(double c, double b, double a) {
  if (c == 0.0) {
    if (b == 0.0) return kNever;
    const double tau = -a / b;
    return tau > 0.0 ? tau : kNever;
  }
  const double discriminant = b * b - 4.0 * c * a;
  if (!std::isfinite(discriminant)) {
    const double scale = std::max({std::abs(a), std::abs(b), std::abs(c)});
    return plain_root(c / scale, b / scale, a / scale);
  }
  if (discriminant < 0.0) return kNever;
  const double q = -0.5 * (b + std::copysign(std::sqrt(discriminant), b));
  double best = kNever;
  const double r1 = q / c;
  if (r1 > 0.0) best = r1;
  if (q != 0.0) {
    const double r2 = a / q;
    if (r2 > 0.0 && r2 < best) best = r2;
  }
  return best;
}

double plain_time_to_band(double a, double b, double c, double dq) {
  if (std::abs(a) >= dq * (1.0 - 1e-9)) return 0.0;
  return std::min(plain_root(c, b, a - dq), plain_root(c, b, a + dq));
}
}  // namespace

TEST(Qss2, TimeToBandEqualsThePlainTwoRootSolveBitForBit) {
  // Random coefficients over many decades and both signs, signed zeros, a = 0 (a state just
  // requantised), coefficients whose squares overflow and ones that underflow.
  std::mt19937_64 rng(15);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::uniform_real_distribution<double> decade(-300.0, 300.0);
  auto value = [&](int kind) {
    switch (kind) {
      case 0: return 0.0;
      case 1: return -0.0;
      case 2: return unit(rng);
      default: return std::copysign(std::pow(10.0, decade(rng)), unit(rng));
    }
  };
  int compared = 0, finite = 0;
  for (int round = 0; round < 400000; ++round) {
    const double dq = std::pow(10.0, decade(rng) / 2.0);
    const int kind_a = static_cast<int>(rng() % 5);
    const double a = kind_a == 0 ? 0.0 : kind_a == 1 ? -0.0 : dq * unit(rng);
    const double b = value(static_cast<int>(rng() % 5));
    const double c = value(static_cast<int>(rng() % 5));
    const double expected = plain_time_to_band(a, b, c, dq);
    const double got = time_to_band(a, b, c, dq);
    ASSERT_EQ(std::memcmp(&expected, &got, sizeof(double)), 0)
        << "a=" << a << " b=" << b << " c=" << c << " dq=" << dq << ": " << got << " != " << expected;
    ++compared;
    if (got != kNever) ++finite;
  }
  EXPECT_EQ(compared, 400000);
  EXPECT_GT(finite, 100000);  // most cases reach a band: the comparison is not of kNever only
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

// ---- States whose derivative depends on no variable, or only on inputs ----------------

#include <cstdlib>

#include "scenario.hpp"

namespace {

// x' = v, v' = -g: the falling body. f_v depends on nothing at all (an empty row of the
// dependency pattern), so no variable's event ever reaches it; only the first evaluation can
// give it its slope. With or without a declared pattern (then probed) and exact columns.
class FallingBody final : public Plant {
 public:
  FallingBody(bool declare_pattern, bool exact) : declare_pattern_(declare_pattern), exact_(exact) {}
  static constexpr double kG = 9.81;
  int n_states() const override { return 2; }
  int n_inputs() const override { return 0; }
  std::string name() const override { return "FallingBody"; }
  void derivatives(const double* x, const double*, double* xdot) const override {
    xdot[0] = x[1];
    xdot[1] = -kG;
  }
  bool has_jacobian() const override { return exact_; }
  void jacobian_column(const double*, const double*, int k, double* column) const override {
    column[0] = k == 1 ? 1.0 : 0.0;
    column[1] = 0.0;
  }
  DependencyPattern dependency_pattern() const override {
    if (!declare_pattern_) return {};
    DependencyPattern p = DependencyPattern::Constant(2, 2, false);
    p(0, 1) = true;
    return p;
  }

 private:
  bool declare_pattern_, exact_;
};

struct Modes {
  JacobianMode jacobian;
  SecondDerivative second;
};
const Modes kEveryMode[] = {{JacobianMode::Plant, SecondDerivative::Directional},
                            {JacobianMode::Plant, SecondDerivative::HeldJacobian},
                            {JacobianMode::Numerical, SecondDerivative::Directional},
                            {JacobianMode::Numerical, SecondDerivative::HeldJacobian}};

}  // namespace

TEST(Qss2EmptyRows, FallingBodyMatchesItsClosedFormFromTheStart) {
  // Closed form: v = -g t, x = 100 - g t^2 / 2 ([21.52, -39.24] at t = 4 s). v' is constant,
  // so QSS2 follows v exactly (to rounding); x' = q_v with |q_v - v| <= dQ_v, so
  // |x - x_exact| <= dQ_v t (the QSS error bound of an integrator chain). An engine that
  // kept v's slope at 0 would leave the body hung at [100, 0].
  const double dq = 1e-3, t_end = 4.0;
  for (bool declared : {true, false})
    for (bool exact : {true, false})
      for (const Modes& modes : kEveryMode) {
        auto options = options_for(2, t_end, 0.0, dq, {1.0, 2.0, 4.0});
        options.qss.jacobian = modes.jacobian;
        options.qss.second_derivative = modes.second;
        Vector x0(2);
        x0 << 100.0, 0.0;
        Simulation sim(std::make_shared<FallingBody>(declared, exact), x0, Vector(), options);
        sim.run();
        const auto& t = sim.sampler().times();
        const auto& x = sim.sampler().values();
        ASSERT_EQ(t.size(), 3u);
        for (std::size_t s = 0; s < t.size(); ++s) {
          SCOPED_TRACE("declared=" + std::to_string(declared) + " exact=" + std::to_string(exact) +
                       " t=" + std::to_string(t[s]));
          EXPECT_NEAR(x[2 * s + 1], -FallingBody::kG * t[s], 1e-12);
          EXPECT_NEAR(x[2 * s], 100.0 - 0.5 * FallingBody::kG * t[s] * t[s], dq * t[s]);
        }
        EXPECT_NEAR(x[4], 21.52, 0.005);
        EXPECT_NEAR(x[5], -39.24, 1e-9);
      }
}

TEST(Qss2EmptyRows, DoubleIntegratorDrivenByAnInputFollowsItsInputEvent) {
  // LinearPlant with a zero row of A: x' = v, v' = u (v depends on the input only), u = 2
  // from t = 0 and -1 from an input event at t = 5 s. Closed form: v = 2 t, x = t^2 up to
  // 5 s; then v = 10 - (t - 5), x = 25 + 10 (t - 5) - (t - 5)^2 / 2: [62.5, 5] at t = 10 s.
  // v' is piecewise constant, so v is exact to rounding, and |x - x_exact| <= dQ_v t. The
  // input event must move v's slope, the second check.
  Matrix A(2, 2), B(2, 1);
  A << 0, 1, 0, 0;
  B << 0, 1;
  const double dq = 1e-3;
  for (const Modes& modes : kEveryMode) {
    auto options = options_for(2, 10.0, 0.0, dq, {2.5, 5.0, 7.5, 10.0});
    options.qss.jacobian = modes.jacobian;
    options.qss.second_derivative = modes.second;
    Simulation sim(std::make_shared<LinearPlant>(A, B), Vector::Zero(2), Vector::Constant(1, 2.0), options);
    sim.time_events().add(5.0, [&sim](double t) {
      const double value = -1.0, slope = 0.0;
      sim.qss().set_inputs(t, {0}, &value, &slope);
    });
    sim.run();
    const auto& t = sim.sampler().times();
    const auto& x = sim.sampler().values();
    ASSERT_EQ(t.size(), 4u);
    for (std::size_t s = 0; s < t.size(); ++s) {
      const double after = std::max(0.0, t[s] - 5.0), before = std::min(t[s], 5.0);
      const double v = 2.0 * before - after;
      const double position = before * before + 2.0 * before * after - 0.5 * after * after;
      SCOPED_TRACE("t=" + std::to_string(t[s]));
      EXPECT_NEAR(x[2 * s + 1], v, 1e-12);
      EXPECT_NEAR(x[2 * s], position, dq * t[s]);
    }
    EXPECT_NEAR(x[6], 62.5, 0.01);
    EXPECT_NEAR(x[7], 5.0, 1e-12);
  }
}

// ---- The memory budget ---------------------------------------------------------------

TEST(MemoryBudget, RequestedSamplesBeyondTheBudgetAreRefusedBeforeTheRun) {
  auto plant = std::make_shared<VanDerPol>(1.0);
  Vector x0(2);
  x0 << 2, 0;
  std::vector<double> samples(1000);
  for (std::size_t k = 0; k < samples.size(); ++k) samples[k] = 0.01 * static_cast<double>(k);
  auto options = options_for(2, 10.0, 1e-3, 1e-6, samples);
  options.memory_budget = 1000 * 24 - 1;  // 1000 samples of t, x0, x1: 24 bytes each, one byte short
  try {
    Simulation sim(plant, x0, Vector(), options);
    ADD_FAILURE() << "no error";
  } catch (const MemoryBudgetError& error) {
    const std::string what = error.what();
    EXPECT_NE(what.find("sample_times: 1000 samples of 24 bytes need 24 kB"), std::string::npos) << what;
    EXPECT_NE(what.find("memory budget of 23.999 kB"), std::string::npos) << what;
  }
  options.memory_budget = 1000 * 24;  // exactly enough
  Simulation sim(plant, x0, Vector(), options);
  sim.run();
  EXPECT_EQ(sim.sampler().times().size(), 1000u);
}

TEST(MemoryBudget, ARecordThatOutgrowsTheBudgetStopsTheRun) {
  // t_end = 1e12 s with a sample at every requantisation: without a bound the record grows
  // until the machine has no memory left. A budget of 1 MB holds 41666 rows of 24 bytes.
  auto plant = std::make_shared<VanDerPol>(1.0);
  Vector x0(2);
  x0 << 2, 0;
  auto options = options_for(2, 1e12, 1e-3, 1e-6);
  options.memory_budget = 1000000;
  Simulation sim(plant, x0, Vector(), options);
  try {
    sim.run();
    ADD_FAILURE() << "no error";
  } catch (const MemoryBudgetError& error) {
    const std::string what = error.what();
    EXPECT_NE(what.find("outgrew its memory budget of 1 MB"), std::string::npos) << what;
    EXPECT_NE(what.find("sample_times"), std::string::npos) << what;
  }
  EXPECT_LE(sim.sampler().times().size(), 1000000u / 24);
  EXPECT_GE(sim.sampler().times().size(), 1000000u / 24 - 1);
  EXPECT_LE(sim.sampler().times().capacity() * 8 + sim.sampler().values().capacity() * 8, 1000000u + 24);

  // The event log is bounded by the same budget (16 bytes per event on top of the samples).
  options.qss.log_events = true;
  options.sample_times = {1.0};
  Simulation logged(plant, x0, Vector(), options);
  EXPECT_THROW(logged.run(), MemoryBudgetError);
  EXPECT_LE(logged.qss().event_log().size() * sizeof(EventRecord) + 24, 1000000u);
}

TEST(MemoryBudget, DefaultIsAQuarterOfPhysicalMemoryOrTheEnvironmentVariable) {
  const char* saved = std::getenv("QSSCONTROL_MEMORY_BUDGET");
  const std::string previous = saved ? saved : "";
  unsetenv("QSSCONTROL_MEMORY_BUDGET");
  ASSERT_GT(physical_memory(), 0u);
  EXPECT_EQ(default_memory_budget(), physical_memory() / 4);
  const std::pair<const char*, std::size_t> cases[] = {
      {"2000000", 2000000}, {"2e9", 2000000000}, {"512M", 512000000}, {"4G", 4000000000},
      {"4GB", 4000000000}, {"1Ki", 1024}, {"2GiB", std::size_t{2} << 30}, {"3 k", 3000}};
  for (const auto& [text, bytes] : cases) {
    setenv("QSSCONTROL_MEMORY_BUDGET", text, 1);
    EXPECT_EQ(default_memory_budget(), bytes) << text;
  }
  for (const char* bad : {"lots", "-5", "0", "4X", "nan", "1e30"}) {
    setenv("QSSCONTROL_MEMORY_BUDGET", bad, 1);
    EXPECT_THROW(default_memory_budget(), std::invalid_argument) << bad;
  }
  if (saved) setenv("QSSCONTROL_MEMORY_BUDGET", previous.c_str(), 1);
  else unsetenv("QSSCONTROL_MEMORY_BUDGET");
}

TEST(MemoryBudget, AScenarioBeyondTheBudgetIsRefusedBeforeItRuns) {
  Scenario s = paper_scenario();
  // 300 s every 0.1 s: 3002 samples (0, 0.1, ..., 300 and a spare) of 8 (1 + 12 + 6 + 6 + 1
  // + 3 objective horizons + 3 objective values + 4 terms) + 8 + 4 = 300 bytes.
  EXPECT_EQ(scenario_sample_count(s.t_end, s.sample_period), 3002u);
  EXPECT_EQ(scenario_sample_bytes(s), 300u);
  try {
    ScenarioRun run(s, 3002 * 300 - 1);
    ADD_FAILURE() << "no error";
  } catch (const MemoryBudgetError& error) {
    const std::string what = error.what();
    EXPECT_NE(what.find("sample_period: t_end / sample_period gives 3002 samples of 300 bytes, 900.6 kB"),
              std::string::npos) << what;
  }
  s.t_end = 1.0;
  const ScenarioResult r = run_scenario(s, 12 * 300);  // 0, 0.1, ..., 1.0 and the spare
  EXPECT_EQ(r.t.size(), 11u);
}
