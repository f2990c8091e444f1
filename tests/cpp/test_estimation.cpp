// The estimation building blocks: the ocean current against the analytic moments of its discretised
// Gauss-Markov process, the NPS AUV II in a current (zero current is npsauv.m bit for bit; a
// uniform current is a Galilean change of frame; exact Jacobian), the sensors' noise, bias,
// dropouts and configuration errors, and the EKF against closed-form Kalman recursions.
#include <gtest/gtest.h>

#include <unsupported/Eigen/MatrixFunctions>

#include <cmath>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "estimation/ekf.hpp"
#include "estimation/estimated_state.hpp"
#include "estimation/ocean_current.hpp"
#include "estimation/sensors.hpp"
#include "plant_descriptor.hpp"
#include "plants/basic.hpp"
#include "plants/npsauv.hpp"

using namespace qsscontrol;
using namespace qsscontrol::estimation;

namespace {

constexpr double kPi = 3.14159265358979323846;

template <class F>
std::string error_of(F f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(no error)";
}

// ---------------------------------------------------------------------------------------------
// Ocean current

OceanCurrentConfig gauss_markov(double mean, double T, double sigma, double step,
                                OceanCurrentConfig::Discretisation d, std::uint64_t seed) {
  OceanCurrentConfig c;
  c.mode = OceanCurrentConfig::Mode::GaussMarkov;
  c.discretisation = d;
  c.step = step;
  c.speed = {mean, mean, T, sigma, 0.0, 100.0};
  c.direction = {0.5, 0.5, T, sigma, -100.0, 100.0};
  c.seed = seed;
  return c;
}

// Bartlett's large-sample variance of the lag-L sample autocorrelation of an AR(1) with
// factor a (rho_k = a^|k|), times N.
double bartlett(double a, int L) {
  auto rho = [a](int k) { return std::pow(a, std::abs(k)); };
  double s = 0.0;
  for (int k = -2000; k <= 2000; ++k)
    s += rho(k) * rho(k) + rho(k + L) * rho(k - L) - 4.0 * rho(L) * rho(k) * rho(k - L) +
         2.0 * rho(k) * rho(k) * rho(L) * rho(L);
  return s;
}

void check_statistics(OceanCurrentConfig::Discretisation d) {
  const double step = 0.1, T = 1.0, sigma = 0.01, mean = 1.0;
  OceanCurrent current(gauss_markov(mean, T, sigma, step, d, 7));
  const GaussMarkovStatistics st = stationary_statistics(current.config().speed, step, d);
  const double a = st.a;
  const int N = 1000000, L = 10;  // L steps = T: the lag with autocorrelation a^L ~ 1/e
  // Start in the stationary regime: burn in 50 correlation times.
  for (int k = 0; k < 500; ++k) current.step();
  std::vector<double> v(N);
  for (int k = 0; k < N; ++k) {
    current.step();
    v[k] = current.speed();
  }
  double m = 0.0;
  for (double x : v) m += x;
  m /= N;
  double c0 = 0.0, c1 = 0.0, cL = 0.0;
  for (int k = 0; k < N; ++k) {
    c0 += (v[k] - m) * (v[k] - m);
    if (k + 1 < N) c1 += (v[k] - m) * (v[k + 1] - m);
    if (k + L < N) cL += (v[k] - m) * (v[k + L] - m);
  }
  c0 /= N;
  // Standard errors of the estimators for an AR(1): 4 of them as the tolerance.
  const double se_mean = std::sqrt(st.variance / N * (1.0 + a) / (1.0 - a));
  const double se_var = st.variance * std::sqrt(2.0 / N * (1.0 + a * a) / (1.0 - a * a));
  EXPECT_NEAR(m, mean, 4.0 * se_mean);
  EXPECT_NEAR(c0, st.variance, 4.0 * se_var);
  EXPECT_NEAR(c1 / N / c0, a, 4.0 * std::sqrt(bartlett(a, 1) / N));
  EXPECT_NEAR(cL / N / c0, std::pow(a, L), 4.0 * std::sqrt(bartlett(a, L) / N));
  // The correlation time -h / ln a: T itself for the exact form.
  if (d == OceanCurrentConfig::Discretisation::Exact) {
    EXPECT_NEAR(st.correlation_time, T, 1e-12);
  } else {
    EXPECT_NEAR(st.correlation_time, -step / std::log(1.0 - step / T), 1e-12);
  }
}

}  // namespace

TEST(OceanCurrent, ExactDiscretisationHasTheStationaryMomentsOfTheAr1) {
  check_statistics(OceanCurrentConfig::Discretisation::Exact);
}

TEST(OceanCurrent, EulerDiscretisationHasTheStationaryMomentsOfTheAr1) {
  check_statistics(OceanCurrentConfig::Discretisation::Euler);
}

TEST(OceanCurrent, StationaryVarianceFormula) {
  // sigma^2 / (1 - a^2) with a = exp(-h/T): the Lyapunov equation of the AR(1).
  GaussMarkovConfig c{0.0, 0.0, 2.0, 0.3, -1e9, 1e9};
  const auto st = stationary_statistics(c, 0.5, OceanCurrentConfig::Discretisation::Exact);
  EXPECT_DOUBLE_EQ(st.a, std::exp(-0.25));
  EXPECT_DOUBLE_EQ(st.variance, 0.09 / (1.0 - std::exp(-0.5)));
}

