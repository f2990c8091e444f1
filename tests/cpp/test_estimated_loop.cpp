// The truth's right-hand side (PerturbedPlant, cpp/estimation/estimated_loop.hpp): no
// perturbation is the registered plant bit for bit; the damping scale leaves a state without
// relative sway, heave or rates alone; a ballast weight adds M^-1 [F; r x F] with F the weight
// in body axes; an input bias is the plant at the shifted input.
#include <gtest/gtest.h>

#include <cmath>

#include "estimation/estimated_loop.hpp"
#include "plants/npsauv.hpp"

using namespace qsscontrol;
using namespace qsscontrol::estimation;

namespace {

using X = NpsAuv::StateVector;
using U = NpsAuv::InputVector;

X moving_state() {
  X x;
  x << 1.2, 0.05, -0.03, 0.01, -0.02, 0.015, 3.0, -2.0, 12.0, 0.04, -0.08, 0.7;
  return x;
}

U some_inputs() {
  U u;
  u << 0.05, -0.1, 0.0, 0.02, -0.02, 800.0;
  return u;
}

X f_of(const PerturbedPlant& p, const X& x, const U& u) {
  X out;
  p.derivatives(x.data(), u.data(), out.data());
  return out;
}

X f_of(const NpsAuv& p, const X& x, const U& u) {
  X out;
  p.derivatives(x.data(), u.data(), out.data());
  return out;
}

}  // namespace

TEST(PerturbedPlant, NoPerturbationIsThePlantBitForBit) {
  const PerturbedPlant truth(PlantConfig{}, TruthConfig{});
  const X x = moving_state();
  const U u = some_inputs();
  EXPECT_EQ(f_of(truth, x, u), f_of(NpsAuv(), x, u));
}

TEST(PerturbedPlant, DampingScaleActsOnlyThroughSwayHeaveAndRates) {
  TruthConfig config;
  config.damping_scale = 1.2;
  const PerturbedPlant truth(PlantConfig{}, config);
  X x = moving_state();
  const U u = some_inputs();
  // Moving: the accelerations differ, the kinematics (rows 6..11) do not.
  const X moving = f_of(truth, x, u), plain = f_of(NpsAuv(), x, u);
  EXPECT_GT((moving.head<6>() - plain.head<6>()).norm(), 1e-6);
  EXPECT_EQ(moving.tail<6>(), plain.tail<6>());
  // No relative sway, heave or rates (no current): nothing to scale, exactly.
  x[NpsAuv::kV] = x[NpsAuv::kW] = x[NpsAuv::kP] = x[NpsAuv::kQ] = x[NpsAuv::kR] = 0.0;
  EXPECT_EQ(f_of(truth, x, u), f_of(NpsAuv(), x, u));
}

TEST(PerturbedPlant, BallastAddsItsWeightAndMomentThroughTheMassMatrix) {
  TruthConfig config;
  config.ballast = 50.0;                                   // N
  config.ballast_position = Eigen::Vector3d(0.5, 0.0, 0.1);  // m, forward and below the origin
  const PerturbedPlant truth(PlantConfig{}, config);
  X x = moving_state();
  x[NpsAuv::kPhi] = x[NpsAuv::kTheta] = 0.0;  // level: the weight is along body z
  const U u = some_inputs();
  const X delta = f_of(truth, x, u) - f_of(NpsAuv(), x, u);
  // F = [0, 0, 50]; r x F = [0 * 50 - 0.1 * 0, 0.1 * 0 - 0.5 * 50, 0] = [0, -25, 0].
  Eigen::Matrix<double, 6, 1> tau;
  tau << 0.0, 0.0, 50.0, 0.0, -25.0, 0.0;
  const Eigen::Matrix<double, 6, 1> expected = NpsAuv::inverse_mass_matrix() * tau;
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(delta[i], expected[i], 1e-12 * (1.0 + std::abs(expected[i]))) << i;
  for (int i = 6; i < 12; ++i) EXPECT_EQ(delta[i], 0.0);
}

TEST(PerturbedPlant, InputBiasIsThePlantAtTheShiftedInput) {
  TruthConfig config;
  config.input_bias["delta_s"] = 0.02;
  const PerturbedPlant truth(PlantConfig{}, config);
  const X x = moving_state();
  U u = some_inputs();
  const X biased = f_of(truth, x, u);
  u[NpsAuv::kSternPlanes] += 0.02;
  EXPECT_EQ(biased, f_of(NpsAuv(), x, u));
}

TEST(PerturbedPlant, ErrorsNameTheKey) {
  TruthConfig config;
  config.input_bias["rudder"] = 0.1;
  try {
    const PerturbedPlant truth(PlantConfig{}, config);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("truth.input_bias.rudder"), std::string::npos) << e.what();
  }
  config.input_bias.clear();
  config.damping_scale = 0.0;
  try {
    const PerturbedPlant truth(PlantConfig{}, config);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("truth.damping_scale"), std::string::npos) << e.what();
  }
}
