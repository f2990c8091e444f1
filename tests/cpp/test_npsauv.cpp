// NPS AUV II against values computed by the MSS toolbox's npsauv.m itself
// (tests/data/npsauv_xdot.csv), plus the exact Jacobian, pattern, domain and variants.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "plants/npsauv.hpp"

namespace {

using qsscontrol::ModelDomainError;
using qsscontrol::NpsAuv;

constexpr double kPi = 3.14159265358979323846;
constexpr int kN = NpsAuv::kStates;
constexpr int kM = NpsAuv::kInputs;
const char* const kReferencePath = QSSCONTROL_REFERENCE_DIR "/npsauv_xdot.csv";

struct ReferenceRow {
  int line = 0;  // 1-based data row, as the reference README numbers them
  NpsAuv::StateVector x;
  NpsAuv::InputVector u;  // the PAPER's order (converted from the CSV's toolbox order)
  NpsAuv::StateVector xdot;
};

struct Reference {
  std::vector<ReferenceRow> rows;
  std::string error;
};

Reference read_reference() {
  Reference ref;
  std::ifstream in(kReferencePath);
  if (!in) {
    ref.error = std::string("cannot open ") + kReferencePath;
    return ref;
  }
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::vector<double> cols;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) cols.push_back(std::stod(cell));
    if (cols.size() != 31) {
      ref.error = "row " + std::to_string(ref.rows.size() + 1) + " has " +
                  std::to_string(cols.size()) + " columns, expected 31";
      return ref;
    }
    ReferenceRow row;
    row.line = static_cast<int>(ref.rows.size()) + 1;
    NpsAuv::InputVector toolbox_order;
    for (int i = 0; i < kN; ++i) row.x[i] = cols[i];
    for (int i = 0; i < kM; ++i) toolbox_order[i] = cols[kN + i];
    for (int i = 0; i < kN; ++i) row.xdot[i] = cols[kN + kM + i];
    row.u = NpsAuv::inputs_from_toolbox_order(toolbox_order);
    ref.rows.push_back(row);
  }
  return ref;
}

const Reference& reference() {
  static const Reference ref = read_reference();
  return ref;
}

// Every test that needs the data fails (never skips) when it is missing.
#define REQUIRE_REFERENCE(rows)                                                  \
  const Reference& ref_ = reference();                                           \
  ASSERT_TRUE(ref_.error.empty()) << ref_.error;                                 \
  ASSERT_EQ(ref_.rows.size(), 216u) << "unexpected row count in " << kReferencePath; \
  const std::vector<ReferenceRow>& rows = ref_.rows

NpsAuv::StateVector trim_state(double u, double z = 10.0) {
  NpsAuv::StateVector x = NpsAuv::StateVector::Zero();
  x[NpsAuv::kU] = u;
  x[NpsAuv::kZ] = z;
  return x;
}

NpsAuv::InputVector trim_input(double n) {
  NpsAuv::InputVector u = NpsAuv::InputVector::Zero();
  u[NpsAuv::kShaftSpeed] = n;
  return u;
}

NpsAuv::StateVector f(const NpsAuv& auv, const NpsAuv::StateVector& x,
                      const NpsAuv::InputVector& u) {
  NpsAuv::StateVector xdot;
  auv.derivatives(x.data(), u.data(), xdot.data());
  return xdot;
}

using Jacobian = Eigen::Matrix<double, kN, kN + kM>;

Jacobian exact_jacobian(const NpsAuv& auv, const NpsAuv::StateVector& x,
                        const NpsAuv::InputVector& u) {
  Jacobian J;
  for (int k = 0; k < kN + kM; ++k) {
    NpsAuv::StateVector col;
    auv.jacobian_column(x.data(), u.data(), k, col.data());
    J.col(k) = col;
  }
  return J;
}

// ------------------------------------------------------------------------------------------------

TEST(NpsAuvReference, MatchesToolboxAtAll216Points) {
  REQUIRE_REFERENCE(rows);
  const NpsAuv auv;
  double worst = 0.0, worst_abs = 0.0;
  int worst_row = 0, worst_comp = 0;
  for (const ReferenceRow& row : rows) {
    const NpsAuv::StateVector xdot = f(auv, row.x, row.u);
    for (int j = 0; j < kN; ++j) {
      const double ref = row.xdot[j];
      const double err = std::abs(xdot[j] - ref);
      const double rel = err / std::max(1.0, std::abs(ref));
      EXPECT_LE(rel, 1e-12) << "row " << row.line << ", " << auv.state_names()[j] << "dot = "
                            << xdot[j] << ", toolbox " << ref;
      worst_abs = std::max(worst_abs, err);
      if (rel > worst) {
        worst = rel;
        worst_row = row.line;
        worst_comp = j;
      }
    }
  }
  std::cout << "[ NpsAuv   ] worst error vs toolbox: " << worst
            << " (scaled by max(1, |ref|)), largest absolute " << worst_abs << ", at row "
            << worst_row << " component " << auv.state_names()[worst_comp] << "dot\n";
  ::testing::Test::RecordProperty("worst_scaled_error", std::to_string(worst));
}

