// The slope rule (boundary layer) and the predicted gradient, on values worked out by hand.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>

#include "controllers/odc/odc_controller.hpp"
#include "plants/basic.hpp"

using namespace qsscontrol;

TEST(SlopeRule, ZeroCurvatureIsThePapersBangBang) {
  // Eq. (17): the lower bound when c > 0, the upper when c < 0, nothing when c = 0.
  EXPECT_EQ(objective_directed_slope(1e-9, -0.4, 0.3, 0.0), -0.4);
  EXPECT_EQ(objective_directed_slope(-1e-9, -0.4, 0.3, 0.0), 0.3);
  EXPECT_EQ(objective_directed_slope(0.0, -0.4, 0.3, 0.0), 0.0);
}

TEST(SlopeRule, InsideTheLayerTheSlopeIsProportionalToC) {
  // Minimiser of c s + (k/2) s^2 is -c/k: c = 0.02, k = 0.1 gives -0.2, inside [-0.4, 0.4].
  EXPECT_DOUBLE_EQ(objective_directed_slope(0.02, -0.4, 0.4, 0.1), -0.2);
  EXPECT_DOUBLE_EQ(objective_directed_slope(-0.03, -0.4, 0.4, 0.1), 0.3);
  EXPECT_EQ(objective_directed_slope(0.0, -0.4, 0.4, 0.1), 0.0);
}

TEST(SlopeRule, OutsideTheLayerTheRateBoundHolds) {
  // |c| / k = 0.5 and 1.0 exceed the rate 0.4: the slope stops at the bound, as in eq. (17).
  EXPECT_EQ(objective_directed_slope(0.05, -0.4, 0.4, 0.1), -0.4);
  EXPECT_EQ(objective_directed_slope(-0.1, -0.4, 0.4, 0.1), 0.4);
}

TEST(SlopeRule, SaturationBoundsNarrowTheSlopeOnTheirSide) {
  // An input 0.01 below its upper limit with tau = 0.5 may rise at 0.02 at most.
  EXPECT_EQ(objective_directed_slope(-0.03, -0.4, 0.02, 0.1), 0.02);
  // The other side keeps its full proportional value.
  EXPECT_DOUBLE_EQ(objective_directed_slope(0.03, -0.4, 0.02, 0.1), -0.3);
  // At the limit the bound is 0: the input stays there, whatever c asks.
  EXPECT_EQ(objective_directed_slope(-5.0, -0.4, 0.0, 0.1), 0.0);
}

namespace {
// x1' = x2, x2' = u1 + u2 with the objective v = (x1 - 1)^2 served by both inputs.
struct TwoInputs {
  Executor executor;
  std::unique_ptr<Qss2> qss;
  std::unique_ptr<OdcController> controller;
  TwoInputs(const Matrix& P, Eigen::Vector2d u0, double boundary_layer, ControllerConfig::Gradient gradient,
            double x2 = 0.0) {
    Matrix A(2, 2), B(2, 2);
    A << 0, 1, 0, 0;
    B << 0, 0, 1, 1;
    Qss2Options options;
    options.dq_rel = Vector::Zero(2);
    options.dq_min = Vector::Constant(2, 1e-3);
    qss = std::make_unique<Qss2>(std::make_shared<LinearPlant>(A, B), executor, Eigen::Vector2d(0.0, x2), u0, options);
    ControllerConfig config;
    config.objectives = {std::make_shared<QuadraticObjective>("position", std::vector<int>{0}, std::vector<double>{1.0},
                                                              std::vector<double>{1.0})};
    config.actuator_sets = {{0, 1}};
    config.rate_limit = Vector::Constant(2, 2.0);
    config.lower = Vector::Constant(2, -1.0);
    config.upper = Vector::Constant(2, 1.0);
    config.P = P;
    config.u_f = Vector::Zero(2);
    config.horizon.policy = Horizon::Policy::Fixed;
    config.horizon.length = 0.5;
    config.boundary_layer = boundary_layer;
    config.gradient = gradient;
    controller = std::make_unique<OdcController>(*qss, config);
  }
};
}  // namespace