TEST(OceanCurrent, BoundsAreNeverLeftAndAreReached) {
  OceanCurrentConfig c = gauss_markov(0.5, 1.0, 0.2, 0.1, OceanCurrentConfig::Discretisation::Exact, 3);
  c.speed.lower = 0.4;
  c.speed.upper = 0.6;
  c.direction.lower = 0.3;
  c.direction.upper = 0.7;
  OceanCurrent current(c);
  int at_lower = 0, at_upper = 0;
  for (int k = 0; k < 100000; ++k) {
    current.step();
    ASSERT_GE(current.speed(), 0.4);
    ASSERT_LE(current.speed(), 0.6);
    ASSERT_GE(current.direction(), 0.3);
    ASSERT_LE(current.direction(), 0.7);
    at_lower += current.speed() == 0.4;
    at_upper += current.speed() == 0.6;
  }
  EXPECT_GT(at_lower, 0);
  EXPECT_GT(at_upper, 0);
}

TEST(OceanCurrent, SpeedIsNeverNegativeEvenWithoutALowerBound) {
  OceanCurrentConfig c = gauss_markov(0.01, 1.0, 0.05, 0.1, OceanCurrentConfig::Discretisation::Exact, 5);
  c.speed.lower = -10.0;
  OceanCurrent current(c);
  for (int k = 0; k < 10000; ++k) {
    current.step();
    ASSERT_GE(current.speed(), 0.0);
  }
}

TEST(OceanCurrent, SameSeedSameSequenceAnotherSeedAnother) {
  const auto d = OceanCurrentConfig::Discretisation::Exact;
  OceanCurrent a(gauss_markov(0.5, 10.0, 0.002, 0.02, d, 42)), b(gauss_markov(0.5, 10.0, 0.002, 0.02, d, 42)),
      c(gauss_markov(0.5, 10.0, 0.002, 0.02, d, 43));
  int differ = 0;
  for (int k = 0; k < 1000; ++k) {
    a.step();
    b.step();
    c.step();
    ASSERT_EQ(a.speed(), b.speed());
    ASSERT_EQ(a.direction(), b.direction());
    differ += a.speed() != c.speed();
  }
  EXPECT_EQ(differ, 1000);
}

TEST(OceanCurrent, ConstantModeAndRandomWalkIncrements) {
  OceanCurrentConfig c;
  c.speed = {0.3, 0.3, 1.0, 0.1, 0.0, 1.0};
  c.direction.initial = 1.0;
  c.direction.mean = 1.0;
  c.vertical = 0.05;
  OceanCurrent constant(c);
  constant.advance_to(10.0);
  EXPECT_EQ(constant.speed(), 0.3);
  EXPECT_NEAR(constant.time(), 10.0, 1e-12);
  double v[3];
  constant.ned_velocity(v);
  EXPECT_EQ(v[0], 0.3 * std::cos(1.0));
  EXPECT_EQ(v[1], 0.3 * std::sin(1.0));
  EXPECT_EQ(v[2], 0.05);
  // T = infinity: SIMremus100.m's Vc = Vc + 0.002 randn, increments of std 0.002 exactly.
  OceanCurrentConfig w;
  w.mode = OceanCurrentConfig::Mode::GaussMarkov;
  w.speed = {100.0, 0.0, std::numeric_limits<double>::infinity(), 0.002, 0.0, 1e9};
  w.seed = 11;
  OceanCurrent walk(w);
  const int N = 200000;
  double s2 = 0.0, previous = walk.speed();
  for (int k = 0; k < N; ++k) {
    walk.step();
    s2 += (walk.speed() - previous) * (walk.speed() - previous);
    previous = walk.speed();
  }
  const double var = s2 / N;
  EXPECT_NEAR(var, 0.002 * 0.002, 4.0 * 0.002 * 0.002 * std::sqrt(2.0 / N));
}

TEST(OceanCurrent, BadConfigurationNamesTheKey) {
  OceanCurrentConfig c = gauss_markov(0.5, 1.0, 0.1, 0.1, OceanCurrentConfig::Discretisation::Exact, 1);
  c.speed.noise_std = -0.1;
  EXPECT_NE(error_of([&] { OceanCurrent x(c); }).find("current.speed.noise_std"), std::string::npos);
  c.speed.noise_std = 0.1;
  c.direction.time_constant = 0.0;
  EXPECT_NE(error_of([&] { OceanCurrent x(c); }).find("current.direction.time_constant"), std::string::npos);
  c.direction.time_constant = 1.0;
  c.step = 0.0;
  EXPECT_NE(error_of([&] { OceanCurrent x(c); }).find("current.step"), std::string::npos);
  c.step = 0.1;
  c.speed.initial = 200.0;
  EXPECT_NE(error_of([&] { OceanCurrent x(c); }).find("current.speed.initial"), std::string::npos);
}

// ---------------------------------------------------------------------------------------------
// NPS AUV II in a current

