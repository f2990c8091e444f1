// The controller as part of the scenario (Scenario::controller): ScenarioRun builds the kind it
// names with the registry's factory, an explicitly given factory wins, validation names the key
// path of a bad kind or gain, and "mpc" (Python's) is refused by the core's run.
#include <gtest/gtest.h>

#include <string>

#include "closed_loop.hpp"
#include "controllers/controller_registry.hpp"
#include "manoeuvre_scenario.hpp"
#include "scenario_validation.hpp"

using namespace qsscontrol;

namespace {

// A short dive and turn on the plant's trim (60 s: the comparison is exact, so short suffices).
Scenario dive(const std::string& model) { return test_scenarios::manoeuvre_scenario(model, 60.0); }

// The descriptor's values where the scenario leaves them out, as a run fills them.
Scenario completed(const Scenario& s) { return complete_scenario(s, describe_plant(s.plant)); }

std::string key_of(const Scenario& s) {
  try {
    validate_scenario(completed(s));
  } catch (const ScenarioValueError& e) {
    return e.key_path();
  }
  return "";
}

}  // namespace

// kind = "pid" with a gain flies exactly what the registry's factory with that gain flies.
TEST(ScenarioController, KindChoosesTheRegistryFactory) {
  for (const std::string kind : {"pid", "smc"}) {
    Scenario s = dive("remus100");
    const baselines::Gains gains = kind == "pid" ? baselines::Gains{{"pitch_kp", 0.4}} : baselines::Gains{{"diving.eta", 0.05}};
    const ScenarioResult given = run_scenario(s, 0, baselines::make_controller_factory(kind, gains, s.plant));
    s.controller = {kind, gains};
    const ScenarioResult chosen = run_scenario(s);
    EXPECT_EQ(chosen.control_calculations, 1201) << kind;  // 20 Hz over 60 s
    EXPECT_EQ(chosen.x, given.x) << kind;
    EXPECT_EQ(chosen.u, given.u) << kind;
    // Without the gain the run differs: the gain was used.
    s.controller.gains.clear();
    EXPECT_NE(run_scenario(s).x, chosen.x) << kind;
  }
}

// An explicitly passed factory wins over the scenario's kind.
TEST(ScenarioController, GivenFactoryWins) {
  Scenario s = dive("npsauv");
  const ScenarioResult pid = run_scenario(s, 0, baselines::make_controller_factory("pid", {}, s.plant));
  s.controller.kind = "smc";
  EXPECT_EQ(run_scenario(s, 0, baselines::make_controller_factory("pid", {}, s.plant)).x, pid.x);
}

TEST(ScenarioController, ValidationNamesTheKey) {
  Scenario s = dive("npsauv");
  s.controller.kind = "lqr";
  EXPECT_EQ(key_of(s), "controller.kind");
  s.controller = {"pid", {{"pitch_kq", 1.0}}};
  EXPECT_EQ(key_of(s), "controller.pid.pitch_kq");
  s.controller = {"pid", {{"pitch_kp", -1.0}}};
  EXPECT_EQ(key_of(s), "controller.pid.pitch_kp");
  s.controller = {"smc", {{"steering.phi", 0.0}}};
  EXPECT_EQ(key_of(s), "controller.smc.steering.phi");
  s.controller = {"odc", {{"period", 0.1}}};
  EXPECT_EQ(key_of(s), "controller.odc.period");
  s.controller = {"mpc", {}};
  EXPECT_EQ(key_of(s), "");  // the MPC's table is Python's to check
  s.controller = {"pid", {{"rudder_sign", 0.5}}};
  try {
    validate_scenario(completed(s));
    FAIL() << "no error";
  } catch (const ScenarioValueError& e) {
    EXPECT_EQ(std::string(e.what()), "scenario: controller.pid.rudder_sign: must be 1 or -1, got 0.5");
  }
}

// The MPC needs Python: the core's run refuses it by name, unless given a factory.
TEST(ScenarioController, CoreRefusesMpc) {
  Scenario s = dive("npsauv");
  s.controller.kind = "mpc";
  try {
    run_scenario(s);
    FAIL() << "no error";
  } catch (const ScenarioValueError& e) {
    EXPECT_EQ(e.key_path(), "controller.kind");
    EXPECT_NE(std::string(e.what()).find("qsscontrol.mpc"), std::string::npos);
  }
  s.t_end = 1.0;
  EXPECT_NO_THROW(run_scenario(s, 0, baselines::make_controller_factory("pid", {}, s.plant)));
}