TEST(NpsAuvReference, TrimRowAndSaturationRowsBehaveAsDocumented) {
  REQUIRE_REFERENCE(rows);
  const NpsAuv auv;
  // Row 201: straight level trim, accelerations exactly zero.
  const NpsAuv::StateVector trim = f(auv, rows[200].x, rows[200].u);
  for (int j = 0; j < 6; ++j) EXPECT_EQ(trim[j], 0.0) << j;
  // Row 206 lies beyond every limit and saturates to row 204.
  EXPECT_EQ(f(auv, rows[205].x, rows[205].u), f(auv, rows[203].x, rows[203].u));
}

TEST(NpsAuvTrim, AccelerationsExactlyZeroAtTrimSpeed) {
  const NpsAuv auv;
  for (double z : {0.0, 10.0, 123.4}) {
    for (double n : {2750.0 / kPi, NpsAuv::trim_rpm(1.1)}) {
      const NpsAuv::StateVector xdot = f(auv, trim_state(1.1, z), trim_input(n));
      for (int j = 0; j < 6; ++j) EXPECT_EQ(xdot[j], 0.0) << auv.state_names()[j] << "dot";
      EXPECT_EQ(xdot[NpsAuv::kX], 1.1);
      for (int j = NpsAuv::kY; j < kN; ++j) EXPECT_EQ(xdot[j], 0.0);
    }
  }
  EXPECT_EQ(NpsAuv::trim_rpm(1.1), 2750.0 / kPi);
  // Away from 1.1 m/s eta is 1 up to rounding only; the accelerations are zero to round-off.
  for (double u : {0.3, 0.5, 1.5, 1.8849555921538759}) {
    const NpsAuv::StateVector xdot = f(auv, trim_state(u), trim_input(NpsAuv::trim_rpm(u)));
    for (int j = 0; j < 6; ++j) EXPECT_LE(std::abs(xdot[j]), 1e-15) << "u = " << u << ", " << j;
  }
}

TEST(NpsAuvReference, OpenLoopTrajectoryMatchesToolboxOde45) {
  // 60 s with constant inputs, integrated by the toolbox with ode45 at RelTol = AbsTol = 1e-10;
  // classical RK4 with h = 1e-3 s agreed with it to 7.4e-11 there (reference README).
  const std::string path = QSSCONTROL_REFERENCE_DIR "/npsauv_openloop.csv";
  std::ifstream in(path);
  ASSERT_TRUE(in) << "cannot open " << path;
  std::string line;
  std::getline(in, line);
  std::vector<std::vector<double>> samples;
  while (std::getline(in, line)) {
    std::vector<double> cols;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) cols.push_back(std::stod(cell));
    ASSERT_EQ(cols.size(), 20u);
    samples.push_back(cols);
  }
  ASSERT_EQ(samples.size(), 121u);
  const NpsAuv auv;
  NpsAuv::StateVector x;
  NpsAuv::InputVector toolbox_order;
  for (int i = 0; i < kN; ++i) x[i] = samples[0][1 + i];
  for (int i = 0; i < kM; ++i) toolbox_order[i] = samples[0][1 + kN + i];
  const NpsAuv::InputVector u = NpsAuv::inputs_from_toolbox_order(toolbox_order);
  const double h = 1e-3;
  const int steps_per_sample = 500;
  double worst = 0.0;
  for (size_t s = 1; s < samples.size(); ++s) {
    for (int i = 0; i < steps_per_sample; ++i) {
      const NpsAuv::StateVector k1 = f(auv, x, u);
      const NpsAuv::StateVector k2 = f(auv, x + 0.5 * h * k1, u);
      const NpsAuv::StateVector k3 = f(auv, x + 0.5 * h * k2, u);
      const NpsAuv::StateVector k4 = f(auv, x + h * k3, u);
      x += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    }
    for (int j = 0; j < kN; ++j) {
      const double ref = samples[s][1 + j];
      const double err = std::abs(x[j] - ref) / std::max(1.0, std::abs(ref));
      worst = std::max(worst, err);
      EXPECT_LE(err, 1e-9) << "t = " << samples[s][0] << ", " << auv.state_names()[j];
    }
  }
  std::cout << "[ NpsAuv   ] open loop, RK4 h = 1e-3 s vs toolbox ode45 over 60 s: worst " << worst
            << "\n";
}

