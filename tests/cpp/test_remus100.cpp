// REMUS 100 against values computed by the MSS toolbox's remus100.m itself
// (tests/data/remus100_xdot.csv, remus100_openloop.csv), plus the exact Jacobian and pattern.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "plants/remus100.hpp"
#include "simulation.hpp"

namespace {

using qsscontrol::Remus100;

constexpr int kN = Remus100::kStates;
constexpr int kM = Remus100::kInputs;
constexpr int kZ = kN + kM;
using Jacobian = Eigen::Matrix<double, kN, kZ>;

std::vector<std::vector<double>> read_csv(const std::string& name, std::size_t columns,
                                          std::string& error) {
  const std::string path = std::string(QSSCONTROL_REFERENCE_DIR "/") + name;
  std::vector<std::vector<double>> rows;
  std::ifstream in(path);
  if (!in) {
    error = "cannot open " + path;
    return rows;
  }
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::vector<double> cols;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) cols.push_back(std::stod(cell));
    if (cols.size() != columns) {
      error = path + ": row " + std::to_string(rows.size() + 1) + " has " +
              std::to_string(cols.size()) + " columns";
      return rows;
    }
    rows.push_back(cols);
  }
  return rows;
}

struct Row {
  Remus100::StateVector x, xdot;
  Remus100::InputVector u;
  double current[3];
};

std::vector<Row> xdot_rows(std::string& error) {
  std::vector<Row> rows;
  for (const std::vector<double>& c : read_csv("remus100_xdot.csv", 31, error)) {
    Row r;
    for (int i = 0; i < kN; ++i) r.x[i] = c[i];
    for (int i = 0; i < kM; ++i) r.u[i] = c[kN + i];
    for (int i = 0; i < 3; ++i) r.current[i] = c[kN + kM + i];
    for (int i = 0; i < kN; ++i) r.xdot[i] = c[kN + kM + 3 + i];
    rows.push_back(r);
  }
  return rows;
}

Remus100 plant_of(const Row& r) { return Remus100(r.current[0], r.current[1], r.current[2]); }

Jacobian exact_jacobian(const Remus100& auv, const Remus100::StateVector& x,
                        const Remus100::InputVector& u) {
  Jacobian J;
  for (int k = 0; k < kZ; ++k) {
    Remus100::StateVector col;
    auv.jacobian_column(x.data(), u.data(), k, col.data());
    J.col(k) = col;
  }
  return J;
}

Remus100::StateVector f(const Remus100& auv, const Eigen::Matrix<double, kZ, 1>& z) {
  Remus100::StateVector xdot;
  auv.derivatives(z.data(), z.data() + kN, xdot.data());
  return xdot;
}

bool inside_the_limits(const Row& r) {
  return std::abs(r.u[0]) < 0.33 && std::abs(r.u[1]) < 0.33 && r.u[2] > 20.0 && r.u[2] < 1500.0;
}

TEST(Remus100Reference, MatchesToolboxAtAll216Points) {
  std::string error;
  const std::vector<Row> rows = xdot_rows(error);
  ASSERT_TRUE(error.empty()) << error;
  ASSERT_EQ(rows.size(), 216u);
  double worst = 0.0;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const Row& r = rows[i];
    Remus100::StateVector xdot;
    plant_of(r).derivatives(r.x.data(), r.u.data(), xdot.data());
    for (int j = 0; j < kN; ++j) {
      // Relative to max(|ref|, 1e-9): the floor only keeps a zero reference from asking for an
      // exact zero (the smallest |ref| in the file is 1.7e-5).
      const double err = std::abs(xdot[j] - r.xdot[j]) / std::max(std::abs(r.xdot[j]), 1e-9);
      worst = std::max(worst, err);
      EXPECT_LE(err, 1e-12) << "row " << i + 1 << " component " << j;
    }
  }
  std::cout << "[ Remus100 ] worst relative difference to remus100.m: " << worst << "\n";
}