namespace {

struct Row {
  NpsAuv::StateVector x;
  NpsAuv::InputVector u;
};

std::vector<Row> reference_points() {
  std::ifstream in(QSSCONTROL_REFERENCE_DIR "/npsauv_xdot.csv");
  std::vector<Row> rows;
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::vector<double> cols;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) cols.push_back(std::stod(cell));
    Row r;
    NpsAuv::InputVector toolbox;
    for (int i = 0; i < 12; ++i) r.x[i] = cols[i];
    for (int i = 0; i < 6; ++i) toolbox[i] = cols[12 + i];
    r.u = NpsAuv::inputs_from_toolbox_order(toolbox);
    rows.push_back(r);
  }
  return rows;
}

NpsAuv::StateVector rk4(const Plant& p, const NpsAuv::StateVector& x, const NpsAuv::InputVector& u, double h) {
  NpsAuv::StateVector k1, k2, k3, k4, xs;
  p.derivatives(x.data(), u.data(), k1.data());
  xs = x + 0.5 * h * k1;
  p.derivatives(xs.data(), u.data(), k2.data());
  xs = x + 0.5 * h * k2;
  p.derivatives(xs.data(), u.data(), k3.data());
  xs = x + h * k3;
  p.derivatives(xs.data(), u.data(), k4.data());
  return x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
}

}  // namespace

TEST(NpsAuvCurrent, ZeroCurrentIsTheToolboxModelBitForBitAtAll216Points) {
  const std::vector<Row> rows = reference_points();
  ASSERT_EQ(rows.size(), 216u);
  for (const char* variant : {"toolbox", "corrected_crossflow"}) {
    const NpsAuv plain(variant), zero(variant, 0.0, 1.234, 0.0);
    for (const Row& r : rows) {
      double a[12], b[12];
      bool plain_ok = true, zero_ok = true;
      try {
        plain.derivatives(r.x.data(), r.u.data(), a);
      } catch (const ModelDomainError&) {
        plain_ok = false;
      }
      try {
        zero.derivatives(r.x.data(), r.u.data(), b);
      } catch (const ModelDomainError&) {
        zero_ok = false;
      }
      ASSERT_EQ(plain_ok, zero_ok);
      if (!plain_ok) continue;
      for (int i = 0; i < 12; ++i) ASSERT_EQ(a[i], b[i]) << variant << " f_" << i;
      for (int k = 0; k < 18; ++k) {
        plain.jacobian_column(r.x.data(), r.u.data(), k, a);
        zero.jacobian_column(r.x.data(), r.u.data(), k, b);
        for (int i = 0; i < 12; ++i) ASSERT_EQ(a[i], b[i]) << variant << " J(" << i << ", " << k << ")";
      }
    }
    EXPECT_EQ(plain.dependency_pattern(), zero.dependency_pattern());
  }
}

TEST(NpsAuvCurrent, UniformCurrentIsAGalileanChangeOfFrame) {
  // Started with the same velocity relative to the water, the vehicle in a current moves like
  // the one without, carried along: eta_c(t) = eta_0(t) + v_c t in position, the same attitude
  // and rates, nu_c(t) - R^T v_c = nu_0(t). Turning and pitching (rudder and stern planes) so
  // that R and hence nu_c change.
  const double Vc = 0.3, beta = 2.0, wc = 0.05;
  const NpsAuv still("toolbox"), drift("toolbox", Vc, beta, wc);
  const double vn = Vc * std::cos(beta), ve = Vc * std::sin(beta);
  NpsAuv::InputVector u = NpsAuv::InputVector::Zero();
  u[NpsAuv::kRudder] = 0.1;
  u[NpsAuv::kSternPlanes] = -0.05;
  u[NpsAuv::kShaftSpeed] = NpsAuv::trim_rpm(1.5);
  NpsAuv::StateVector x0 = NpsAuv::StateVector::Zero();
  x0[NpsAuv::kU] = 1.5;
  x0[NpsAuv::kZ] = 20.0;
  auto body_current = [&](const NpsAuv::StateVector& x) {
    const double cf = std::cos(x[9]), sf = std::sin(x[9]), ct = std::cos(x[10]), st = std::sin(x[10]),
                 cp = std::cos(x[11]), sp = std::sin(x[11]);
    Eigen::Matrix3d R;
    R << cp * ct, cp * st * sf - sp * cf, sp * sf + cp * cf * st, sp * ct, cf * cp + sf * st * sp,
        cf * st * sp - cp * sf, -st, ct * sf, cf * ct;
    return Eigen::Vector3d(R.transpose() * Eigen::Vector3d(vn, ve, wc));
  };
  NpsAuv::StateVector a = x0, b = x0;
  b.head<3>() += body_current(x0);
  const double h = 0.01;
  for (int k = 1; k <= 3000; ++k) {
    a = rk4(still, a, u, h);
    b = rk4(drift, b, u, h);
  }
  const double t = 30.0;
  EXPECT_GT(std::abs(a[NpsAuv::kPsi]), 0.3);  // it did turn
  const Eigen::Vector3d nu_r = b.head<3>() - body_current(b);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(nu_r[i], a[i], 1e-9) << i;
  for (int i = 3; i < 6; ++i) EXPECT_NEAR(b[i], a[i], 1e-10) << i;
  EXPECT_NEAR(b[6] - vn * t, a[6], 1e-8);
  EXPECT_NEAR(b[7] - ve * t, a[7], 1e-8);
  EXPECT_NEAR(b[8] - wc * t, a[8], 1e-8);
  for (int i = 9; i < 12; ++i) EXPECT_NEAR(b[i], a[i], 1e-10) << i;
}