// ------------------------------------------------------------------------------------------------
// Exact Jacobian vs differences of f.

// f minus the cross-flow drag: smooth across the v = w = 0 gate, where f itself jumps.
NpsAuv::StateVector f_without_crossflow(const NpsAuv& auv, const NpsAuv::StateVector& x,
                                        const NpsAuv::InputVector& u) {
  NpsAuv::StateVector xdot = f(auv, x, u);
  const NpsAuv::CrossFlowVector cf = auv.crossflow_forces(x.data());
  NpsAuv::ForceVector tau;
  tau << 0.0, cf[0], cf[1], 0.0, cf[2], cf[3];
  xdot.head<6>() -= NpsAuv::inverse_mass_matrix() * tau;
  return xdot;
}

struct DifferenceCheck {
  double worst = 0.0;
  int row = 0, j = 0, k = 0;
};

DifferenceCheck check_jacobian_against_differences(const NpsAuv& auv,
                                                   const std::vector<ReferenceRow>& rows,
                                                   double tolerance) {
  // Entry scales: the largest |df_j/dz_k| over the reference set, so that each entry is judged
  // against its own typical size and not against a column mixing m/s^2 and m/s.
  std::vector<Jacobian> exact;
  Jacobian scale = Jacobian::Zero();
  for (const ReferenceRow& row : rows) {
    exact.push_back(exact_jacobian(auv, row.x, row.u));
    scale = scale.cwiseMax(exact.back().cwiseAbs());
  }
  // Row scales: the largest |f_j| in the reference set.
  NpsAuv::StateVector fscale = NpsAuv::StateVector::Zero();
  for (const ReferenceRow& row : rows) fscale = fscale.cwiseMax(row.xdot.cwiseAbs());
  const NpsAuv::InputVector sat_hi = NpsAuv::saturation_upper();
  DifferenceCheck result;
  for (size_t i = 0; i < rows.size(); ++i) {
    const ReferenceRow& row = rows[i];
    Eigen::Matrix<double, kN + kM, 1> z;
    z << row.x, row.u;
    const bool gated = row.x[NpsAuv::kV] == 0.0 && row.x[NpsAuv::kW] == 0.0;
    for (int k = 0; k < kN + kM; ++k) {
      const double h =
          std::cbrt(std::numeric_limits<double>::epsilon()) * std::max(1.0, std::abs(z[k]));
      // At v = w = 0 exactly (rows 201-203, 208, 210, 212-214) f jumps when v or w moves off
      // zero, and the exact column is that of the gated-off branch; it is compared with
      // differences of f minus its cross-flow part, which is that branch continued.
      const bool crosses_gate = gated && (k == NpsAuv::kV || k == NpsAuv::kW);
      const auto eval = [&](double dz) {
        Eigen::Matrix<double, kN + kM, 1> zz = z;
        zz[k] += dz;
        const NpsAuv::StateVector x = zz.head<kN>();
        const NpsAuv::InputVector u = zz.tail<kM>();
        return crosses_gate ? f_without_crossflow(auv, x, u) : f(auv, x, u);
      };
      NpsAuv::StateVector fd;
      const bool at_limit = k >= kN && std::abs(z[k]) == sat_hi[k - kN];
      if (at_limit) {
        // The clip is differentiated from inside the range: difference one-sidedly inwards,
        // second order.
        const double s = z[k] > 0.0 ? -1.0 : 1.0;
        // Grouped as differences so that an f_j that ignores z_k gives exactly 0.
        const NpsAuv::StateVector f0 = eval(0.0);
        fd = (4.0 * (eval(s * h) - f0) - (eval(2.0 * s * h) - f0)) / (2.0 * s * h);
      } else {
        if (k >= kN && std::abs(z[k]) > sat_hi[k - kN]) {
          // Beyond the limit both probes must stay beyond it, where f is flat.
          EXPECT_GT(std::abs(z[k]) - h, sat_hi[k - kN]) << "row " << row.line;
        }
        fd = (eval(h) - eval(-h)) / (2.0 * h);
      }
      for (int j = 0; j < kN; ++j) {
        const double J = exact[i](j, k);
        if (scale(j, k) == 0.0) {
          EXPECT_EQ(fd[j], 0.0) << "row " << row.line << " d" << j << "/d" << k
                                << " is structurally zero";
          continue;
        }
        // The difference quotient itself carries a rounding error of about eps |f_j| / h; for
        // entries far below |f_j| / (size of z_k) (e.g. vdot's dependence on delta_b, which only
        // reaches vdot through Minv(v, X) = 1.8e-10) that floor, not the Jacobian, dominates.
        const double rounding_floor = std::numeric_limits<double>::epsilon() * fscale[j] / h;
        const double bound = tolerance * scale(j, k) + 10.0 * rounding_floor;
        const double err = std::abs(fd[j] - J) / bound;
        EXPECT_LE(err, 1.0) << "row " << row.line << ": d" << auv.state_names()[j] << "dot/dz"
                            << k << " exact " << J << ", difference " << fd[j];
        if (err > result.worst) result = {err, row.line, j, k};
      }
    }
  }
  return result;
}