TEST(SlopeRule, ControllerUsesTheLayerWidthOfThePenaltyCurvature) {
  // x = (0, 0), u = (0.3, -0.1), tau = 0.5, P = diag(0.5, 2): Gamma = [tau^2/2; tau] per input,
  // E = (-2, 0), c_i = -tau^2 + tau u_i P_ii: c = (-0.25 + 0.075, -0.25 - 0.1) = (-0.175, -0.35).
  // Curvature b tau^2 P_ii with b = 2: (0.25, 1.0); slopes -c / k = (0.7, 0.35), inside the
  // rate 2 and the saturation bounds (1 - u)/tau = (1.4, 2.2).
  Matrix P = Matrix::Zero(2, 2);
  P(0, 0) = 0.5;
  P(1, 1) = 2.0;
  TwoInputs plant(P, Eigen::Vector2d(0.3, -0.1), 2.0, ControllerConfig::Gradient::Current);
  plant.controller->solve(0.0);
  const Vector& c = plant.controller->last_c()[0];
  EXPECT_NEAR(c[0], -0.175, 1e-12);
  EXPECT_NEAR(c[1], -0.35, 1e-12);
  EXPECT_NEAR(plant.qss->input_slope(0), 0.7, 1e-12);
  EXPECT_NEAR(plant.qss->input_slope(1), 0.35, 1e-12);
}

TEST(SlopeRule, FullPenaltyUsesTheGershgorinBoundOfItsCurvature) {
  // P = [[0.5, 0.2], [0.2, 2]]: c_i = -tau^2 + tau sum_b u_b P_bi:
  //   c_0 = -0.25 + 0.5 (0.3 * 0.5 - 0.1 * 0.2) = -0.185, c_1 = -0.25 + 0.5 (0.3 * 0.2 - 0.1 * 2) = -0.32.
  // Curvature b tau^2 (|P_0i| + |P_1i|) with b = 1: (0.7 * 0.25, 2.2 * 0.25) = (0.175, 0.55).
  Matrix P(2, 2);
  P << 0.5, 0.2, 0.2, 2.0;
  TwoInputs plant(P, Eigen::Vector2d(0.3, -0.1), 1.0, ControllerConfig::Gradient::Current);
  plant.controller->solve(0.0);
  const Vector& c = plant.controller->last_c()[0];
  EXPECT_NEAR(c[0], -0.185, 1e-12);
  EXPECT_NEAR(c[1], -0.32, 1e-12);
  // -c_0 / 0.175 = 1.057 and -c_1 / 0.55 = 0.582 lie inside the rate 2 and the saturation
  // bounds (1 - u)/tau = (1.4, 2.2).
  EXPECT_NEAR(plant.qss->input_slope(0), 0.185 / 0.175, 1e-12);
  EXPECT_NEAR(plant.qss->input_slope(1), 0.32 / 0.55, 1e-12);
}

TEST(SlopeRule, ControllerClipsAtTheSaturationBoundOutsideTheLayer) {
  // u0 = 0.9: the upper bound is (1 - 0.9)/0.5 = 0.2. With b = 0.1, P = diag(0.5, 2):
  // c_0 = -0.25 + 0.5 * 0.9 * 0.5 = -0.025, k_0 = 0.1 * 0.25 * 0.5 = 0.0125, -c/k = 2 > 0.2: 0.2.
  Matrix P = Matrix::Zero(2, 2);
  P(0, 0) = 0.5;
  P(1, 1) = 2.0;
  TwoInputs plant(P, Eigen::Vector2d(0.9, -0.5), 0.1, ControllerConfig::Gradient::Current);
  plant.controller->solve(0.0);
  EXPECT_NEAR(plant.controller->last_c()[0][0], -0.025, 1e-12);
  EXPECT_NEAR(plant.qss->input_slope(0), 0.2, 1e-12);
  // Input 1 at -0.5: c_1 = -0.25 + 0.5 (-0.5) 2 = -0.75, k_1 = 0.1 * 0.25 * 2 = 0.05,
  // -c/k = 15: the rate bound 2 (the saturation bound is (1 + 0.5)/0.5 = 3).
  EXPECT_NEAR(plant.controller->last_c()[0][1], -0.75, 1e-12);
  EXPECT_NEAR(plant.qss->input_slope(1), 2.0, 1e-12);
}