TEST(NpsAuvCurrent, ExactJacobianAgreesWithCentralDifferencesAndTheDeclaredPattern) {
  const NpsAuv auv("toolbox", 0.3, 1.0, 0.05);
  const DependencyPattern pattern = auv.dependency_pattern();
  int checked = 0;
  double worst = 0.0;
  for (const Row& r : reference_points()) {
    double f0[12];
    try {
      auv.derivatives(r.x.data(), r.u.data(), f0);
    } catch (const ModelDomainError&) {
      continue;
    }
    const Matrix J = auv.jacobian(r.x, r.u);
    for (int k = 0; k < 18; ++k) {
      Eigen::Matrix<double, 18, 1> z;
      z << r.x, r.u;
      const double step = 1e-6 * std::max(1.0, std::abs(z[k]));
      Eigen::Matrix<double, 18, 1> zp = z, zm = z;
      zp[k] += step;
      zm[k] -= step;
      double fp[12], fm[12], col[12];
      try {
        auv.derivatives(zp.data(), zp.data() + 12, fp);
        auv.derivatives(zm.data(), zm.data() + 12, fm);
      } catch (const ModelDomainError&) {
        continue;
      }
      // A saturation corner inside the stencil makes the difference one-sided: skip those.
      if (k >= 12) {
        const double lim = k == 17 ? NpsAuv::kShaftSpeedLimit : NpsAuv::kPlaneLimit;
        if (std::abs(std::abs(z[k]) - lim) <= step) continue;
      }
      auv.jacobian_column(r.x.data(), r.u.data(), k, col);
      for (int i = 0; i < 12; ++i) {
        const double fd = (fp[i] - fm[i]) / (2.0 * step);
        ASSERT_EQ(col[i], J(i, k));
        const double err = std::abs(fd - col[i]) / (1e-6 * (1.0 + std::abs(col[i])) + 1e-9 * std::abs(f0[i]) / step);
        worst = std::max(worst, err);
        EXPECT_LE(err, 1.0) << "d f_" << i << " / d z_" << k << ": exact " << col[i] << ", difference " << fd;
        if (col[i] != 0.0) {
          EXPECT_TRUE(pattern(i, k)) << "pattern misses (" << i << ", " << k << ")";
        }
      }
      ++checked;
    }
  }
  EXPECT_GT(checked, 2000);
  std::cout << "[ NpsAuv current ] worst scaled |difference - exact| = " << worst << "\n";
}

TEST(NpsAuvCurrent, RegistryParametersAndErrors) {
  const auto plant = make_plant({"npsauv", "", {{"current_speed", 0.3}, {"current_direction", 1.5}}});
  const auto& auv = dynamic_cast<const NpsAuv&>(*plant);
  EXPECT_EQ(auv.current_speed(), 0.3);
  EXPECT_EQ(auv.current_direction(), 1.5);
  EXPECT_EQ(auv.current_vertical(), 0.0);
  EXPECT_NE(error_of([] { NpsAuv a("toolbox", -0.1, 0.0, 0.0); }).find("current_speed"), std::string::npos);
}

// ---------------------------------------------------------------------------------------------
// Sensors

namespace {

std::vector<bool> angles_of(const Plant& p) {
  std::vector<bool> a;
  for (int i = 0; i < p.n_states(); ++i) a.push_back(p.is_angle(i));
  return a;
}

}  // namespace

TEST(Sensors, BadConfigurationNamesTheKey) {
  const NpsAuv auv;
  const auto names = auv.state_names();
  const auto angles = angles_of(auv);
  auto suite_error = [&](SensorConfig c) {
    return error_of([&] { SensorSuite s({{c}, 0}, names, angles); });
  };
  SensorConfig dvl = default_sensor("dvl");
  dvl.rate = 0.0;
  EXPECT_NE(suite_error(dvl).find("sensors.dvl.rate"), std::string::npos) << suite_error(dvl);
  dvl.rate = 5.0;
  dvl.noise_std = {0.01, -0.01, 0.01};
  EXPECT_NE(suite_error(dvl).find("sensors.dvl.noise_std[1]"), std::string::npos) << suite_error(dvl);
  dvl.noise_std = {0.01, 0.01};
  EXPECT_NE(suite_error(dvl).find("sensors.dvl.noise_std must have 1 or 3 values"), std::string::npos);
  SensorConfig sonar;
  sonar.kind = "sonar";
  EXPECT_NE(suite_error(sonar).find("sensors.sonar: unknown sensor 'sonar'"), std::string::npos) << suite_error(sonar);
  SensorConfig dvl2 = default_sensor("dvl");
  dvl2.dropouts = {{30.0, 20.0}};
  EXPECT_NE(suite_error(dvl2).find("sensors.dvl.dropouts[0]"), std::string::npos);
  // A sensor of a state the plant does not have: a DVL on the Van der Pol oscillator.
  const VanDerPol vdp;
  const std::string e = error_of([&] { SensorSuite s({{default_sensor("dvl")}, 0}, vdp.state_names(), angles_of(vdp)); });
  EXPECT_NE(e.find("sensors.dvl.states: the plant has no state 'u'"), std::string::npos) << e;
}

