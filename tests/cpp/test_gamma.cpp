// The controller's Gamma(tau) = int_0^tau e^{A s} ds B against the exponential of the
// augmented matrix [[A, B], [0, 0]] (Eigen's Pade-based matrix exponential, an independent
// method), at operating points the closed loop visits, for tau from 1 ms to the largest cap.
#include <gtest/gtest.h>

#include <unsupported/Eigen/MatrixFunctions>
#include <cmath>
#include <vector>

#include "controller.hpp"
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
      const Matrix ours = Controller::gamma_exact(A, B, tau);
      EXPECT_LE((ours - reference).norm(), 1e-10 * reference.norm()) << "u = " << point.x[0] << ", tau = " << tau;
    }
    const Matrix at_cap = augmented_gamma(A, B, Horizon::kLongestCap);
    EXPECT_LE((Controller::gamma_exact(A, B, Horizon::kLongestCap) - at_cap).norm(), 1e-10 * at_cap.norm());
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
    const Matrix ours = Controller::gamma_exact(A, B, tau, &E);
    for (Eigen::Index r = 0; r < 3; ++r)
      EXPECT_LE((ours.row(r) - reference.row(r)).norm(), 1e-10 * reference.row(r).norm()) << tau << " row " << r;
  }
}

TEST(Gamma, TheSeriesIsFarOffAtLongHorizonsAndTheLadderIsNot) {
  // The measurement: at trim, Gamma[z, delta_s] is 14.97 at 20 s; 12 terms give 95.
  const NpsAuv plant;
  const auto point = operating_points()[2];
  const Matrix J = plant.jacobian(point.x, point.u);
  const Matrix A = J.leftCols(12), B = J.rightCols(6);
  const double reference = augmented_gamma(A, B, 20.0)(NpsAuv::kZ, NpsAuv::kSternPlanes);
  EXPECT_GT(std::abs(Controller::gamma(A, B, 20.0, 12)(NpsAuv::kZ, NpsAuv::kSternPlanes) - reference), std::abs(reference));
  EXPECT_NEAR(Controller::gamma_exact(A, B, 20.0)(NpsAuv::kZ, NpsAuv::kSternPlanes), reference, 1e-10 * std::abs(reference));
}