TEST(NpsAuvJacobian, ExactColumnsAgreeWithCentralDifferencesAtAllReferencePoints) {
  REQUIRE_REFERENCE(rows);
  for (const char* variant : {"toolbox", "corrected_crossflow"}) {
    const NpsAuv auv(variant);
    const DifferenceCheck worst = check_jacobian_against_differences(auv, rows, 1e-8);
    std::cout << "[ NpsAuv   ] " << variant
              << ": worst |difference - exact| / (1e-8 entry scale + 10 eps |f_j| / h) = "
              << worst.worst << " at row " << worst.row << ", d" << auv.state_names()[worst.j]
              << "dot/dz" << worst.k << "\n";
  }
}

TEST(NpsAuvJacobian, DirectionalDerivativeIsJacobianTimesDirection) {
  REQUIRE_REFERENCE(rows);
  const NpsAuv auv;
  for (const ReferenceRow& row : rows) {
    const Jacobian J = exact_jacobian(auv, row.x, row.u);
    Eigen::Matrix<double, kN + kM, 1> d;
    for (int k = 0; k < kN + kM; ++k) d[k] = std::sin(1.0 + 0.7 * k + row.line);  // any direction
    NpsAuv::StateVector dxdot;
    auv.directional_derivative(row.x.data(), row.u.data(), d.data(), d.data() + kN, dxdot.data());
    const NpsAuv::StateVector expected = J * d;
    for (int j = 0; j < kN; ++j)
      EXPECT_NEAR(dxdot[j], expected[j], 1e-12 * (J.row(j).cwiseAbs() * d.cwiseAbs())(0) + 1e-300)
          << "row " << row.line << " component " << j;
  }
}

TEST(NpsAuvJacobian, ManySeedsInOnePassMatchTheSingleColumns) {
  // The QSS2 engine asks for f, several columns and J zdot at once; every pass width (1, 2,
  // 4, 6, 8, and chunks beyond 8) and the cross-flow chain rule used for wide passes must
  // give what one-column passes give.
  REQUIRE_REFERENCE(rows);
  const NpsAuv auv;
  constexpr int kZ = kN + kM;
  for (const ReferenceRow& row : rows) {
    const Jacobian J = exact_jacobian(auv, row.x, row.u);
    NpsAuv::StateVector f;
    auv.derivatives(row.x.data(), row.u.data(), f.data());
    for (int count : {1, 2, 3, 5, 6, 7, 8, 11, 19}) {
      Eigen::Matrix<double, kZ, Eigen::Dynamic> seeds = Eigen::Matrix<double, kZ, Eigen::Dynamic>::Zero(kZ, count);
      for (int j = 0; j < count; ++j) {
        if (j % 3 == 2) {
          for (int k = 0; k < kZ; ++k) seeds(k, j) = std::cos(0.3 * k + j + row.line);  // a general direction
        } else {
          seeds((5 * j + row.line) % kZ, j) = 1.0;  // a unit column
        }
      }
      Eigen::Matrix<double, kN, Eigen::Dynamic> tangents(kN, count);
      NpsAuv::StateVector value;
      auv.derivatives_and_tangents(row.x.data(), row.u.data(), count, seeds.data(), value.data(), tangents.data());
      for (int i = 0; i < kN; ++i) ASSERT_EQ(value[i], f[i]) << "row " << row.line << " count " << count;
      for (int j = 0; j < count; ++j) {
        const NpsAuv::StateVector expected = J * seeds.col(j);
        for (int i = 0; i < kN; ++i)
          ASSERT_NEAR(tangents(i, j), expected[i], 1e-12 * (J.row(i).cwiseAbs() * seeds.col(j).cwiseAbs())(0) + 1e-300)
              << "row " << row.line << " count " << count << " seed " << j << " component " << i;
      }
    }
  }
}