TEST(Sensors, WhiteNoiseHasItsDataSheetStdAndTheScheduleItsRate) {
  const NpsAuv auv;
  SensorConfig dvl = default_sensor("dvl");
  dvl.bias_walk = {0.0};
  SensorSuite suite({{dvl}, 9}, auv.state_names(), angles_of(auv));
  NpsAuv::StateVector x = NpsAuv::StateVector::Zero();
  x[0] = 1.5;
  x[1] = -0.1;
  x[2] = 0.02;
  const int N = 40000;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero(), sum2 = Eigen::Vector3d::Zero();
  for (int k = 0; k < N; ++k) {
    ASSERT_EQ(suite.next_time(), k / 5.0);
    const Measurement m = suite.sample(x.data());
    ASSERT_EQ(m.size(), 3);
    ASSERT_EQ(m.states, (std::vector<int>{0, 1, 2}));
    const Eigen::Vector3d e = m.y - x.head<3>();
    sum += e;
    sum2 += e.cwiseProduct(e);
  }
  const double sd = 0.003 * 1.5 + 0.001;
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(sum[i] / N, 0.0, 4.0 * sd / std::sqrt(N));
    EXPECT_NEAR(sum2[i] / N, sd * sd, 4.0 * sd * sd * std::sqrt(2.0 / N));
  }
  const Measurement m = suite.sample(x.data());
  EXPECT_EQ(m.R(), Eigen::Matrix3d(Eigen::Vector3d::Constant(sd * sd).asDiagonal()));
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(3, 12);
  H(0, 0) = H(1, 1) = H(2, 2) = 1.0;
  EXPECT_EQ(m.H(12), H);
}

TEST(Sensors, BiasRandomWalkHasItsDensity) {
  const NpsAuv auv;
  SensorConfig depth = default_sensor("depth");
  depth.noise_std = {0.0};
  depth.bias_walk = {0.01};
  depth.rate = 4.0;
  SensorSuite suite({{depth}, 2}, auv.state_names(), angles_of(auv));
  const NpsAuv::StateVector x = NpsAuv::StateVector::Zero();
  const int N = 100000;
  double previous = 0.0, s2 = 0.0;
  for (int k = 0; k < N; ++k) {
    const double y = suite.sample(x.data()).y[0];
    ASSERT_EQ(y, suite.bias(0)[0]);
    s2 += (y - previous) * (y - previous);
    previous = y;
  }
  const double var = 0.01 * 0.01 / 4.0;  // density^2 dt
  EXPECT_NEAR(s2 / N, var, 4.0 * var * std::sqrt(2.0 / N));
}

TEST(Sensors, DropoutsLeaveGapsAndDoNotShiftTheLaterSamples) {
  const NpsAuv auv;
  SensorConfig dvl = default_sensor("dvl"), usbl = default_sensor("usbl");
  SensorConfig dropped = dvl;
  dropped.dropouts = {{20.0, 40.0}};
  SensorSuite with({{dropped, usbl}, 5}, auv.state_names(), angles_of(auv));
  SensorSuite without({{dvl, usbl}, 5}, auv.state_names(), angles_of(auv));
  const NpsAuv::StateVector x = NpsAuv::StateVector::Ones();
  std::vector<Measurement> a, b;
  while (with.next_time() <= 60.0) a.push_back(with.sample(x.data()));
  while (without.next_time() <= 60.0) b.push_back(without.sample(x.data()));
  std::size_t j = 0;
  for (const Measurement& m : a) {
    const bool has_dvl = std::find(m.sensors.begin(), m.sensors.end(), 0) != m.sensors.end();
    if (m.time >= 20.0 && m.time < 40.0) {
      EXPECT_FALSE(has_dvl) << m.time;
    }
    while (b[j].time < m.time) ++j;
    ASSERT_EQ(b[j].time, m.time);
    // Outside the dropout, the same values as without it (the same noise sequence).
    if (has_dvl) {
      EXPECT_EQ(m.y.head<3>(), b[j].y.head<3>()) << m.time;
    }
  }
  // 5 Hz DVL over [0, 60] minus 100 samples in [20, 40); 1 Hz USBL: 61 samples.
  int dvl_count = 0, usbl_count = 0;
  for (const Measurement& m : a)
    for (int s : m.sensors) (s == 0 ? dvl_count : usbl_count)++;
  EXPECT_EQ(dvl_count, 301 - 100);
  EXPECT_EQ(usbl_count, 61);
}

TEST(Sensors, SameSeedSameNoiseAnotherSeedAnother) {
  const NpsAuv auv;
  std::vector<SensorConfig> all;
  for (const std::string& k : sensor_kinds()) all.push_back(default_sensor(k));
  SensorSuite a({all, 1}, auv.state_names(), angles_of(auv)), b({all, 1}, auv.state_names(), angles_of(auv)),
      c({all, 2}, auv.state_names(), angles_of(auv));
  const NpsAuv::StateVector x = NpsAuv::StateVector::Zero();
  for (int k = 0; k < 200; ++k) {
    const Measurement ma = a.sample(x.data()), mb = b.sample(x.data()), mc = c.sample(x.data());
    ASSERT_EQ(ma.y, mb.y);
    for (int i = 0; i < ma.size(); ++i) ASSERT_NE(ma.y[i], mc.y[i]);
  }
}

