// The baseline laws as closed-loop controllers (cpp/controllers/baseline_controllers.hpp) and
// the controller registry: configuration errors by key, the laws in the QSS2 loop on the
// paper-like manoeuvre on both vehicles (the acceptance criteria), a stuck stern plane.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "closed_loop.hpp"
#include "controllers/controller_registry.hpp"
#include "manoeuvre_scenario.hpp"

using namespace qsscontrol;
using namespace qsscontrol::baselines;

namespace {

constexpr double kPi = 3.14159265358979323846;

// 300 s of the paper-like manoeuvre.
Scenario manoeuvre(const std::string& model) { return test_scenarios::manoeuvre_scenario(model, 300.0); }

double wrap(double a) { return std::remainder(a, 2.0 * kPi); }

std::string error_of(const std::string& kind, const Gains& gains, const std::string& model = "npsauv") {
  try {
    PlantConfig plant;
    plant.model = model;
    make_controller_factory(kind, gains, plant);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(ControllerRegistry, ErrorsNameTheKey) {
  EXPECT_NE(error_of("lqr", {}).find("controller.kind: unknown controller 'lqr'"), std::string::npos);
  EXPECT_NE(error_of("pid", {{"pitch_kq", 1.0}}).find("controller.pid.pitch_kq: unknown gain"), std::string::npos);
  EXPECT_NE(error_of("pid", {{"pitch_kp", -1.0}}).find("controller.pid.pitch_kp must be >= 0"), std::string::npos);
  EXPECT_NE(error_of("smc", {{"diving.eta", -0.1}}).find("controller.smc.diving.eta must be >= 0"),
            std::string::npos);
  EXPECT_NE(error_of("smc", {{"steering.phi", 0.0}}).find("controller.smc.steering.phi must be > 0"),
            std::string::npos);
  EXPECT_NE(error_of("pid", {{"rudder_sign", 0.5}}).find("controller.pid.rudder_sign must be 1 or -1"),
            std::string::npos);
  EXPECT_NE(error_of("odc", {{"pitch_kp", 1.0}}).find("controller.odc.pitch_kp: unknown gain"), std::string::npos);
  // A plant without tuned defaults needs every gain; the first missing one is named.
  register_plant_model([] {
    PlantModel m = plant_model("npsauv");
    m.name = "npsauv_copy";
    const auto describe = m.describe;
    m.describe = [describe](const PlantConfig& c) {
      PlantDescriptor d = describe(c);
      d.model = "npsauv_copy";
      d.baseline_gains.clear();  // the vehicle's tuned sets are its own, not its copy's
      return d;
    };
    return m;
  }());
  EXPECT_NE(error_of("pid", {}, "npsauv_copy").find("controller.pid.period: missing gain"), std::string::npos);
  // Every gain given: no defaults needed.
  EXPECT_EQ(error_of("pid", default_gains("pid", "npsauv"), "npsauv_copy"), "");
  EXPECT_EQ(error_of("odc", {}), "");
}

class BaselineManoeuvre : public ::testing::TestWithParam<std::pair<std::string, std::string>> {};

// The acceptance criteria: depth within 0.5 m from 150 s, heading within 0.02 rad from 90 s,
// no surface breach.
TEST_P(BaselineManoeuvre, MeetsTheCriteria) {
  const auto& [kind, model] = GetParam();
  const Scenario s = manoeuvre(model);
  auto times = std::make_shared<UpdateTimes>();
  const ScenarioResult r = run_scenario(s, 0, make_controller_factory(kind, {}, s.plant, times));
  const std::size_t n = r.state_names.size(), m = r.input_names.size();
  double depth_error = 0.0, heading_error = 0.0, shallowest = 1e9;
  for (std::size_t k = 0; k < r.t.size(); ++k) {
    const double z = r.x[k * n + 8], psi = r.x[k * n + 11];
    shallowest = std::min(shallowest, z);
    if (r.t[k] >= 150.0) depth_error = std::max(depth_error, std::abs(z - 30.0));
    if (r.t[k] >= 90.0) heading_error = std::max(heading_error, std::abs(wrap(psi - 0.9)));
    for (std::size_t i = 0; i < 2; ++i) EXPECT_LE(std::abs(r.u[k * m + i]), 0.3490658503988659 + 1e-12);
  }
  EXPECT_LE(depth_error, 0.5) << kind << " " << model;
  EXPECT_LE(heading_error, 0.02) << kind << " " << model;
  EXPECT_GT(shallowest, 0.0);
  // Sampled at 20 Hz from t = 0 to 300 s: 6001 calculations, each timed.
  EXPECT_EQ(r.control_calculations, 6001);
  EXPECT_EQ(times->count(), 6001);
}

INSTANTIATE_TEST_SUITE_P(BothVehicles, BaselineManoeuvre,
                         ::testing::Values(std::make_pair(std::string("pid"), std::string("npsauv")),
                                           std::make_pair(std::string("pid"), std::string("remus100")),
                                           std::make_pair(std::string("smc"), std::string("npsauv")),
                                           std::make_pair(std::string("smc"), std::string("remus100"))));

// The held commands keep to the rate limits: between two samples an input moves by at most
// rate_limit * period (one ZOH step), whatever the law asked for.
TEST(BaselineLoop, HeldCommandsKeepTheRateLimits) {
  Scenario s = manoeuvre("npsauv");
  s.t_end = 40.0;
  s.sample_period = 0.05;  // the law's period: one recorded sample per hold
  // The paper's rates, the stern plane's slowed to 0.05 rad/s so that the dive asks for more.
  s.rate_limit = Vector(6);
  s.rate_limit << 0.2, 0.05, 0.2, 0.4, 0.4, 1.2;
  const ScenarioResult r = run_scenario(s, 0, make_controller_factory("pid", {}, s.plant));
  const std::size_t m = r.input_names.size();
  const double rates[] = {0.2, 0.05};
  double largest[2] = {0.0, 0.0};
  for (std::size_t k = 1; k < r.t.size(); ++k)
    for (std::size_t i = 0; i < 2; ++i)
      largest[i] = std::max(largest[i], std::abs(r.u[k * m + i] - r.u[(k - 1) * m + i]) / rates[i]);
  // The dive saturates the stern plane's rate: a full step of rate * period then.
  EXPECT_LE(largest[0], 0.05 * (1 + 1e-9));
  EXPECT_LE(largest[1], 0.05 * (1 + 1e-9));
  EXPECT_GT(largest[1], 0.05 * (1 - 1e-9));
}

// A stern plane stuck at 0 from 20 s: the law's stern output is ignored (no baseline
// reallocates), the run goes on, the plane stays at 0.
TEST(BaselineLoop, StuckSternPlaneIsLeftAlone) {
  Scenario s = manoeuvre("npsauv");
  s.t_end = 60.0;
  s.faults = {{20.0, "delta_s", 0.0}};
  const ScenarioResult r = run_scenario(s, 0, make_controller_factory("smc", {}, s.plant));
  const std::size_t m = r.input_names.size();
  for (std::size_t k = 0; k < r.t.size(); ++k) {
    if (r.t[k] >= 20.0) {
      EXPECT_EQ(r.u[k * m + 1], 0.0) << r.t[k];
    }
  }
}