TEST(NpsAuvJacobian, SaturatedInputsHaveNoAuthorityButLimitsDo) {
  const NpsAuv auv;
  NpsAuv::StateVector x = trim_state(1.1);
  x[NpsAuv::kV] = 0.05;
  x[NpsAuv::kW] = -0.04;
  const double lim = NpsAuv::kPlaneLimit;
  NpsAuv::InputVector at_limit, beyond;
  at_limit << lim, lim, lim, lim, lim, 1500.0;
  beyond << 1.5 * lim, -1.5 * lim, 1.5 * lim, 1.5 * lim, -1.5 * lim, 2000.0;
  const Jacobian J_at = exact_jacobian(auv, x, at_limit);
  const Jacobian J_beyond = exact_jacobian(auv, x, beyond);
  for (int k = kN; k < kN + kM; ++k) {
    EXPECT_GT(J_at.col(k).head<6>().cwiseAbs().maxCoeff(), 0.0) << "input " << k - kN;
    EXPECT_EQ(J_beyond.col(k).cwiseAbs().maxCoeff(), 0.0) << "input " << k - kN;
  }
  // Same value either side of the clip.
  NpsAuv::InputVector clipped = beyond;
  clipped << lim, -lim, lim, lim, -lim, 1500.0;
  EXPECT_EQ(f(auv, x, beyond), f(auv, x, clipped));
}

// ------------------------------------------------------------------------------------------------

TEST(NpsAuvPattern, DeclaredPatternCoversAndIsTightOnTheExactJacobian) {
  REQUIRE_REFERENCE(rows);
  const NpsAuv auv;
  const qsscontrol::DependencyPattern pattern = auv.dependency_pattern();
  ASSERT_EQ(pattern.rows(), kN);
  ASSERT_EQ(pattern.cols(), kN + kM);
  Eigen::Matrix<bool, kN, kN + kM> seen = Eigen::Matrix<bool, kN, kN + kM>::Constant(false);
  for (const char* variant : {"toolbox", "corrected_crossflow"}) {
    const NpsAuv plant(variant);
    ASSERT_EQ(plant.dependency_pattern(), pattern);
    for (const ReferenceRow& row : rows) {
      const Jacobian J = exact_jacobian(plant, row.x, row.u);
      for (int j = 0; j < kN; ++j)
        for (int k = 0; k < kN + kM; ++k)
          if (J(j, k) != 0.0) {
            seen(j, k) = true;
            EXPECT_TRUE(pattern(j, k)) << variant << " row " << row.line << ": d"
                                       << auv.state_names()[j] << "dot/dz" << k << " = "
                                       << J(j, k) << " outside the declared pattern";
          }
    }
  }
  // Tight: nothing declared that never shows up (a loose pattern costs the engine updates).
  for (int j = 0; j < kN; ++j)
    for (int k = 0; k < kN + kM; ++k)
      EXPECT_EQ(pattern(j, k), seen(j, k)) << "entry (" << j << ", " << k << ")";
  // Probing f by perturbation finds nothing outside it either.
  const qsscontrol::DependencyPattern probed =
      qsscontrol::probe_dependency_pattern(auv, rows[0].x, rows[0].u);
  for (int j = 0; j < kN; ++j)
    for (int k = 0; k < kN + kM; ++k)
      if (probed(j, k)) {
        EXPECT_TRUE(pattern(j, k)) << "probed (" << j << ", " << k << ")";
      }
}

// ------------------------------------------------------------------------------------------------