// ---------------------------------------------------------------------------------------------
// EKF

TEST(Ekf, PredictedCovarianceOfAScalarLinearSystemIsTheClosedForm) {
  // x' = a x: P(t) = e^{2 a t} P0 + q (e^{2 a t} - 1) / (2 a), x(t) = e^{a t} x0.
  const double a = -0.7, q = 0.3, P0 = 2.0;
  auto plant = std::make_shared<LinearPlant>(Matrix::Constant(1, 1, a), Matrix::Zero(1, 1));
  EkfConfig c{Vector::Constant(1, 1.5), Vector::Constant(1, P0), Vector::Constant(1, q), 0.01};
  Ekf ekf(plant, c);
  ekf.predict(3.0, Vector::Zero(1));
  const double e = std::exp(2.0 * a * 3.0);
  EXPECT_NEAR(ekf.covariance()(0, 0), e * P0 + q * (e - 1.0) / (2.0 * a), 1e-10);
  EXPECT_NEAR(ekf.state()[0], std::exp(a * 3.0) * 1.5, 1e-10);
}

TEST(Ekf, UpdateIsTheScalarKalmanUpdateAndAnglesAreWrapped) {
  // Two states, psi an angle: the NPS AUV II's psi measured by the AHRS alone.
  auto plant = std::make_shared<NpsAuv>();
  Vector x0 = Vector::Zero(12);
  x0[0] = 1.1;
  x0[11] = -kPi + 0.01;
  EkfConfig c{x0, Vector::Constant(12, 0.04), Vector::Zero(12), 0.02};
  Ekf ekf(plant, c);
  Measurement m;
  m.time = 0.0;
  m.y = Vector::Constant(1, kPi - 0.01);
  m.states = {11};
  m.angle = {1};
  m.r = Vector::Constant(1, 0.01);
  const Innovation& inn = ekf.update(m);
  EXPECT_NEAR(inn.nu[0], -0.02, 1e-12);  // through +-pi, not 2 pi - 0.02
  const double K = 0.04 / (0.04 + 0.01);
  EXPECT_NEAR(ekf.state()[11], -kPi + 0.01 + K * -0.02, 1e-15);
  EXPECT_NEAR(ekf.covariance()(11, 11), (1 - K) * (1 - K) * 0.04 + K * K * 0.01, 1e-15);
  EXPECT_NEAR(ekf.covariance()(11, 11), 0.04 * 0.01 / 0.05, 1e-15);  // = (1 - K) P
  EXPECT_NEAR(inn.nis, 0.02 * 0.02 / 0.05, 1e-15);
  EXPECT_EQ(ekf.covariance()(0, 0), 0.04);  // uncorrelated states untouched
}

TEST(Ekf, BadConfigurationNamesTheKey) {
  auto plant = std::make_shared<NpsAuv>();
  EkfConfig c{Vector::Zero(12), Vector::Constant(12, 1.0), Vector::Constant(12, 1.0), 0.02};
  c.Q_diagonal[3] = -1.0;
  EXPECT_NE(error_of([&] { Ekf e(plant, c); }).find("estimator.Q[3] is a variance and must be >= 0"), std::string::npos);
  c.Q_diagonal[3] = 1.0;
  c.P0_diagonal.resize(11);
  EXPECT_NE(error_of([&] { Ekf e(plant, c); }).find("estimator.P0 must have 12 values"), std::string::npos);
}

TEST(EstimatedState, ServesTheEstimateAlongItsRate) {
  auto plant = std::make_shared<NpsAuv>();
  Vector x0 = Vector::Zero(12);
  x0[0] = 1.0;
  x0[8] = 10.0;
  EkfConfig c{x0, Vector::Constant(12, 0.01), Vector::Constant(12, 1e-6), 0.02};
  Ekf ekf(plant, c);
  Vector u = Vector::Zero(6);
  u[5] = NpsAuv::trim_rpm(1.2);
  u[1] = 0.05;
  ekf.predict(0.5, u);
  EstimatedState source(ekf, [&](double, double* out) {
    for (int i = 0; i < 6; ++i) out[i] = u[i];
  });
  Vector f(12), x(12), r(12), q(12);
  plant->derivatives(ekf.state().data(), u.data(), f.data());
  source.state(0.7, x.data());
  source.rate(0.7, r.data());
  source.quantised(0.7, q.data());
  for (int i = 0; i < 12; ++i) {
    EXPECT_EQ(x[i], ekf.state()[i] + f[i] * (0.7 - 0.5));
    EXPECT_EQ(r[i], f[i]);
    EXPECT_EQ(q[i], ekf.state()[i]);
  }
  EXPECT_EQ(source.n_states(), 12);
}

// ---------------------------------------------------------------------------------------------
// Injection of an estimate into a QSS2 model

#include "qss2.hpp"

namespace {

// The start of a dive and turn of the NPS AUV II, for a QSS2 model that an estimate corrects.
struct DiveStart {
  Vector x0 = Vector::Zero(12), u0 = Vector::Zero(6);
  Qss2Options options;
  DiveStart() {
    x0[0] = 1.1;
    x0[8] = 10.0;
    u0[NpsAuv::kRudder] = 0.05;
    u0[NpsAuv::kSternPlanes] = 0.03;
    u0[NpsAuv::kShaftSpeed] = NpsAuv::trim_rpm(1.2);
    options.dq_rel = Vector::Constant(12, 1e-3);
    options.dq_min = NpsAuv::default_dq_min(1e-3);
  }
};

}  // namespace

