// The baseline laws against their formulas written out by hand (SIMremus100.m's heading law
// reduced to its PID form, the pitch PID, the sliding-mode control law), anti-windup and the
// configuration errors.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

#include "controllers/pid_autopilot.hpp"
#include "controllers/smc_autopilot.hpp"

using namespace qsscontrol::baselines;

namespace {

constexpr double kPi = 3.14159265358979323846;

std::array<double, 12> level(double u, double z, double psi) {
  std::array<double, 12> x{};
  x[0] = u;
  x[8] = z;
  x[11] = psi;
  return x;
}

template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(Baselines, SsaWrapsToMinusPiPi) {
  EXPECT_DOUBLE_EQ(ssa(0.3), 0.3);
  EXPECT_DOUBLE_EQ(ssa(kPi), -kPi);
  EXPECT_DOUBLE_EQ(ssa(-kPi), -kPi);
  EXPECT_NEAR(ssa(1.5 * kPi), -0.5 * kPi, 1e-15);
  EXPECT_NEAR(ssa(-7.0), -7.0 + 2 * kPi, 1e-15);
}

// SIMremus100's heading law with K_sigma = 0, T = 1, K = 0.25, lambda = 0.1, K_d = 0.5 is
// delta_r = 4 (a_d + r_d) - 2.8 e_r - 1.24 e - 0.06 int e (expanding integralSMCheading).
TEST(Baselines, PidHeadingLawIsTheToolboxPidForm) {
  PidAutopilot law(PidAutopilotConfig::simremus100());
  const double h = 0.05, psi0 = 0.3;
  auto x = level(1.5, 10.0, psi0);
  law.reset(x.data());
  law.set_references(10.0, 0.0);
  x[11] = 0.35;
  x[5] = 0.01;
  std::array<double, 3> u{};
  law.step(0.0, x.data(), u.data());
  // Step 0: psi_d = psi0, r_d = a_d = 0, no integral yet.
  EXPECT_NEAR(u[0], -2.8 * 0.01 - 1.24 * 0.05, 1e-15);
  // The reference model moved: psi_d = psi0 (h r_d = 0), r_d = 0, a_d = h jerk with
  // jerk = -w^3 (psi0 - 0) for w = 0.1.
  const double a_d = h * (-1e-3 * psi0);
  EXPECT_NEAR(law.heading_reference(), psi0, 1e-15);
  EXPECT_NEAR(law.yaw_acceleration_reference(), a_d, 1e-15);
  law.step(h, x.data(), u.data());
  EXPECT_NEAR(u[0], 4 * a_d - 2.8 * 0.01 - 1.24 * 0.05 - 0.06 * (h * 0.05), 1e-14);
}

TEST(Baselines, PidPitchLawAndStepZeroOutputs) {
  const PidAutopilotConfig c = PidAutopilotConfig::simremus100();
  PidAutopilot law(c);
  auto x = level(1.0, 0.0, 0.0);
  law.reset(x.data());
  law.set_references(10.0, 0.0);
  x[10] = 0.02;
  x[4] = 0.01;
  std::array<double, 3> u{};
  law.step(0.0, x.data(), u.data());
  // theta_d = 0 at step 0; the plant gets minus the PID output. ssa goes through theta + pi,
  // which rounds theta to 4e-16 absolute: Kp times that is the tolerance.
  EXPECT_NEAR(u[1], -(-c.pitch_kp * 0.02 - c.pitch_kd * 0.01), 1e-14);
  EXPECT_DOUBLE_EQ(u[2], 1000.1);  // the ramp moves before the first use
  EXPECT_DOUBLE_EQ(law.depth_command(), 0.0);  // the low pass lags one step
}

// With the pitch plane saturated, the toolbox's integrator winds up; conditional integration
// holds it. After the saturated phase the two laws differ exactly by -ki times the wound-up
// integral, which the hand sum gives.
TEST(Baselines, PidAntiWindupHoldsThePitchIntegral) {
  PidAutopilotConfig c = PidAutopilotConfig::simremus100();
  c.depth_gradient_gain = 0.0;  // theta_d stays 0: a pure pitch loop
  PidAutopilotConfig held = c;
  held.anti_windup = true;
  PidAutopilot free_law(c), aw_law(held);
  auto x = level(1.0, 0.0, 0.0);
  free_law.reset(x.data());
  aw_law.reset(x.data());
  std::array<double, 3> u_free{}, u_aw{};
  x[10] = 0.5;  // 0.5 rad pitch error: |Kp e| = 2.5 > 0.35 rad, saturated
  const int steps = 10;
  for (int k = 0; k < steps; ++k) {
    free_law.step(k * c.period, x.data(), u_free.data());
    aw_law.step(k * c.period, x.data(), u_aw.data());
    EXPECT_DOUBLE_EQ(u_free[1], c.stern_limit);
    EXPECT_DOUBLE_EQ(u_aw[1], c.stern_limit);
  }
  x[10] = 0.01;  // back inside the linear range
  free_law.step(steps * c.period, x.data(), u_free.data());
  aw_law.step(steps * c.period, x.data(), u_aw.data());
  const double integral = steps * c.period * 0.5;
  // 1e-14: the rounding of ssa (theta + pi, see above) times Kp and Ki.
  EXPECT_NEAR(u_aw[1], c.pitch_kp * 0.01, 1e-14);
  EXPECT_NEAR(u_free[1], c.pitch_kp * 0.01 + c.pitch_ki * integral, 1e-14);
  EXPECT_LT(u_free[1], c.stern_limit);
}

// The same for the heading integrator: with the reference model at rest (psi_ref = psi_d = 0)
// the law is delta_r = -1.24 e - 0.06 int e (the toolbox form above); a 0.5 rad heading error
// asks for -0.62 rad, beyond the rudder's 0.349 rad. Conditional integration holds int e there,
// the toolbox's law winds it up to 10 h 0.5; back at e = 0.01 the two differ by 0.06 times that.
TEST(Baselines, PidAntiWindupHoldsTheHeadingIntegral) {
  const PidAutopilotConfig c = PidAutopilotConfig::simremus100();
  PidAutopilotConfig held = c;
  held.anti_windup = true;
  PidAutopilot free_law(c), aw_law(held);
  auto x = level(1.5, 10.0, 0.0);
  free_law.reset(x.data());
  aw_law.reset(x.data());
  free_law.set_references(10.0, 0.0);
  aw_law.set_references(10.0, 0.0);
  std::array<double, 3> u_free{}, u_aw{};
  x[11] = 0.5;
  const int steps = 10;
  for (int k = 0; k < steps; ++k) {
    free_law.step(k * c.period, x.data(), u_free.data());
    aw_law.step(k * c.period, x.data(), u_aw.data());
    EXPECT_DOUBLE_EQ(u_free[0], -c.rudder_limit);
    EXPECT_DOUBLE_EQ(u_aw[0], -c.rudder_limit);
  }
  EXPECT_EQ(aw_law.heading_reference(), 0.0);  // the reference model stayed at rest
  x[11] = 0.01;
  free_law.step(steps * c.period, x.data(), u_free.data());
  aw_law.step(steps * c.period, x.data(), u_aw.data());
  const double integral = steps * c.period * 0.5;
  // 1e-14: the rounding of ssa (psi + pi) times 1.24.
  EXPECT_NEAR(u_aw[0], -1.24 * 0.01, 1e-14);
  EXPECT_NEAR(u_free[0], -1.24 * 0.01 - 0.06 * integral, 1e-14);
}

TEST(Baselines, PidSpeedLoopLandsOnTarget) {
  PidAutopilotConfig c;
  c.speed.initial = 1000.0;
  c.speed.feedforward = 1000.25;
  c.speed.rate_per_step = 0.1;
  PidAutopilot law(c);
  auto x = level(1.5, 0.0, 0.0);
  law.reset(x.data());
  std::array<double, 3> u{};
  for (int k = 0; k < 5; ++k) law.step(k * 0.05, x.data(), u.data());
  EXPECT_DOUBLE_EQ(u[2], 1000.25);
}

TEST(Baselines, PidConfigErrorsNameTheField) {
  PidAutopilotConfig c;
  c.indices.heading = 12;
  EXPECT_NE(error_of([&] { PidAutopilot law(c); }).find("indices.heading = 12"), std::string::npos);
  c = PidAutopilotConfig();
  c.pitch_ki = -1.0;
  EXPECT_NE(error_of([&] { PidAutopilot law(c); }).find("pitch_ki must be >= 0"), std::string::npos);
  c = PidAutopilotConfig();
  c.speed.rate_per_step = 0.0;
  EXPECT_NE(error_of([&] { PidAutopilot law(c); }).find("speed.rate_per_step must be > 0"), std::string::npos);
}

namespace {

SmcAutopilotConfig three_state_steering() {
  SmcAutopilotConfig c;
  c.steering.input = 0;
  c.steering.states = {1, 5, 11};
  c.steering.trim = {0.0, 0.0, 0.0};
  c.steering.k = {0.5, 2.0, 0.8};
  c.steering.s = {0.1, 0.9, 0.4};
  c.steering.wrap = {false, false, true};
  c.steering.reference_slot = 2;
  c.steering.s_dot_b = -0.2;
  c.steering.eta = 0.05;
  c.steering.phi = 0.1;
  c.propeller = -1;
  return c;
}

}  // namespace

TEST(Baselines, SmcLawIsLinearPartPlusBoundaryLayer) {
  SmcAutopilotConfig c = three_state_steering();
  SmcAutopilot law(c);
  auto x = level(1.5, 0.0, 0.2);
  x[1] = 0.01;
  x[5] = -0.02;
  law.set_references(0.0, 0.25);
  std::array<double, 3> u{9.0, 9.0, 9.0};
  law.step(0.0, x.data(), u.data());
  const double e[] = {0.01, -0.02, 0.2 - 0.25};
  const double sigma = 0.1 * e[0] + 0.9 * e[1] + 0.4 * e[2];
  const double expected = -(0.5 * e[0] + 2.0 * e[1] + 0.8 * e[2]) - (0.05 / -0.2) * std::tanh(sigma / 0.1);
  EXPECT_NEAR(law.steering_sigma(), sigma, 1e-16);
  EXPECT_NEAR(u[0], expected, 1e-15);
  EXPECT_EQ(u[1], 9.0);  // not driven
  EXPECT_EQ(u[2], 9.0);
}

TEST(Baselines, SmcWrapsAndClampsTheError) {
  SmcAutopilotConfig c = three_state_steering();
  c.steering.k = {0.0, 0.0, 0.1};
  c.steering.eta = 0.0;
  c.steering.error_limit = {0.0, 0.0, 0.5};
  SmcAutopilot law(c);
  auto x = level(1.5, 0.0, 3.0);
  law.set_references(0.0, -3.0);  // 6 rad apart: the short way is 6 - 2 pi = -0.283 rad
  std::array<double, 3> u{};
  law.step(0.0, x.data(), u.data());
  EXPECT_NEAR(u[0], -0.1 * (6.0 - 2 * kPi), 1e-15);
  law.set_references(0.0, 1.0);  // 2 rad: clamped to 0.5
  law.step(0.05, x.data(), u.data());
  EXPECT_NEAR(u[0], -0.1 * 0.5, 1e-15);
}

TEST(Baselines, SmcConfigErrorsNameTheField) {
  SmcAutopilotConfig c = three_state_steering();
  c.steering.k = {1.0, 2.0};
  EXPECT_NE(error_of([&] { SmcAutopilot law(c); }).find("steering.k has 2 entries"), std::string::npos);
  c = three_state_steering();
  c.steering.phi = 0.0;
  EXPECT_NE(error_of([&] { SmcAutopilot law(c); }).find("steering.phi must be > 0"), std::string::npos);
  c = three_state_steering();
  c.steering.eta = -1.0;
  EXPECT_NE(error_of([&] { SmcAutopilot law(c); }).find("steering.eta must be >= 0"), std::string::npos);
  c = three_state_steering();
  c.steering.s_dot_b = 0.0;
  EXPECT_NE(error_of([&] { SmcAutopilot law(c); }).find("steering.s_dot_b must be nonzero"), std::string::npos);
  c = three_state_steering();
  c.diving = c.steering;
  EXPECT_NE(error_of([&] { SmcAutopilot law(c); }).find("must be different inputs"), std::string::npos);
}