TEST(NpsAuvDomain, SurgeSpeedZeroIsTheThrustSingularity) {
  const NpsAuv auv;
  NpsAuv::StateVector xdot, col;
  for (double u : {0.0, -0.0, 5e-7, -5e-7}) {
    const NpsAuv::StateVector x = trim_state(u);
    const NpsAuv::InputVector in = trim_input(1000.0);
    try {
      auv.derivatives(x.data(), in.data(), xdot.data());
      ADD_FAILURE() << "no error at u = " << u;
    } catch (const ModelDomainError& e) {
      EXPECT_NE(std::string(e.what()).find("surge speed u"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("singularity u = 0"), std::string::npos) << e.what();
    }
    EXPECT_THROW(auv.jacobian_column(x.data(), in.data(), 0, col.data()), ModelDomainError);
  }
  // The reference's slowest rows (u = 0.05 m/s) and a speed just above the threshold are fine.
  const NpsAuv::StateVector slow = trim_state(2e-6);
  EXPECT_NO_THROW(auv.derivatives(slow.data(), trim_input(1500.0).data(), xdot.data()));
}

TEST(NpsAuvDomain, PitchPlusMinusHalfPiIsTheEulerSingularity) {
  const NpsAuv auv;
  NpsAuv::StateVector xdot;
  for (double theta : {kPi / 2, -kPi / 2, kPi / 2 + 1e-7}) {
    NpsAuv::StateVector x = trim_state(1.1);
    x[NpsAuv::kTheta] = theta;
    try {
      auv.derivatives(x.data(), trim_input(800.0).data(), xdot.data());
      ADD_FAILURE() << "no error at theta = " << theta;
    } catch (const ModelDomainError& e) {
      EXPECT_NE(std::string(e.what()).find("theta"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("pi/2"), std::string::npos) << e.what();
    }
  }
}

TEST(NpsAuvDomain, PropellerStronglyReversedGivesComplexThrust) {
  const NpsAuv auv;
  NpsAuv::StateVector xdot, col;
  const NpsAuv::InputVector reversed = trim_input(-1500.0);
  NpsAuv::StateVector x = trim_state(0.1);
  try {
    auv.derivatives(x.data(), reversed.data(), xdot.data());
    ADD_FAILURE() << "no error for u = 0.1, n = -1500";
  } catch (const ModelDomainError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("Ct + 1"), std::string::npos) << msg;
    EXPECT_NE(msg.find("eta = "), std::string::npos) << msg;
    EXPECT_NE(msg.find("complex"), std::string::npos) << msg;
  }
  EXPECT_THROW(auv.jacobian_column(x.data(), reversed.data(), kN + 5, col.data()),
               ModelDomainError);
  // Backwards motion with forward thrust is the same condition.
  x = trim_state(-0.1);
  EXPECT_THROW(auv.derivatives(x.data(), trim_input(1500.0).data(), xdot.data()),
               ModelDomainError);
  // Mildly reversed (reference row 215: u = 1.1, n = -500) is inside the domain.
  x = trim_state(1.1);
  EXPECT_NO_THROW(auv.derivatives(x.data(), trim_input(-500.0).data(), xdot.data()));
}

TEST(NpsAuvDomain, ZeroCrossFlowSpeedAtAStripIsZeroOverZero) {
  const NpsAuv auv;
  NpsAuv::StateVector xdot;
  // -L/2 * 0.5 is exact, so the bow strip x = -2.65 m sees vl = 1.325 - 1.325 = 0 and wl = 0.
  NpsAuv::StateVector x = trim_state(1.1);
  x[NpsAuv::kV] = 1.325;
  x[NpsAuv::kR] = 0.5;
  try {
    auv.derivatives(x.data(), trim_input(800.0).data(), xdot.data());
    ADD_FAILURE() << "no error with Ucf = 0 at a strip";
  } catch (const ModelDomainError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("Ucf"), std::string::npos) << msg;
    EXPECT_NE(msg.find("0/0"), std::string::npos) << msg;
  }
  // Same in the heave plane at the stern strip x = +2.65 m: wl = w - x q = 1.325 - 1.325.
  x = trim_state(1.1);
  x[NpsAuv::kW] = 1.325;
  x[NpsAuv::kQ] = 0.5;
  EXPECT_THROW(auv.derivatives(x.data(), trim_input(800.0).data(), xdot.data()), ModelDomainError);
  // v = w = 0 is not this case: the toolbox then skips the drag altogether.
  x = trim_state(1.1);
  x[NpsAuv::kQ] = 0.05;
  x[NpsAuv::kR] = 0.1;
  EXPECT_NO_THROW(auv.derivatives(x.data(), trim_input(800.0).data(), xdot.data()));
}

TEST(NpsAuvDomain, NonFiniteInputIsReportedNotReturned) {
  const NpsAuv auv;
  NpsAuv::StateVector xdot;
  NpsAuv::StateVector x = trim_state(1.1);
  x[NpsAuv::kP] = std::numeric_limits<double>::quiet_NaN();
  try {
    auv.derivatives(x.data(), trim_input(800.0).data(), xdot.data());
    ADD_FAILURE() << "NaN state accepted";
  } catch (const ModelDomainError& e) {
    EXPECT_NE(std::string(e.what()).find("state p"), std::string::npos) << e.what();
  }
  x = trim_state(1.1);
  NpsAuv::InputVector in = trim_input(std::numeric_limits<double>::infinity());
  // +inf rpm saturates to 1500 and is harmless; NaN is not.
  EXPECT_NO_THROW(auv.derivatives(x.data(), in.data(), xdot.data()));
  in[NpsAuv::kRudder] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(auv.derivatives(x.data(), in.data(), xdot.data()), ModelDomainError);
}

// ------------------------------------------------------------------------------------------------