TEST(Qss2Reset, ResetThenTheTrajectoryIsAFreshQss2StartedThere) {
  auto plant = std::make_shared<NpsAuv>();
  const DiveStart start;
  const Vector &x0 = start.x0, &u0 = start.u0;
  const Qss2Options& options = start.options;
  const double t1 = 5.0, t2 = 15.0;

  Executor ea;
  Qss2 a(plant, ea, x0, u0, options);
  while (ea.step(t1)) {
  }
  // The estimate: the state there with a correction in every component.
  Vector xr(12);
  a.states(t1, xr.data());
  for (int i = 0; i < 12; ++i) xr[i] += 1e-3 * (i + 1);
  ea.set_now(t1);
  a.reset_states(t1, xr.data());

  Executor eb;
  eb.set_now(t1);
  Qss2 b(plant, eb, xr, u0, options);
  ASSERT_EQ(ea.next_time(), eb.next_time());
  int events = 0;
  for (;;) {
    const bool sa = ea.step(t2), sb = eb.step(t2);
    ASSERT_EQ(sa, sb);
    if (!sa) break;
    ASSERT_EQ(ea.now(), eb.now()) << "event " << events;
    ++events;
  }
  EXPECT_GT(events, 100);
  Vector xa(12), xb(12), qa(12), qb(12);
  a.states(t2, xa.data());
  b.states(t2, xb.data());
  a.quantised_states(t2, qa.data());
  b.quantised_states(t2, qb.data());
  EXPECT_EQ(xa, xb);
  EXPECT_EQ(qa, qb);
  EXPECT_EQ(a.jacobian(), b.jacobian());
  std::vector<double> bad(12, 0.0);
  bad[3] = std::nan("");
  EXPECT_NE(error_of([&] { a.reset_states(t2, bad.data()); }).find("x[3] (p) is not finite"), std::string::npos);
}

namespace {

// The dive's QSS2 model run to t1 = 5 s (as in the reset test).
struct CorrectedModel {
  std::shared_ptr<NpsAuv> plant = std::make_shared<NpsAuv>();
  Executor executor;
  std::unique_ptr<Qss2> model;
  static constexpr double t1 = 5.0;
  CorrectedModel() {
    const DiveStart start;
    model = std::make_unique<Qss2>(plant, executor, start.x0, start.u0, start.options);
    while (executor.step(t1)) {
    }
    executor.set_now(t1);
  }
  Vector states() const {
    Vector x(12);
    model->states(t1, x.data());
    return x;
  }
  Vector quantised() const {
    Vector q(12);
    model->quantised_states(t1, q.data());
    return q;
  }
};

}  // namespace

TEST(Qss2Correct, ACorrectionInsideEveryBandKeepsTheQuantisedTrajectoriesAndTheJacobian) {
  CorrectedModel m;
  const Vector q = m.quantised(), x = m.states();
  const Matrix jacobian = m.model->jacobian(), points = m.model->jacobian_points();
  const auto evaluations = m.model->f_evaluations();
  Vector rate_before(12);
  m.model->state_derivatives(m.t1, rate_before.data());
  // Halfway between each state and its quantised value: inside its band by construction.
  const Vector corrected = 0.5 * (x + q);
  EXPECT_EQ(m.model->correct_states(m.t1, corrected.data()), 0);
  EXPECT_EQ(m.states(), corrected);
  EXPECT_EQ(m.quantised(), q);
  EXPECT_EQ(m.model->jacobian(), jacobian);
  EXPECT_EQ(m.model->jacobian_points(), points);
  EXPECT_EQ(m.model->f_evaluations(), evaluations);
  // The next event is where the corrected trajectory reaches its band: later than t1, and the
  // states' slopes are those before the correction (f did not move).
  EXPECT_GT(m.executor.next_time(), m.t1);
  Vector rate(12);
  m.model->state_derivatives(m.t1, rate.data());
  EXPECT_EQ(rate, rate_before);
}

TEST(Qss2Correct, AStateTakenOutOfItsBandIsRequantisedAndOnlyItsColumnRefreshed) {
  CorrectedModel m;
  const Vector q = m.quantised();
  const Matrix points = m.model->jacobian_points();
  const auto evaluations = m.model->f_evaluations();
  Vector corrected = q;
  const int depth = 8;
  corrected[depth] = q[depth] + 3.0 * m.model->quantum(depth);
  EXPECT_EQ(m.model->correct_states(m.t1, corrected.data()), 1);
  EXPECT_EQ(m.model->quantised(depth, m.t1), corrected[depth]);
  EXPECT_EQ(m.model->f_evaluations(), evaluations + 1);
  const Matrix& now = m.model->jacobian_points();
  for (int k = 0; k < now.cols(); ++k) {
    if (k == depth) continue;
    EXPECT_EQ(now.col(k), points.col(k)) << "column " << k;
  }
  // Column z's operating point is the quantised state with z moved, at the present inputs.
  EXPECT_EQ(now(depth, depth), corrected[depth]);
  // The exact df/dz there (the plant's own Jacobian at that point).
  Vector u(6);
  for (int k = 0; k < 6; ++k) u[k] = m.model->input(k, m.t1);
  Vector z_point = now.col(depth).head(12);
  const Matrix exact = m.plant->jacobian(z_point, u);
  EXPECT_TRUE(m.model->jacobian().col(depth).isApprox(exact.col(depth), 1e-12));
  std::vector<double> bad(12, 0.0);
  bad[2] = std::nan("");
  EXPECT_NE(error_of([&] { m.model->correct_states(m.t1, bad.data()); }).find("correct_states: x[2] (w) is not finite"),
            std::string::npos);
}