TEST(SlopeRule, PredictedGradientIsTakenWhereTheFreeResponseIsAfterTau) {
  // x = (0, 0.4), u = (0.3, -0.1): x' = (0.4, 0.2) and x'' = (0.2, 0) (A x' with A = [[0,1],[0,0]]),
  // so after tau = 0.5 the free response is at x1 = 0.4 * 0.5 + 0.2 * 0.25 / 2 = 0.225.
  // E = (2 (0.225 - 1), 0) = (-1.55, 0); c_0 = -1.55 tau^2 / 2 + tau 0.3 * 0.5 = -0.19375 + 0.075.
  Matrix P = Matrix::Zero(2, 2);
  P(0, 0) = 0.5;
  P(1, 1) = 2.0;
  TwoInputs plant(P, Eigen::Vector2d(0.3, -0.1), 0.0, ControllerConfig::Gradient::Predicted, 0.4);
  plant.controller->solve(0.0);
  EXPECT_NEAR(plant.controller->last_c()[0][0], -0.19375 + 0.075, 1e-12);
  // Bang-bang (b = 0) on c < 0: the upper bound min(2, (1 - 0.3) / 0.5) = 1.4.
  EXPECT_NEAR(plant.qss->input_slope(0), 1.4, 1e-12);
}

TEST(FreeResponse, DecayMatchesTheClosedForm) {
  // A = diag(a): integral_0^T e^{a s} ds v = (e^{a T} - 1) / a v, over horizons that need
  // several pieces (|A| T up to 150).
  for (double T : {1e-3, 0.5, 1.8, 20.0, 60.0}) {
    Matrix A = Matrix::Zero(3, 3);
    A.diagonal() << -2.5, -0.1, 0.3;
    Vector v(3);
    v << 1.0, -2.0, 0.5;
    const Vector d = gamma_exact(A, v, T);
    for (int i = 0; i < 3; ++i) {
      const double a = A(i, i);
      const double exact = std::expm1(a * T) / a * v[i];
      // 1e-12: 11 doublings to |A| T = 150 (the requirement is 1e-10 of the exact Gamma).
      EXPECT_NEAR(d[i], exact, 1e-12 * std::max(1.0, std::abs(exact))) << "T = " << T << ", i = " << i;
    }
  }
}

TEST(FreeResponse, RotationMatchesTheClosedForm) {
  // A = [[0, w], [-w, 0]]: integral_0^T e^{A s} ds = [[sin wT, 1 - cos wT], [cos wT - 1, sin wT]] / w.
  const double w = 2.0;
  Matrix A(2, 2);
  A << 0, w, -w, 0;
  Vector v(2);
  v << 0.7, -0.3;
  for (double T : {0.1, 1.8, 30.0}) {
    const Vector d = gamma_exact(A, v, T);
    const double s = std::sin(w * T) / w, c = (1.0 - std::cos(w * T)) / w;
    EXPECT_NEAR(d[0], s * v[0] + c * v[1], 1e-12) << T;
    EXPECT_NEAR(d[1], -c * v[0] + s * v[1], 1e-12) << T;
  }
}

TEST(FreeResponse, ZeroMatrixMovesAtTheInitialRate) {
  Vector v(2);
  v << 0.25, -4.0;
  const Vector d = gamma_exact(Matrix::Zero(2, 2), v, 3.0);
  EXPECT_DOUBLE_EQ(d[0], 0.75);
  EXPECT_DOUBLE_EQ(d[1], -12.0);
}

TEST(SlopeRule, BadSettingsAreRejected) {
  Matrix P = Matrix::Identity(2, 2);
  EXPECT_THROW(TwoInputs(P, Eigen::Vector2d(0.0, 0.0), -0.1, ControllerConfig::Gradient::Current),
               std::invalid_argument);
  EXPECT_THROW(TwoInputs(P, Eigen::Vector2d(0.0, 0.0), std::nan(""), ControllerConfig::Gradient::Current),
               std::invalid_argument);
  EXPECT_THROW(gradient_point("later"), std::invalid_argument);
  EXPECT_EQ(gradient_point(gradient_point_name(ControllerConfig::Gradient::Predicted)),
            ControllerConfig::Gradient::Predicted);
}

