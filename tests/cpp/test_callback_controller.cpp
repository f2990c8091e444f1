// The callback controller (cpp/controllers/callback_controller.hpp): a law given as callbacks
// runs in the QSS2 loop exactly as the same law through its own adapter (the PID), and its
// step sees the held inputs.
#include <gtest/gtest.h>

#include <algorithm>
#include <memory>
#include <string>
#include <vector>

#include "closed_loop.hpp"
#include "controllers/callback_controller.hpp"
#include "controllers/controller_registry.hpp"
#include "manoeuvre_scenario.hpp"

using namespace qsscontrol;
using namespace qsscontrol::baselines;
using test_scenarios::manoeuvre_scenario;

TEST(CallbackController, PidThroughCallbacksEqualsThePidAdapter) {
  for (const std::string model : {"npsauv", "remus100"}) {
    const Scenario s = manoeuvre_scenario(model, 60.0);
    const PlantDescriptor d = describe_plant(s.plant);
    const Scenario c = complete_scenario(s, d);
    const int thrust = d.roles.thrust;
    const PidAutopilotConfig config =
        pid_config(resolve_gains("pid", {}, s.plant), d, c.rate_limit, c.u0[thrust], c.u_f[thrust]);
    auto law = std::make_shared<PidAutopilot>(config);
    const CallbackLawMaker maker = [law](int, int) {
      CallbackLaw::Callbacks cb;
      cb.step = [law](double t, const double* x, const double*, double* u) { law->step(t, x, u); };
      cb.references = [law](double depth, double heading, double speed) {
        law->set_references(depth, heading, speed);
      };
      cb.reset = [law](const double* x) { law->reset(x); };
      cb.speed_feedforward = [law](double rpm) { law->set_speed_feedforward(rpm); };
      return cb;
    };
    const ScenarioResult through = run_scenario(s, 0, make_callback_factory("pid", config.period, maker, s.plant));
    const ScenarioResult adapter = run_scenario(s, 0, make_controller_factory("pid", {}, s.plant));
    ASSERT_EQ(through.t.size(), adapter.t.size()) << model;
    EXPECT_EQ(through.x, adapter.x) << model;  // bitwise
    EXPECT_EQ(through.u, adapter.u) << model;
    EXPECT_EQ(through.control_calculations, adapter.control_calculations) << model;
  }
}

TEST(CallbackController, StepSeesTheHeldInputsAndItsCommandIsRateLimited) {
  const Scenario s = manoeuvre_scenario("npsauv", 2.0);
  const Scenario c = complete_scenario(s, describe_plant(s.plant));
  auto held = std::make_shared<std::vector<double>>();
  const CallbackLawMaker maker = [held](int, int) {
    CallbackLaw::Callbacks cb;
    cb.step = [held](double, const double*, const double* u_held, double* u) {
      held->push_back(u_held[0]);
      u[0] = 1.0;  // far beyond one period's rate limit: the hold moves by rate * period
    };
    return cb;
  };
  const double period = 0.25;
  run_scenario(s, 0, make_callback_factory("const", period, maker, s.plant, {0}));
  ASSERT_GE(held->size(), 9u);
  for (std::size_t k = 0; k < held->size(); ++k)
    // Rate-limited, then clipped by the actuators to the plane's limit (0.349 rad from k = 7).
    EXPECT_NEAR((*held)[k], std::min(c.upper[0], static_cast<double>(k) * c.rate_limit[0] * period), 1e-15) << k;
  EXPECT_EQ(held->back(), c.upper[0]);
}

TEST(CallbackController, BadArguments) {
  PlantConfig plant;
  plant.model = "npsauv";
  const CallbackLawMaker maker = [](int, int) {
    CallbackLaw::Callbacks cb;
    cb.step = [](double, const double*, const double*, double*) {};
    return cb;
  };
  EXPECT_THROW(make_callback_factory("x", 0.0, maker, plant), std::invalid_argument);
  EXPECT_THROW(make_callback_factory("x", 0.1, maker, plant, {6}), std::invalid_argument);
  EXPECT_THROW(make_callback_factory("x", 0.1, {}, plant), std::invalid_argument);
  EXPECT_EQ(default_driven_inputs(describe_plant(plant)), (std::vector<int>{0, 1, 5}));
}