TEST(Qss2Correct, ALinearSystemGoesOnFromTheCorrectedStateWithinTheKofmanBound) {
  // x' = A x with eigenvalues -1 and -2: after a correction the error against the exact
  // solution from the corrected state stays within |V| |V^-1| dQ, as from a start (the
  // quantisation error is at most dQ whether or not a state was requantised).
  Matrix A(2, 2);
  A << 0, 1, -2, -3;
  Matrix V(2, 2);
  V << 1, 1, -1, -2;
  const double dq = 1e-3;
  const Vector bound = V.cwiseAbs() * V.inverse().cwiseAbs() * Vector::Constant(2, dq);
  Qss2Options options;
  options.dq_rel = Vector::Zero(2);
  options.dq_min = Vector::Constant(2, dq);
  for (const double shift : {0.3 * dq, 5.0 * dq, 0.4}) {
    Executor executor;
    Vector x0(2);
    x0 << 1.0, 0.0;
    Qss2 model(std::make_shared<LinearPlant>(A, Matrix(2, 0)), executor, x0, Vector(), options);
    const double t1 = 1.0;
    while (executor.step(t1)) {
    }
    executor.set_now(t1);
    Vector corrected(2);
    model.states(t1, corrected.data());
    corrected[0] += shift;
    corrected[1] -= 0.5 * shift;
    model.correct_states(t1, corrected.data());
    for (int k = 1; k <= 40; ++k) {
      const double t = t1 + 0.1 * k;
      while (executor.step(t)) {
      }
      const Vector exact = (A * (t - t1)).exp() * corrected;
      for (int i = 0; i < 2; ++i)
        ASSERT_LE(std::abs(model.state(i, t) - exact[i]), bound[i]) << "shift " << shift << " t " << t;
    }
  }
}

TEST(BiasAugmentation, MeasurementModelAndPaddedExactJacobian) {
  auto base = std::make_shared<NpsAuv>();
  const BiasAugmentedPlant plant(base, {"bias.depth.z", "bias.gyro.p"});
  EXPECT_EQ(plant.n_states(), 14);
  EXPECT_EQ(plant.state_names()[13], "bias.gyro.p");
  EXPECT_TRUE(plant.is_angle(11));
  EXPECT_FALSE(plant.is_angle(12));
  Vector x = Vector::Zero(14), u = Vector::Zero(6);
  x[0] = 1.2;
  x[8] = 10.0;
  x[12] = 0.5;
  u[5] = NpsAuv::trim_rpm(1.0);
  u[1] = 0.1;
  const Matrix Jb = base->jacobian(x.head(12), u);
  const Matrix J = plant.jacobian(x, u);
  EXPECT_EQ(J.block(0, 0, 12, 12), Jb.leftCols(12));
  EXPECT_EQ(J.block(0, 14, 12, 6), Jb.rightCols(6));
  EXPECT_TRUE(J.middleCols(12, 2).isZero(0.0));
  EXPECT_TRUE(J.bottomRows(2).isZero(0.0));
  // The tangent pass (what the EKF uses) gives the same columns.
  Eigen::MatrixXd seeds = Eigen::MatrixXd::Zero(20, 14);
  seeds.topRows(14).setIdentity();
  Vector f(14);
  Eigen::MatrixXd A(14, 14);
  plant.derivatives_and_tangents(x.data(), u.data(), 14, seeds.data(), f.data(), A.data());
  EXPECT_EQ(A, J.leftCols(14));
  EXPECT_EQ(f.tail(2), Vector::Zero(2));

  // A depth sensor with a bias walk: h = z + b, H has both ones.
  SensorConfig depth = default_sensor("depth");
  SensorSuite suite({{depth, default_sensor("dvl")}, 4}, base->state_names(), angles_of(*base));
  std::vector<std::string> names;
  const Vector q = suite.estimate_biases(12, base->state_names(), &names);
  ASSERT_EQ(q.size(), 1);  // the DVL has no bias walk
  EXPECT_EQ(q[0], 1e-4 * 1e-4);
  EXPECT_EQ(names, std::vector<std::string>{"bias.depth.z"});
  const Measurement m = suite.sample(x.data());
  ASSERT_EQ(m.bias_states, (std::vector<int>{12, -1, -1, -1}));
  Vector xa = Vector::Zero(13);
  xa[8] = 10.0;
  xa[12] = 0.25;
  EXPECT_EQ(m.h(xa)[0], 10.25);
  const Matrix H = m.H(13);
  EXPECT_EQ(H(0, 8), 1.0);
  EXPECT_EQ(H(0, 12), 1.0);
  EXPECT_EQ(H.row(0).sum(), 2.0);
}
