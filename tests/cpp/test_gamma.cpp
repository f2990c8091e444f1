// The controller's Gamma(tau) = int_0^tau e^{A s} ds B against the exponential of the
// augmented matrix [[A, B], [0, 0]] (Eigen's Pade-based matrix exponential, an independent
// method), at operating points the closed loop visits, for tau from 1 ms to the largest cap.
#include <gtest/gtest.h>

#include <unsupported/Eigen/MatrixFunctions>
#include <cmath>
#include <vector>

#include "controllers/odc/odc_controller.hpp"
#include "controllers/odc/series.hpp"
#include "plants/npsauv.hpp"

using namespace qsscontrol;

namespace {

Matrix augmented_gamma(const Matrix& A, const Matrix& B, double tau) {
  const Eigen::Index n = A.rows(), m = B.cols();
  Matrix M = Matrix::Zero(n + m, n + m);
  M.topLeftCorner(n, n) = A * tau;
  M.topRightCorner(n, m) = B * tau;
  const Matrix E = M.exp();
  return E.topRightCorner(n, m);
}

struct OperatingPoint {
  Vector x, u;
};

// Trim at several speeds, and states of the paper's run: diving at 15 deg pitch with the stern
// plane deflected, turning with rudder and roll, slow with the planes at their limits.
std::vector<OperatingPoint> operating_points() {
  std::vector<OperatingPoint> points;
  for (double speed : {0.5, 0.9, 1.1, 1.5, 1.8}) {
    OperatingPoint p{Vector::Zero(12), Vector::Zero(6)};
    p.x[NpsAuv::kU] = speed;
    p.x[NpsAuv::kZ] = 10.0;
    p.u[NpsAuv::kShaftSpeed] = NpsAuv::trim_rpm(speed);
    points.push_back(p);
  }
  OperatingPoint dive{Vector::Zero(12), Vector::Zero(6)};
  dive.x << 1.2, 0.02, 0.08, 0.01, -0.03, 0.02, 40.0, 12.0, 18.0, 0.03, -0.26, 0.6;
  dive.u << 0.05, 0.2, 0.0, 0.1, 0.1, NpsAuv::trim_rpm(1.4);
  points.push_back(dive);
  OperatingPoint slow{Vector::Zero(12), Vector::Zero(6)};
  slow.x << 0.6, -0.05, 0.1, -0.02, 0.05, -0.1, 0.0, 0.0, 30.0, -0.08, 0.5, -2.0;
  slow.u << -0.349, -0.349, 0.0, 0.349, 0.349, NpsAuv::trim_rpm(0.6);
  points.push_back(slow);
  return points;
}

}  // namespace

TEST(Gamma, ExactAgainstTheAugmentedExponentialFromOneMillisecondToTheCap) {
  const NpsAuv plant;
  for (const auto& point : operating_points()) {
    const Matrix J = plant.jacobian(point.x, point.u);
    const Matrix A = J.leftCols(12), B = J.rightCols(6);
    for (double tau = 1e-3; tau <= Horizon::kLongestCap * 1.0001; tau *= 1.7) {
      const Matrix reference = augmented_gamma(A, B, tau);
      const Matrix ours = gamma_exact(A, B, tau);
      EXPECT_LE((ours - reference).norm(), 1e-10 * reference.norm()) << "u = " << point.x[0] << ", tau = " << tau;
    }
    const Matrix at_cap = augmented_gamma(A, B, Horizon::kLongestCap);
    EXPECT_LE((gamma_exact(A, B, Horizon::kLongestCap) - at_cap).norm(), 1e-10 * at_cap.norm());
  }
}

TEST(Gamma, ObjectiveRowsAreTheRowsOfEGamma) {
  const NpsAuv plant;
  const auto point = operating_points()[5];
  const Matrix J = plant.jacobian(point.x, point.u);
  const Matrix A = J.leftCols(12), B = J.rightCols(6);
  Matrix E = Matrix::Zero(3, 12);
  E(0, NpsAuv::kU) = 2.0;
  E(1, NpsAuv::kPsi) = -1.3;
  E(2, NpsAuv::kZ) = 0.7;
  E(2, NpsAuv::kQ) = 0.2;
  for (double tau : {1e-3, 0.37, 1.8, 20.0, 60.0}) {
    const Matrix reference = E * augmented_gamma(A, B, tau);
    const Matrix ours = gamma_exact(A, B, tau, &E);
    for (Eigen::Index r = 0; r < 3; ++r)
      EXPECT_LE((ours.row(r) - reference.row(r)).norm(), 1e-10 * reference.row(r).norm()) << tau << " row " << r;
  }
}

TEST(Gamma, TheSeriesIsFarOffAtLongHorizonsAndTheLadderIsNot) {
  // Measured: at trim, Gamma[z, delta_s] is 14.97 at 20 s; 12 terms give 95.
  const NpsAuv plant;
  const auto point = operating_points()[2];
  const Matrix J = plant.jacobian(point.x, point.u);
  const Matrix A = J.leftCols(12), B = J.rightCols(6);
  const double reference = augmented_gamma(A, B, 20.0)(NpsAuv::kZ, NpsAuv::kSternPlanes);
  EXPECT_GT(std::abs(gamma_series(A, B, 20.0, 12)(NpsAuv::kZ, NpsAuv::kSternPlanes) - reference), std::abs(reference));
  EXPECT_NEAR(gamma_exact(A, B, 20.0)(NpsAuv::kZ, NpsAuv::kSternPlanes), reference, 1e-10 * std::abs(reference));
}