TEST(Remus100Jacobian, ExactColumnsAgreeWithCentralDifferencesAndOnePassDuals) {
  std::string error;
  const std::vector<Row> rows = xdot_rows(error);
  ASSERT_TRUE(error.empty()) << error;
  int checked = 0;
  for (const Row& r : rows) {
    if (!inside_the_limits(r)) continue;
    const Remus100 auv = plant_of(r);
    const Jacobian J = exact_jacobian(auv, r.x, r.u);
    Eigen::Matrix<double, kZ, 1> z;
    z << r.x, r.u;
    for (int k = 0; k < kZ; ++k) {
      const double h = (k == kN + Remus100::kShaftSpeed ? 1e-3 : 1e-6) * std::max(1.0, std::abs(z[k]));
      Eigen::Matrix<double, kZ, 1> up = z, down = z;
      up[k] += h;
      down[k] -= h;
      const Remus100::StateVector fd = (f(auv, up) - f(auv, down)) / (2.0 * h);
      for (int j = 0; j < kN; ++j)
        EXPECT_NEAR(J(j, k), fd[j], 1e-6 * std::abs(fd[j]) + (k == kN + 2 ? 1e-10 : 1e-7))
            << "d" << j << "/dz" << k;
    }
    // All 15 columns in one pass (widths 8 + 4 + 2 + 1) and a general direction.
    Eigen::Matrix<double, kZ, kZ> seeds = Eigen::Matrix<double, kZ, kZ>::Identity();
    Eigen::Matrix<double, kN, kZ> tangents;
    Remus100::StateVector value, reference_value;
    auv.derivatives_and_tangents(r.x.data(), r.u.data(), kZ, seeds.data(), value.data(), tangents.data());
    auv.derivatives(r.x.data(), r.u.data(), reference_value.data());
    EXPECT_EQ(value, reference_value);
    for (int k = 0; k < kZ; ++k)
      for (int j = 0; j < kN; ++j)
        EXPECT_NEAR(tangents(j, k), J(j, k), 1e-13 * J.row(j).cwiseAbs().maxCoeff()) << j << ", " << k;
    Eigen::Matrix<double, kZ, 1> d;
    for (int k = 0; k < kZ; ++k) d[k] = std::sin(1.0 + 0.7 * k + checked);
    Remus100::StateVector dxdot;
    auv.directional_derivative(r.x.data(), r.u.data(), d.data(), d.data() + kN, dxdot.data());
    const Remus100::StateVector expected = J * d;
    for (int j = 0; j < kN; ++j)
      EXPECT_NEAR(dxdot[j], expected[j], 1e-12 * (J.row(j).cwiseAbs() * d.cwiseAbs())(0));
    ++checked;
  }
  EXPECT_GE(checked, 40);
}

TEST(Remus100Pattern, DeclaredPatternCoversAndIsTightOnTheExactJacobian) {
  std::string error;
  const std::vector<Row> rows = xdot_rows(error);
  ASSERT_TRUE(error.empty()) << error;
  for (double speed : {0.0, 0.6}) {
    const Remus100 auv(speed, 1.2, 0.04);
    const qsscontrol::DependencyPattern pattern = auv.dependency_pattern();
    ASSERT_EQ(pattern.rows(), kN);
    ASSERT_EQ(pattern.cols(), kZ);
    Eigen::Matrix<bool, kN, kZ> seen = Eigen::Matrix<bool, kN, kZ>::Constant(false);
    for (const Row& r : rows) {
      if (!inside_the_limits(r)) continue;
      const Jacobian J = exact_jacobian(auv, r.x, r.u);
      for (int j = 0; j < kN; ++j)
        for (int k = 0; k < kZ; ++k)
          if (J(j, k) != 0.0) {
            seen(j, k) = true;
            EXPECT_TRUE(pattern(j, k)) << "Vc = " << speed << ": d" << j << "/dz" << k;
          }
    }
    for (int j = 0; j < kN; ++j)
      for (int k = 0; k < kZ; ++k)
        EXPECT_EQ(pattern(j, k), seen(j, k)) << "Vc = " << speed << ": (" << j << ", " << k << ")";
  }
}