TEST(FreeResponse, BadInputIsRejected) {
  const Vector v = Vector::Ones(2);
  EXPECT_THROW(gamma_exact(Matrix::Zero(2, 2), v, -1.0), std::invalid_argument);
  EXPECT_THROW(gamma_exact(Matrix::Zero(2, 2), v, 0.0), std::invalid_argument);
  EXPECT_THROW(gamma_exact(Matrix::Zero(2, 2), v, std::nan("")), std::invalid_argument);
  EXPECT_THROW(gamma_exact(Matrix::Zero(3, 3), v, 1.0), std::invalid_argument);
  Matrix A = Matrix::Zero(2, 2);
  A(0, 1) = std::nan("");
  EXPECT_THROW(gamma_exact(A, v, 1.0), std::invalid_argument);
}

namespace {
// x1' = x2, x2' = u1 + 0.25 u2, safe while x1 <= 0.5.
class GuardedDoubleIntegrator final : public Plant {
 public:
  int n_states() const override { return 2; }
  int n_inputs() const override { return 2; }
  std::string name() const override { return "GuardedDoubleIntegrator"; }
  void derivatives(const double* x, const double* u, double* xdot) const override {
    xdot[0] = x[1];
    xdot[1] = u[0] + 0.25 * u[1];
  }
  bool has_jacobian() const override { return true; }
  void jacobian_column(const double*, const double*, int k, double* column) const override {
    column[0] = k == 1 ? 1.0 : 0.0;
    column[1] = k == 2 ? 1.0 : (k == 3 ? 0.25 : 0.0);
  }
  std::vector<EnvelopeRule> safe_envelope() const override {
    return {{0, -std::numeric_limits<double>::infinity(), 0.5, "x1 <= 0.5"}};
  }
};

struct GuardedLoop {
  Executor executor;
  std::unique_ptr<Qss2> qss;
  std::unique_ptr<OdcController> controller;
  GuardedLoop(double x2, bool guard) {
    Qss2Options options;
    options.dq_rel = Vector::Zero(2);
    options.dq_min = Vector::Constant(2, 1e-3);
    qss = std::make_unique<Qss2>(std::make_shared<GuardedDoubleIntegrator>(), executor, Eigen::Vector2d(0.4, x2),
                                 Eigen::Vector2d(0.0, 0.0), options);
    ControllerConfig config;
    config.objectives = {std::make_shared<QuadraticObjective>("position", std::vector<int>{0}, std::vector<double>{1.0},
                                                              std::vector<double>{1.0})};
    config.actuator_sets = {{0, 1}};
    config.rate_limit = Vector::Constant(2, 2.0);
    config.lower = Vector::Constant(2, -1.0);
    config.upper = Vector::Constant(2, 1.0);
    config.P = Matrix::Identity(2, 2);
    config.u_f = Vector::Zero(2);
    config.horizon.policy = Horizon::Policy::Fixed;
    config.horizon.length = 0.5;
    config.envelope_guard = guard;
    controller = std::make_unique<OdcController>(*qss, config);
  }
};
}  // namespace

TEST(EnvelopeGuard, TheDominantInputTurnsBackWhenThePredictionLeavesTheEnvelope) {
  // x = (0.4, 0.4), u = 0, tau = 0.5: the free response reaches x1 = 0.4 + 0.4 * 0.5 = 0.6 > 0.5.
  // Held effects on x1: W(tau) b = tau^2 / 2 (1, 0.25) = (0.125, 0.03125). The objective
  // (x1 - 1)^2 asks both up (c = -1.2 * 0.125 < 0 and -1.2 * 0.03125 < 0, bang-bang: +2);
  // the guard turns input 0 (the largest effect) to its lower bound -2; input 1, with less
  // than half that effect, keeps the objective's slope.
  GuardedLoop guarded(0.4, true);
  guarded.controller->solve(0.0);
  EXPECT_EQ(guarded.qss->input_slope(0), -2.0);
  EXPECT_EQ(guarded.qss->input_slope(1), 2.0);
  GuardedLoop free(0.4, false);
  free.controller->solve(0.0);
  EXPECT_EQ(free.qss->input_slope(0), 2.0);
  EXPECT_EQ(free.qss->input_slope(1), 2.0);
}

TEST(EnvelopeGuard, APredictionInsideTheEnvelopeLeavesTheSlopesAlone) {
  // x2 = 0.1: the free response reaches 0.45 <= 0.5, so the objective's slopes stand.
  GuardedLoop guarded(0.1, true);
  guarded.controller->solve(0.0);
  EXPECT_EQ(guarded.qss->input_slope(0), 2.0);
  EXPECT_EQ(guarded.qss->input_slope(1), 2.0);
}