TEST(Gamma, RowsAtAnyMultipleOfTheStepMatchTheExponential) {
  // The adaptive search reads e W(k h) from binary digits of k: check every k up to 2^6.
  const NpsAuv plant;
  const auto point = operating_points()[1];
  const Matrix J = plant.jacobian(point.x, point.u);
  const Matrix A = J.leftCols(12);
  const RowMajorMatrix a_rows = A;
  RowMajorMatrix rows = RowMajorMatrix::Zero(2, 12);
  rows(0, NpsAuv::kZ) = 1.0;
  rows(1, NpsAuv::kPsi) = 1.0;
  GammaLadder ladder(12, 2);
  const double h = 0.05;
  ladder.build(a_rows.data(), rows.data(), h, 6);
  Vector out(12);
  for (std::uint64_t k = 1; k <= 64; ++k) {
    const Matrix W = augmented_gamma(A, Matrix::Identity(12, 12), static_cast<double>(k) * h);
    for (int r = 0; r < 2; ++r) {
      ladder.row_at(r, k, out.data());
      const Vector reference = (rows.row(r) * W).transpose();
      EXPECT_LE((out - reference).norm(), 1e-12 * reference.norm()) << k;
    }
  }
}

TEST(Gamma, BadInputIsRefused) {
  EXPECT_THROW(gamma_exact(Matrix::Identity(3, 3), Matrix::Ones(2, 1), 1.0), std::invalid_argument);
  EXPECT_THROW(gamma_exact(Matrix::Identity(2, 2), Matrix::Ones(2, 1), 0.0), std::invalid_argument);
  EXPECT_THROW(gamma_exact(Matrix::Identity(2, 2), Matrix::Ones(2, 1), std::nan("")), std::invalid_argument);
  const Matrix wrong_e = Matrix::Ones(1, 3);
  EXPECT_THROW(gamma_exact(Matrix::Identity(2, 2), Matrix::Ones(2, 1), 1.0, &wrong_e), std::invalid_argument);
}

TEST(Gamma, ARebuildFromTheSameInputsIsTheLadderItHolds) {
  // A build whose A, rows, step and depth are the last build's, bit for bit, reuses the ladder;
  // any other is built anew and equals a fresh ladder's, bit for bit (nothing of the last kept).
  const NpsAuv plant;
  const auto points = operating_points();
  const RowMajorMatrix a1 = plant.jacobian(points[5].x, points[5].u).leftCols(12);
  const RowMajorMatrix a2 = plant.jacobian(points[6].x, points[6].u).leftCols(12);
  RowMajorMatrix E = RowMajorMatrix::Zero(2, 12);
  E(0, NpsAuv::kZ) = 1.0;
  E(1, NpsAuv::kPsi) = 1.0;
  auto expect_same = [](const GammaLadder& ours, const GammaLadder& fresh) {
    ASSERT_EQ(ours.levels(), fresh.levels());
    ASSERT_EQ(ours.step(), fresh.step());
    for (int j = 0; j <= ours.levels(); ++j)
      for (int r = 0; r < 2; ++r)
        for (int c = 0; c < 12; ++c) ASSERT_EQ(ours.row(j, r)[c], fresh.row(j, r)[c]) << j << " " << r << " " << c;
    Vector a(12), b(12);
    for (std::uint64_t k : {std::uint64_t{1}, std::uint64_t{37}, std::uint64_t{1} << ours.levels()})
      for (int r = 0; r < 2; ++r) {
        ours.row_at(r, k, a.data());
        fresh.row_at(r, k, b.data());
        for (int c = 0; c < 12; ++c) ASSERT_EQ(a[c], b[c]) << "k = " << k;
      }
  };
  auto fresh = [](const RowMajorMatrix& a, const RowMajorMatrix& e, double h, int levels) {
    GammaLadder ladder(12, 2);
    ladder.build(a.data(), e.data(), h, levels);
    return ladder;
  };
  const double h = 0.01;
  GammaLadder ladder(12, 2);
  ladder.build(a1.data(), E.data(), h, 12);
  ladder.build(a1.data(), E.data(), h, 12);
  EXPECT_EQ(ladder.builds(), 2);
  EXPECT_EQ(ladder.reuses(), 1);
  expect_same(ladder, fresh(a1, E, h, 12));
  ladder.build(a2.data(), E.data(), h, 12);  // another A
  EXPECT_EQ(ladder.reuses(), 1);
  expect_same(ladder, fresh(a2, E, h, 12));
  RowMajorMatrix other = E;  // other rows
  other(1, NpsAuv::kU) = 0.5;
  ladder.build(a2.data(), other.data(), h, 12);
  EXPECT_EQ(ladder.reuses(), 1);
  expect_same(ladder, fresh(a2, other, h, 12));
  ladder.build(a2.data(), other.data(), h, 11);  // fewer levels
  EXPECT_EQ(ladder.reuses(), 1);
  expect_same(ladder, fresh(a2, other, h, 11));
  ladder.build(a2.data(), other.data(), 2.0 * h, 11);  // another step
  EXPECT_EQ(ladder.reuses(), 1);
  expect_same(ladder, fresh(a2, other, 2.0 * h, 11));
  // A differing in one entry by one unit in the last place is another A.
  RowMajorMatrix nudged = a2;
  nudged(3, 4) = std::nextafter(nudged(3, 4), 1e300);
  ladder.build(nudged.data(), other.data(), 2.0 * h, 11);
  EXPECT_EQ(ladder.reuses(), 1);
  expect_same(ladder, fresh(nudged, other, 2.0 * h, 11));
  ladder.build(nudged.data(), other.data(), 2.0 * h, 11);
  EXPECT_EQ(ladder.reuses(), 2);
  EXPECT_EQ(ladder.builds(), 8);
}
