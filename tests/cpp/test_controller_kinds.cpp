// Controller kinds are registered, not switched on: the built-in kinds and their gain tables,
// a new kind (its law and one registration) flown from a scenario, the Python kind "mpc" known
// to the core without its factory, and the test vehicle (test_vehicle.cpp) flown under every
// built-in kind and the EKF loop with nothing but its own registration.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "closed_loop.hpp"
#include "controllers/callback_controller.hpp"
#include "controllers/controller_registry.hpp"
#include "estimation/sensors.hpp"
#include "manoeuvre_scenario.hpp"
#include "scenario_validation.hpp"
#include "test_vehicle.hpp"

using namespace qsscontrol;
using namespace qsscontrol::baselines;

namespace {

constexpr double kPi = 3.14159265358979323846;

// ------------------------------------------------------------------------------ a new kind
// The law: PD on heading (rudder) and on pitch (stern plane) towards a pitch command
// proportional to the depth error. Its table is the whole of its configuration's knowledge of
// gains: names, rules, defaults and docs.
struct PdConfig {
  double period = 0.1, heading_kp = 1.0, heading_kd = 1.0, pitch_kp = 2.0, pitch_kd = 1.5;
  double depth_gain = 0.05, pitch_limit = 0.3;
};

const GainTable<PdConfig>& pd_table() {
  using R = GainRule;
  static const GainTable<PdConfig> table = {
      gain("period", &PdConfig::period, R::Positive, 0.1, "sampling period (s)"),
      gain("heading_kp", &PdConfig::heading_kp, R::NonNegative, 1.0, "rudder per rad of heading error"),
      gain("heading_kd", &PdConfig::heading_kd, R::NonNegative, 1.0, "rudder per rad/s of yaw rate"),
      gain("pitch_kp", &PdConfig::pitch_kp, R::NonNegative, 2.0, "stern plane per rad of pitch error"),
      gain("pitch_kd", &PdConfig::pitch_kd, R::NonNegative, 1.5, "stern plane per rad/s of pitch rate"),
      gain("depth_gain", &PdConfig::depth_gain, R::NonNegative, 0.05, "pitch command per m of depth error"),
      gain("pitch_limit", &PdConfig::pitch_limit, R::Positive, 0.3, "pitch command clamp (rad)"),
  };
  return table;
}

CallbackLaw::Callbacks pd_law(const PdConfig& c, const PlantDescriptor& d) {
  struct State {
    double depth = 0.0, heading = 0.0;
  };
  auto s = std::make_shared<State>();
  const auto names = d.state_names();
  const auto at = [&](const char* name) {
    return static_cast<int>(std::find(names.begin(), names.end(), name) - names.begin());
  };
  const int z = at("z"), theta = at("theta"), q = at("q"), psi = at("psi"), r = at("r");
  CallbackLaw::Callbacks cb;
  cb.references = [s](double depth, double heading, double) {
    s->depth = depth;
    s->heading = heading;
  };
  cb.step = [=](double, const double* x, const double*, double* u) {
    const double theta_d = std::clamp(-c.depth_gain * (s->depth - x[z]), -c.pitch_limit, c.pitch_limit);
    u[0] = c.heading_kp * ssa(s->heading - x[psi]) - c.heading_kd * x[r];
    u[1] = c.pitch_kp * (x[theta] - theta_d) + c.pitch_kd * x[q];
  };
  return cb;
}

// The one registration.
void register_pd_kind() {
  ControllerKind kind;
  kind.name = "pd_test";
  kind.description = "PD heading and pitch autopilot (tests only)";
  kind.gains = gain_rows(pd_table());
  kind.make = [](const ControllerRequest& r) {
    PdConfig c;
    apply_gains(pd_table(), r.gains, c);
    const PlantDescriptor d = describe_plant(r.plant);
    return make_callback_factory(
        "pd_test", c.period, [c, d](int, int) { return pd_law(c, d); }, r.plant, {0, 1}, r.times);
  };
  register_controller_kind(kind);
}

Scenario test_vehicle_manoeuvre(double t_end) {
  qsscontrol::testing::register_test_vehicle();
  return test_scenarios::manoeuvre_scenario(qsscontrol::testing::kTestVehicle, t_end);
}

struct Flight {
  double depth_error = 0.0, heading_error = 0.0, shallowest = 1e9;
};

// The last 50 s of a run against the manoeuvre's references (30 m, 0.9 rad).
Flight flown(const ScenarioResult& r) {
  Flight f;
  const std::size_t n = r.state_names.size();
  const double t_end = r.t.back();
  for (std::size_t k = 0; k < r.t.size(); ++k) {
    const double z = r.x[k * n + 8], psi = r.x[k * n + 11];
    f.shallowest = std::min(f.shallowest, z);
    if (r.t[k] < t_end - 50.0) continue;
    f.depth_error = std::max(f.depth_error, std::abs(z - 30.0));
    f.heading_error = std::max(f.heading_error, std::abs(std::remainder(psi - 0.9, 2.0 * kPi)));
  }
  return f;
}

std::string error_of(const Scenario& s) {
  try {
    validate_scenario(complete_scenario(s, describe_plant(s.plant)));
  } catch (const ScenarioValueError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(ControllerKinds, BuiltInsAreRegisteredWithTheirTables) {
  const auto kinds = controller_kinds();
  for (const char* k : {"odc", "pid", "smc", "mpc"})
    EXPECT_NE(std::find(kinds.begin(), kinds.end(), k), kinds.end()) << k;
  EXPECT_FALSE(controller_kind("odc").sampled);
  EXPECT_TRUE(controller_kind("pid").sampled);
  EXPECT_TRUE(controller_kind("mpc").needs_python);
  // The table is the gain list and its rules: the names the registry checks are the table's.
  const auto rows = controller_kind("pid").gains;
  ASSERT_EQ(rows.size(), pid_gain_table().size());
  EXPECT_EQ(gain_names("pid").front(), "period");
  const auto kp = std::find_if(rows.begin(), rows.end(), [](const GainRow& g) { return g.name == "pitch_kp"; });
  ASSERT_NE(kp, rows.end());
  EXPECT_EQ(kp->rule, GainRule::NonNegative);
  EXPECT_FALSE(kp->has_default);  // the vehicle's
  EXPECT_FALSE(kp->doc.empty());
  // SIMremus100's settings read through the same table.
  EXPECT_EQ(simremus100_pid_gains().at("pitch_kp"), PidAutopilotConfig::simremus100().pitch_kp);
  EXPECT_EQ(simremus100_pid_gains().size(), rows.size());
  // The vehicle's tuned values come from its descriptor.
  EXPECT_EQ(default_gains("pid", "remus100").at("pitch_kp"), 0.3224782764274054);
  EXPECT_EQ(default_gains("smc", "npsauv").at("diving.k0"), -1.8549659829843137);
}

TEST(ControllerKinds, RegistrationIsChecked) {
  ControllerKind k;
  EXPECT_THROW(register_controller_kind(k), std::invalid_argument);  // no name
  k.name = "twice";
  k.description = "a gain listed twice";
  k.gains = {{"a", GainRule::Any, false, 0.0, ""}, {"a", GainRule::Any, false, 0.0, ""}};
  EXPECT_THROW(register_controller_kind(k), std::invalid_argument);
  EXPECT_THROW(set_controller_kind_factory("no_such_kind", {}), std::invalid_argument);
}

TEST(ControllerKinds, MpcIsKnownButNeedsItsFactoryFromPython) {
  Scenario s = test_vehicle_manoeuvre(10.0);
  s.controller.kind = "mpc";
  EXPECT_EQ(error_of(s), "");  // a valid choice for the core's validation
  try {
    run_scenario(s);
    FAIL() << "no error";
  } catch (const ScenarioValueError& e) {
    EXPECT_EQ(e.key_path(), "controller.kind");
    EXPECT_NE(std::string(e.what()).find("runs in Python"), std::string::npos) << e.what();
  }
  s.controller.gains = {{"horizon", 10.0}};
  EXPECT_NE(error_of(s).find("controller.mpc"), std::string::npos);
}

TEST(ControllerKinds, ANewKindIsItsLawAndOneRegistration) {
  register_pd_kind();
  Scenario s = test_vehicle_manoeuvre(200.0);
  s.controller.kind = "pd_test";
  EXPECT_EQ(error_of(s), "");
  // Its gains are checked by its own table, under its key.
  s.controller.gains = {{"pitch_kd", -1.0}};
  EXPECT_NE(error_of(s).find("controller.pd_test.pitch_kd"), std::string::npos) << error_of(s);
  s.controller.gains = {{"pitch_kq", 1.0}};
  EXPECT_NE(error_of(s).find("controller.pd_test.pitch_kq"), std::string::npos);
  s.controller.gains = {{"pitch_kp", 3.0}};
  const ScenarioResult r = run_scenario(s);
  EXPECT_EQ(r.control_calculations, 2001);  // 10 Hz over 200 s
  const Flight f = flown(r);
  EXPECT_LT(f.depth_error, 1.0);
  EXPECT_LT(f.heading_error, 0.05);
  EXPECT_GT(f.shallowest, 0.0);
}

class TestVehicleFlies : public ::testing::TestWithParam<std::string> {};

TEST_P(TestVehicleFlies, TheManoeuvre) {
  Scenario s = test_vehicle_manoeuvre(250.0);
  s.controller.kind = GetParam();
  const ScenarioResult r = run_scenario(s);
  const Flight f = flown(r);
  EXPECT_LT(f.depth_error, 0.5) << GetParam();
  EXPECT_LT(f.heading_error, 0.02) << GetParam();
  EXPECT_GT(f.shallowest, 0.0) << GetParam();
}

INSTANTIATE_TEST_SUITE_P(EveryBuiltInKind, TestVehicleFlies, ::testing::Values("odc", "pid", "smc"));

// The EKF loop: a truth with ballast and scaled damping (the descriptor's rigid-body data), the
// default sensors, the controller on the estimate.
TEST(TestVehicleFlies, TheEkfLoop) {
  Scenario s = test_vehicle_manoeuvre(250.0);
  s.controller.kind = "pid";
  auto& e = s.estimation;
  e.has_truth = e.has_estimator = true;
  e.truth.ballast = 2.0;
  e.truth.ballast_position = Eigen::Vector3d(0.1, 0.0, 0.05);
  e.truth.damping_scale = 1.1;
  e.estimator.source = "ekf";
  for (const char* kind : {"depth", "ahrs", "gyro", "dvl"})
    e.sensors.sensors.push_back(estimation::default_sensor(kind));
  e.sensors.seed = 7;
  const ScenarioResult r = run_scenario(s);
  EXPECT_EQ(r.estimation.source, "ekf");
  EXPECT_FALSE(r.estimation.update_times.empty());
  const Flight f = flown(r);
  EXPECT_LT(f.depth_error, 1.0);
  EXPECT_LT(f.heading_error, 0.05);
  EXPECT_GT(f.shallowest, 0.0);
}