TEST(Remus100Reference, OpenLoopQss2ErrorIsProportionalToTheQuantum) {
  // Toolbox ode45 (RelTol 1e-11, AbsTol 1e-12), 60 s, current 0.5 m/s towards 30 deg.
  std::string error;
  const std::vector<std::vector<double>> samples = read_csv("remus100_openloop.csv", 13, error);
  ASSERT_TRUE(error.empty()) << error;
  ASSERT_EQ(samples.size(), 121u);
  const double kPi = 3.14159265358979323846;
  auto plant = std::make_shared<Remus100>(0.5, 30.0 * kPi / 180.0, 0.0);
  qsscontrol::Vector x0(kN), u0(kM), scales(kN);
  for (int i = 0; i < kN; ++i) x0[i] = samples[0][1 + i];
  u0 << 5.0 * kPi / 180.0, 3.0 * kPi / 180.0, 1300.0;
  scales << 1, 1, 1, 0.1, 0.1, 0.1, 10, 10, 10, 1, 1, 1;
  std::vector<double> times;
  for (const std::vector<double>& s : samples) times.push_back(s[0]);
  double worst[2] = {0.0, 0.0};
  const double quanta[2] = {1e-3, 1e-5};
  for (int q = 0; q < 2; ++q) {
    qsscontrol::SimulationOptions options;
    options.t_end = 60.0;
    options.qss.dq_rel = qsscontrol::Vector::Constant(kN, quanta[q]);
    options.qss.dq_min = 1e-3 * quanta[q] * scales;
    options.sample_times = times;
    qsscontrol::Simulation sim(plant, x0, u0, options);
    sim.run();
    const std::vector<double>& x = sim.sampler().values();
    ASSERT_EQ(x.size(), samples.size() * kN);
    for (std::size_t s = 0; s < samples.size(); ++s)
      for (int j = 0; j < kN; ++j)
        worst[q] = std::max(worst[q], std::abs(x[s * kN + j] - samples[s][1 + j]));
  }
  const double slope = std::log(worst[0] / worst[1]) / std::log(quanta[0] / quanta[1]);
  std::cout << "[ Remus100 ] open loop QSS2: worst " << worst[0] << " at dq_rel 1e-3, " << worst[1]
            << " at 1e-5, slope " << slope << "\n";
  EXPECT_NEAR(slope, 1.0, 0.15);
  EXPECT_LT(worst[1], 1e-3);
}

TEST(Remus100Domain, PitchSingularityAndComplexSurgeDampingAreNamed) {
  const Remus100 auv;
  Remus100::StateVector x = Remus100::StateVector::Zero();
  x[Remus100::kU] = 1.5;
  Remus100::InputVector u(0.0, 0.0, 1000.0);
  Remus100::StateVector xdot;
  x[Remus100::kTheta] = 3.14159265358979323846 / 2.0;
  try {
    auv.derivatives(x.data(), u.data(), xdot.data());
    FAIL() << "no error at theta = pi/2";
  } catch (const qsscontrol::ModelDomainError& e) {
    EXPECT_NE(std::string(e.what()).find("theta = +-pi/2"), std::string::npos) << e.what();
  }
  x[Remus100::kTheta] = 0.0;
  x[Remus100::kU] = -0.5;
  x[Remus100::kV] = 0.5;
  try {
    auv.derivatives(x.data(), u.data(), xdot.data());
    FAIL() << "no error at u + v^2 < 0";
  } catch (const qsscontrol::ModelDomainError& e) {
    EXPECT_NE(std::string(e.what()).find("u + v^2 = -0.25 < 0"), std::string::npos) << e.what();
  }
}

}  // namespace