TEST(NpsAuvVariant, LookupByNameAndUnknownName) {
  EXPECT_EQ(NpsAuv().variant(), NpsAuv::Variant::Toolbox);
  EXPECT_EQ(NpsAuv("toolbox").variant(), NpsAuv::Variant::Toolbox);
  EXPECT_EQ(NpsAuv("corrected_crossflow").variant(), NpsAuv::Variant::CorrectedCrossFlow);
  EXPECT_EQ(NpsAuv(NpsAuv::Variant::CorrectedCrossFlow).variant_name(), "corrected_crossflow");
  EXPECT_EQ(NpsAuv::variant_names(), (std::vector<std::string>{"toolbox", "corrected_crossflow"}));
  try {
    NpsAuv bad("corrected");
    ADD_FAILURE() << "unknown variant accepted";
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("'corrected'"), std::string::npos) << msg;
    EXPECT_NE(msg.find("toolbox"), std::string::npos) << msg;
    EXPECT_NE(msg.find("corrected_crossflow"), std::string::npos) << msg;
  }
}

TEST(NpsAuvVariant, CorrectedChangesOnlyTheHeaveAndPitchCrossFlow) {
  REQUIRE_REFERENCE(rows);
  const NpsAuv toolbox("toolbox"), corrected("corrected_crossflow");
  int differing = 0;
  for (const ReferenceRow& row : rows) {
    const NpsAuv::ForceVector a = toolbox.generalized_forces(row.x.data(), row.u.data());
    const NpsAuv::ForceVector b = corrected.generalized_forces(row.x.data(), row.u.data());
    // X, Y, K, N bit for bit.
    EXPECT_EQ(a[0], b[0]);
    EXPECT_EQ(a[1], b[1]);
    EXPECT_EQ(a[3], b[3]);
    EXPECT_EQ(a[5], b[5]);
    const NpsAuv::StateVector fa = f(toolbox, row.x, row.u), fb = f(corrected, row.x, row.u);
    EXPECT_EQ(fa.tail<6>(), fb.tail<6>()) << "kinematics";
    const bool gated = row.x[NpsAuv::kV] == 0.0 && row.x[NpsAuv::kW] == 0.0;
    if (gated) {
      EXPECT_EQ(fa, fb) << "row " << row.line << ": no cross-flow at v = w = 0 in either";
    } else {
      EXPECT_NE(a[2], b[2]) << "row " << row.line;
      EXPECT_NE(a[4], b[4]) << "row " << row.line;
      // Z and M differ, and Minv spreads that into every acceleration.
      if ((fa.head<6>() - fb.head<6>()).cwiseAbs().minCoeff() > 0.0) ++differing;
    }
  }
  EXPECT_GT(differing, 190);
  // Purely lateral cross-flow (w = q = 0): wl = 0 on every strip, so the variants agree.
  NpsAuv::StateVector x = trim_state(1.1);
  x[NpsAuv::kV] = 0.2;
  x[NpsAuv::kR] = -0.1;
  x[NpsAuv::kP] = 0.03;
  const NpsAuv::InputVector in = trim_input(1000.0);
  EXPECT_EQ(f(toolbox, x, in), f(corrected, x, in));
}

TEST(NpsAuvVariant, CorrectedHeaveAndPitchDragOpposeTheLocalFlow) {
  const NpsAuv toolbox("toolbox"), corrected("corrected_crossflow");
  for (double w : {0.2, -0.2}) {
    NpsAuv::StateVector x = trim_state(1.1);
    x[NpsAuv::kW] = w;
    const NpsAuv::CrossFlowVector c = corrected.crossflow_forces(x.data());
    const NpsAuv::CrossFlowVector t = toolbox.crossflow_forces(x.data());
    EXPECT_LT(c[1] * w, 0.0) << "corrected heave drag opposes w = " << w;
    EXPECT_GT(t[1] * w, 0.0) << "toolbox heave 'drag' acts along w = " << w;
    EXPECT_EQ(c[1], -t[1]);
  }
  // Mirror the sway plane into the heave plane: (v, r) = (a, b) has the same local speeds as
  // (w, q) = (a, -b), and D doubles (0.6 instead of 0.3). Drag that opposes the flow must then give
  // Z = 2 Y and, since dM = -x dZ while dN = x dY, M = -2 N.
  for (double a : {0.15, -0.07, 0.0}) {
    for (double b : {0.1, -0.04}) {
      NpsAuv::StateVector sway = trim_state(1.1), heave = trim_state(1.1);
      sway[NpsAuv::kV] = a;
      sway[NpsAuv::kR] = b;
      heave[NpsAuv::kW] = a;
      heave[NpsAuv::kQ] = -b;
      if (a == 0.0) {  // keep the gate open
        sway[NpsAuv::kW] = heave[NpsAuv::kV] = 0.0;
        sway[NpsAuv::kV] = heave[NpsAuv::kW] = 1e-3;
      }
      const NpsAuv::CrossFlowVector s = corrected.crossflow_forces(sway.data());
      const NpsAuv::CrossFlowVector h = corrected.crossflow_forces(heave.data());
      EXPECT_NEAR(h[1], 2.0 * s[0], 1e-12 * std::abs(s[0])) << a << " " << b;
      EXPECT_NEAR(h[2], -2.0 * s[3], 1e-12 * std::abs(s[3])) << a << " " << b;
      // A pitch rate alone is damped: M opposes q.
      if (a == 0.0) {
        EXPECT_LT(h[2] * heave[NpsAuv::kQ], 0.0);
      }
    }
  }
}