TEST(Gamma, RowsAtAnyMultipleOfTheStepMatchTheExponential) {
  // The adaptive search reads e W(k h) from binary digits of k: check every k up to 2^6.
  const NpsAuv plant;
  const auto point = operating_points()[1];
  const Matrix J = plant.jacobian(point.x, point.u);
  const Matrix A = J.leftCols(12);
  const Controller::RowMajorMatrix a_rows = A;
  Controller::RowMajorMatrix rows = Controller::RowMajorMatrix::Zero(2, 12);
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

TEST(Gamma, ComposingWithOneMoreDigitIsTheRowAtTheLongerMultiple) {
  // The adaptive bisection's step: e W(T + 2^j h) from e W(T) with one row product, against
  // row_at and the exponential, for the dense ladder and the block-triangular one.
  const NpsAuv plant;
  const auto point = operating_points()[5];
  const Matrix A = plant.jacobian(point.x, point.u).leftCols(12);
  const Controller::RowMajorMatrix a_rows = A;
  Controller::RowMajorMatrix rows = Controller::RowMajorMatrix::Zero(2, 12);
  rows(0, NpsAuv::kZ) = 1.0;
  rows(1, NpsAuv::kPsi) = 1.0;
  std::vector<int> order;
  const int coupled = GammaLadder::downstream_order(NpsAuv().dependency_pattern(), order);
  const double h = 0.05;
  for (bool structured : {false, true}) {
    GammaLadder ladder(12, 2);
    if (structured) ladder.set_structure(order, coupled);
    ladder.build(a_rows.data(), rows.data(), h, 6);
    ASSERT_EQ(ladder.blocked(), structured);
    Vector from(12), composed(12), direct(12);
    for (std::uint64_t k = 1; k < 64; ++k)
      for (int j = 0; j < 6 && k + (std::uint64_t{1} << j) <= 64; ++j) {
        const std::uint64_t longer = k + (std::uint64_t{1} << j);
        const Matrix W = augmented_gamma(A, Matrix::Identity(12, 12), static_cast<double>(longer) * h);
        for (int r = 0; r < 2; ++r) {
          ladder.row_at(r, k, from.data());
          ladder.compose(r, from.data(), j, composed.data());
          ladder.row_at(r, longer, direct.data());
          EXPECT_LE((composed - direct).norm(), 1e-13 * direct.norm()) << k << " + 2^" << j;
          const Vector w_row = W.row(r == 0 ? NpsAuv::kZ : NpsAuv::kPsi).transpose();
          Vector reference(12);
          ladder.to_order(w_row.data(), reference.data());
          EXPECT_LE((composed - reference).norm(), 1e-12 * reference.norm()) << k << " + 2^" << j;
        }
      }
  }
}

TEST(Gamma, BadInputIsRefused) {
  EXPECT_THROW(Controller::gamma_exact(Matrix::Identity(3, 3), Matrix::Ones(2, 1), 1.0), std::invalid_argument);
  EXPECT_THROW(Controller::gamma_exact(Matrix::Identity(2, 2), Matrix::Ones(2, 1), 0.0), std::invalid_argument);
  EXPECT_THROW(Controller::gamma_exact(Matrix::Identity(2, 2), Matrix::Ones(2, 1), std::nan("")), std::invalid_argument);
  const Matrix wrong_e = Matrix::Ones(1, 3);
  EXPECT_THROW(Controller::gamma_exact(Matrix::Identity(2, 2), Matrix::Ones(2, 1), 1.0, &wrong_e), std::invalid_argument);
}

namespace {

// A row of a ladder (in its order) in the states' order.
Vector in_state_order(const GammaLadder& ladder, const double* row) {
  const int n = static_cast<int>(ladder.order().size());
  Vector out(n);
  for (int p = 0; p < n; ++p) out[ladder.order()[p]] = row[p];
  return out;
}

// e W(2^j h) of every level and e W(k h) at a few multiples, of two ladders built from the same
// A and rows, agree to `relative` (each row against its own size), in the states' order.
void expect_same_ladder(const GammaLadder& ours, const GammaLadder& reference, int rows, int n, double relative) {
  ASSERT_EQ(ours.levels(), reference.levels());
  for (int j = 0; j <= ours.levels(); ++j)
    for (int r = 0; r < rows; ++r) {
      const Vector a = in_state_order(ours, ours.row(j, r)), b = in_state_order(reference, reference.row(j, r));
      EXPECT_LE((a - b).norm(), relative * b.norm()) << "level " << j << " row " << r;
    }
  Vector a(n), b(n);
  const std::uint64_t top = std::uint64_t{1} << ours.levels();
  for (std::uint64_t k : {std::uint64_t{1}, std::uint64_t{3}, std::uint64_t{37}, top / 3 + 1, top - 1, top}) {
    if (k < 1 || k > top) continue;
    for (int r = 0; r < rows; ++r) {
      ours.row_at(r, k, a.data());
      reference.row_at(r, k, b.data());
      EXPECT_LE((in_state_order(ours, a.data()) - in_state_order(reference, b.data())).norm(),
                relative * in_state_order(reference, b.data()).norm())
          << "k = " << k << " row " << r;
    }
  }
}

// rows e_r W(2^levels h) of a ladder against E times the exponential of [[A, I], [0, 0]].
void expect_exponential(const GammaLadder& ladder, const Matrix& A, const Matrix& E, double relative) {
  const Eigen::Index n = A.rows();
  const double tau = std::ldexp(ladder.step(), ladder.levels());
  const Matrix W = E * augmented_gamma(A, Matrix::Identity(n, n), tau);
  for (Eigen::Index r = 0; r < E.rows(); ++r) {
    const Vector ours = in_state_order(ladder, ladder.row(ladder.levels(), static_cast<int>(r)));
    EXPECT_LE((ours - W.row(r).transpose()).norm(), relative * W.row(r).norm()) << "tau = " << tau << " row " << r;
  }
}

struct Built {
  GammaLadder dense, blocked;
};

// The same ladder twice: without a structure (dense) and with the order from A's zeros.
Built build_both(const Matrix& A, const Controller::RowMajorMatrix& E, double tau) {
  const int n = static_cast<int>(A.rows()), rows = static_cast<int>(E.rows());
  const Controller::RowMajorMatrix a_rows = A;
  const int s = GammaLadder::halvings(a_rows.data(), n, tau);
  Built built{GammaLadder(n, rows), GammaLadder(n, rows)};
  std::vector<int> order;
  const int coupled = GammaLadder::downstream_order(a_rows.data(), n, order);
  built.blocked.set_structure(order, coupled);
  built.dense.build(a_rows.data(), E.data(), std::ldexp(tau, -s), s);
  built.blocked.build(a_rows.data(), E.data(), std::ldexp(tau, -s), s);
  return built;
}

// A plant-like A for n states: rows of the coupled states read only coupled states (and every
// coupled state is read by some coupled one), downstream rows read anything but themselves
// and the downstream states after them (a nilpotent A_DD, as positions integrating velocities).
Matrix structured_a(int n, const std::vector<int>& downstream) {
  std::vector<char> is_downstream(n, 0);
  for (int d : downstream) is_downstream[d] = 1;
  Matrix A(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const bool zero = (!is_downstream[i] && is_downstream[j]) || (is_downstream[i] && is_downstream[j] && j >= i);
      A(i, j) = zero ? 0.0 : 0.3 * std::sin(1.0 + 5.0 * i + 3.0 * j) - (i == j ? 0.5 : 0.0);
    }
  return A;
}

}  // namespace

TEST(Gamma, TheAuvsDownstreamStatesArePositionsAndHeading) {
  // x, y, z read by no state, then psi read only by x and y: the coupled 8 first.
  const std::vector<int> expected = {NpsAuv::kU, NpsAuv::kV, NpsAuv::kW, NpsAuv::kP, NpsAuv::kQ, NpsAuv::kR,
                                     NpsAuv::kPhi, NpsAuv::kTheta, NpsAuv::kX, NpsAuv::kY, NpsAuv::kZ, NpsAuv::kPsi};
  std::vector<int> order;
  EXPECT_EQ(GammaLadder::downstream_order(NpsAuv().dependency_pattern(), order), 8);
  EXPECT_EQ(order, expected);
  // In a current the heading enters the forces: only the positions are downstream.
  EXPECT_EQ(GammaLadder::downstream_order(NpsAuv(NpsAuv::Variant::Toolbox, 0.3, 1.0, 0.0).dependency_pattern(), order), 9);
  EXPECT_EQ(std::vector<int>(order.begin() + 9, order.end()), (std::vector<int>{NpsAuv::kX, NpsAuv::kY, NpsAuv::kZ}));
  // Every state feeds back: none downstream, the order unchanged.
  DependencyPattern full = DependencyPattern::Constant(3, 4, true);
  EXPECT_EQ(GammaLadder::downstream_order(full, order), 3);
  EXPECT_EQ(order, (std::vector<int>{0, 1, 2}));
}

TEST(Gamma, TheBlockTriangularLadderEqualsTheDenseOneAndTheExponential) {
  // The AUV's own A at the operating points (the 12/8 kernels), rows as the controller holds
  // them (unit rows of u, psi, z, theta) and a full row, up to the longest cap.
  const NpsAuv plant;
  Controller::RowMajorMatrix E = Controller::RowMajorMatrix::Zero(5, 12);
  E(0, NpsAuv::kU) = 1.0;
  E(1, NpsAuv::kPsi) = 1.0;
  E(2, NpsAuv::kZ) = 1.0;
  E(3, NpsAuv::kTheta) = 1.0;
  for (int c = 0; c < 12; ++c) E(4, c) = std::cos(0.3 + c);
  for (const auto& point : operating_points()) {
    const Matrix A = plant.jacobian(point.x, point.u).leftCols(12);
    for (double tau : {1e-3, 1.8, 60.0, Horizon::kLongestCap}) {
      const Built built = build_both(A, E, tau);
      ASSERT_TRUE(built.blocked.blocked()) << "u = " << point.x[0];
      EXPECT_EQ(built.blocked.coupled(), 8);
      EXPECT_FALSE(built.dense.blocked());
      expect_same_ladder(built.blocked, built.dense, 5, 12, 1e-13);
      expect_exponential(built.blocked, A, E, 1e-10);
    }
  }
}

TEST(Gamma, TheBlockTriangularLadderForAnyNumberOfStates) {
  // The plain block products (n != 12): 7 states of which 3 downstream, interleaved.
  const Matrix A = structured_a(7, {1, 4, 6});
  std::vector<int> order;
  const Controller::RowMajorMatrix a_rows = A;
  ASSERT_EQ(GammaLadder::downstream_order(a_rows.data(), 7, order), 4);
  EXPECT_EQ(order, (std::vector<int>{0, 2, 3, 5, 1, 4, 6}));
  Controller::RowMajorMatrix E = Controller::RowMajorMatrix::Zero(3, 7);
  E(0, 1) = 1.0;
  E(1, 3) = 1.0;
  for (int c = 0; c < 7; ++c) E(2, c) = std::sin(0.7 * c + 0.1);
  for (double tau : {0.01, 2.0, 50.0}) {
    const Built built = build_both(A, E, tau);
    ASSERT_TRUE(built.blocked.blocked());
    expect_same_ladder(built.blocked, built.dense, 3, 7, 1e-13);
    expect_exponential(built.blocked, A, E, 1e-10);
  }
  // A_DD need not be nilpotent for the products: a structure set by hand with a full A_DD.
  Matrix full_dd = A;
  for (int i : {1, 4, 6})
    for (int j : {1, 4, 6}) full_dd(i, j) = 0.2 * std::cos(i - 2.0 * j) - (i == j ? 0.3 : 0.0);
  const Controller::RowMajorMatrix full_rows = full_dd;
  GammaLadder dense(7, 3), blocked(7, 3);
  blocked.set_structure(order, 4);
  const int s = GammaLadder::halvings(full_rows.data(), 7, 20.0);
  dense.build(full_rows.data(), E.data(), std::ldexp(20.0, -s), s);
  blocked.build(full_rows.data(), E.data(), std::ldexp(20.0, -s), s);
  ASSERT_TRUE(blocked.blocked());
  expect_same_ladder(blocked, dense, 3, 7, 1e-13);
  expect_exponential(blocked, full_dd, E, 1e-10);
}

TEST(Gamma, APatternWithoutDownstreamStatesOrABrokenZeroBlockBuildsDense) {
  // Every state feeds back: no structure, the dense products, bit for bit.
  Matrix A(12, 12);
  for (int i = 0; i < 12; ++i)
    for (int j = 0; j < 12; ++j) A(i, j) = 0.25 * std::sin(1.0 + 7.0 * i + 3.0 * j) - (i == j ? 0.4 : 0.0);
  Controller::RowMajorMatrix E = Controller::RowMajorMatrix::Zero(2, 12);
  E(0, 3) = 1.0;
  E(1, 8) = 1.0;
  Built built = build_both(A, E, 30.0);
  EXPECT_EQ(built.blocked.coupled(), 12);
  EXPECT_FALSE(built.blocked.blocked());
  EXPECT_FALSE(built.blocked.reordered());
  expect_same_ladder(built.blocked, built.dense, 2, 12, 0.0);
  expect_exponential(built.blocked, A, E, 1e-10);
  // A structure that A does not have (an entry in the block [C, D]): that build is dense.
  const Matrix structured = structured_a(12, {6, 7, 8, 11});
  const Controller::RowMajorMatrix a_rows = structured;
  std::vector<int> order;
  ASSERT_EQ(GammaLadder::downstream_order(a_rows.data(), 12, order), 8);
  Controller::RowMajorMatrix broken = a_rows;
  broken(2, 7) = 1e-3;
  GammaLadder ladder(12, 2), reference(12, 2);
  ladder.set_structure(order, 8);
  const int s = GammaLadder::halvings(broken.data(), 12, 30.0);
  ladder.build(broken.data(), E.data(), std::ldexp(30.0, -s), s);
  reference.build(broken.data(), E.data(), std::ldexp(30.0, -s), s);
  EXPECT_FALSE(ladder.blocked());
  EXPECT_TRUE(ladder.reordered());
  expect_same_ladder(ladder, reference, 2, 12, 1e-13);
  expect_exponential(ladder, broken, E, 1e-10);
  // 12 states of which 9 coupled (the AUV in a current): no 12/9 kernels, so the dense
  // four-wide products in the states' order, bit for bit those of a ladder without structure.
  const Controller::RowMajorMatrix nine = structured_a(12, {6, 7, 8});
  std::vector<int> nine_order;
  ASSERT_EQ(GammaLadder::downstream_order(nine.data(), 12, nine_order), 9);
  GammaLadder split(12, 2), plain(12, 2);
  split.set_structure(nine_order, 9);
  EXPECT_FALSE(split.reordered());
  EXPECT_EQ(split.coupled(), 12);
  split.build(nine.data(), E.data(), std::ldexp(30.0, -s), s);
  plain.build(nine.data(), E.data(), std::ldexp(30.0, -s), s);
  expect_same_ladder(split, plain, 2, 12, 0.0);
  // The same ladder then meets the structured A: blocked again.
  ladder.build(a_rows.data(), E.data(), std::ldexp(30.0, -s), s);
  EXPECT_TRUE(ladder.blocked());
  expect_exponential(ladder, structured, E, 1e-10);
}

TEST(Gamma, ARebuildFromTheSameInputsIsTheLadderItHolds) {
  const NpsAuv plant;
  const auto points = operating_points();
  const Controller::RowMajorMatrix a1 = plant.jacobian(points[5].x, points[5].u).leftCols(12);
  const Controller::RowMajorMatrix a2 = plant.jacobian(points[6].x, points[6].u).leftCols(12);
  Controller::RowMajorMatrix E = Controller::RowMajorMatrix::Zero(2, 12);
  E(0, NpsAuv::kZ) = 1.0;
  E(1, NpsAuv::kPsi) = 1.0;
  std::vector<int> order;
  const int coupled = GammaLadder::downstream_order(NpsAuv().dependency_pattern(), order);
  const double h = 0.01;
  auto fresh = [&](const Controller::RowMajorMatrix& a, const Controller::RowMajorMatrix& e) {
    GammaLadder ladder(12, 2);
    ladder.set_structure(order, coupled);
    ladder.build(a.data(), e.data(), h, 12);
    return ladder;
  };
  GammaLadder ladder(12, 2);
  ladder.set_structure(order, coupled);
  ladder.build(a1.data(), E.data(), h, 12);
  ladder.build(a1.data(), E.data(), h, 12);
  EXPECT_EQ(ladder.builds(), 2);
  EXPECT_EQ(ladder.reuses(), 1);
  expect_same_ladder(ladder, fresh(a1, E), 2, 12, 0.0);
  // Another A, other rows, another step or depth: built anew, nothing left of the last.
  ladder.build(a2.data(), E.data(), h, 12);
  EXPECT_EQ(ladder.reuses(), 1);
  expect_same_ladder(ladder, fresh(a2, E), 2, 12, 0.0);
  Controller::RowMajorMatrix other = E;
  other(1, NpsAuv::kU) = 0.5;
  ladder.build(a2.data(), other.data(), h, 12);
  EXPECT_EQ(ladder.reuses(), 1);
  expect_same_ladder(ladder, fresh(a2, other), 2, 12, 0.0);
  ladder.build(a2.data(), other.data(), h, 11);
  EXPECT_EQ(ladder.reuses(), 1);
  EXPECT_EQ(ladder.levels(), 11);
  ladder.build(a2.data(), other.data(), 2.0 * h, 11);
  EXPECT_EQ(ladder.reuses(), 1);
  EXPECT_EQ(ladder.step(), 2.0 * h);
}