// ------------------------------------------------------------------------------------------------

TEST(NpsAuvInterface, NamesUnitsLimitsAndOrder) {
  const NpsAuv auv;
  EXPECT_EQ(auv.n_states(), 12);
  EXPECT_EQ(auv.n_inputs(), 6);
  EXPECT_TRUE(auv.has_jacobian());
  EXPECT_EQ(auv.state_names(), (std::vector<std::string>{"u", "v", "w", "p", "q", "r", "x", "y",
                                                          "z", "phi", "theta", "psi"}));
  EXPECT_EQ(auv.input_names(), (std::vector<std::string>{"delta_r", "delta_s", "delta_b",
                                                          "delta_bs", "delta_bp", "n"}));
  EXPECT_EQ(auv.state_units()[0], "m/s");
  EXPECT_EQ(auv.state_units()[3], "rad/s");
  EXPECT_EQ(auv.state_units()[6], "m");
  EXPECT_EQ(auv.state_units()[11], "rad");
  EXPECT_EQ(auv.input_units(),
            (std::vector<std::string>{"rad", "rad", "rad", "rad", "rad", "rpm"}));
  EXPECT_EQ(NpsAuv::kPlaneLimit, 20.0 * kPi / 180.0);
  NpsAuv::InputVector lo, hi, slo;
  const double d = 0.3490658503988659;
  lo << -d, -d, -d, -d, -d, 0.0;
  hi << d, d, d, d, d, 1500.0;
  slo << -d, -d, -d, -d, -d, -1500.0;
  EXPECT_EQ(NpsAuv::input_lower(), lo);
  EXPECT_EQ(NpsAuv::input_upper(), hi);
  EXPECT_EQ(NpsAuv::saturation_lower(), slo);
  EXPECT_EQ(NpsAuv::saturation_upper(), hi);
  NpsAuv::InputVector paper;
  paper << 1, 2, 3, 4, 5, 6;  // r, s, b, bs, bp, n
  NpsAuv::InputVector toolbox;
  toolbox << 1, 2, 3, 5, 4, 6;  // r, s, b, bp, bs, n
  EXPECT_EQ(NpsAuv::inputs_to_toolbox_order(paper), toolbox);
  EXPECT_EQ(NpsAuv::inputs_from_toolbox_order(toolbox), paper);
  EXPECT_THROW(auv.jacobian_column(trim_state(1.1).data(), trim_input(800).data(), 18, nullptr),
               std::out_of_range);
  // The Vector wrappers of Plant reach the same code.
  const qsscontrol::Vector xdot = auv.evaluate(qsscontrol::Vector(trim_state(1.1)),
                                               qsscontrol::Vector(trim_input(2750.0 / kPi)));
  EXPECT_EQ(xdot.head(6).cwiseAbs().maxCoeff(), 0.0);
}

TEST(NpsAuvInterface, BowPlanesEnterOnlyThroughTheirSum) {
  // Only delta_bp + delta_bs matters in npsauv.m, so the reference data cannot tell the two
  // orders apart; this pins down that property itself.
  const NpsAuv auv;
  NpsAuv::StateVector x = trim_state(1.1);
  x[NpsAuv::kW] = 0.1;
  x[NpsAuv::kQ] = 0.05;
  NpsAuv::InputVector in = trim_input(1000.0);
  in[NpsAuv::kBowPlaneStarboard] = 0.1;
  in[NpsAuv::kBowPlanePort] = -0.05;
  const Jacobian J = exact_jacobian(auv, x, in);
  EXPECT_EQ(J.col(kN + NpsAuv::kBowPlaneStarboard), J.col(kN + NpsAuv::kBowPlanePort));
  NpsAuv::InputVector swapped = in;
  std::swap(swapped[NpsAuv::kBowPlaneStarboard], swapped[NpsAuv::kBowPlanePort]);
  const NpsAuv::StateVector a = f(auv, x, in), b = f(auv, x, swapped);
  for (int j = 0; j < kN; ++j) EXPECT_NEAR(a[j], b[j], 1e-15 * std::max(1.0, std::abs(a[j])));
}

}  // namespace
