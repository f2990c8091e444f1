// validate_scenario against a descriptor built here (a two-input, four-state test plant), so
// that the rules are seen to come from the descriptor and not from the AUV: each broken rule
// must name the key path of the scenario file.
#include <gtest/gtest.h>

#include <functional>
#include <limits>
#include <string>

#include "qss2.hpp"
#include "scenario_validation.hpp"

using namespace qsscontrol;

namespace {

// States u (surge), psi (heading), x, y, z: enough for guidance; inputs a and n.
PlantDescriptor test_plant() {
  PlantDescriptor d;
  d.model = "test";
  d.states = {{"u", "m/s", 1.0, false}, {"psi", "rad", 1.0, true}, {"x", "m", 10.0, false},
              {"y", "m", 10.0, false},  {"z", "m", 10.0, false}};
  d.inputs = {{"a", "rad", -0.5, 0.5, 1.0, 0.1, -0.5, 0.5}, {"n", "rpm", -100.0, 100.0, 10.0, 0.01, -100.0, 100.0}};
  d.reference_ranges = {{0, std::nextafter(0.0, 1.0), 2.0, "a speed in (0, 2] m/s"},
                        {4, 0.0, std::numeric_limits<double>::infinity(), "a depth >= 0 m"}};
  d.roles = {0, 1, 2, 3, 4, 1};
  return d;
}

Scenario valid() {
  Scenario s;
  s.x0 = (Vector(5) << 1.0, 0.0, 0.0, 0.0, 5.0).finished();
  s.u0 = Vector::Zero(2);
  s.objectives = {{"speed", {"u"}, {1.0}, {1.5}, {"n"}}, {"heading", {"psi", "z"}, {1.0, 1.0}, {0.5, 6.0}, {"a"}}};
  s.rate_limit = (Vector(2) << 1.0, 10.0).finished();
  s.lower = (Vector(2) << -0.5, -100.0).finished();
  s.upper = (Vector(2) << 0.5, 100.0).finished();
  s.u_f = Vector::Zero(2);
  s.P = (Vector(2) << 0.1, 0.01).finished().asDiagonal();
  s.dq_min = Vector::Constant(5, 1e-3);
  s.t_end = 100.0;
  s.sample_period = 0.5;
  return s;
}

// The key path of the error the change gives, "" when it gives none.
std::string key_of(const std::function<void(Scenario&)>& change) {
  Scenario s = valid();
  change(s);
  try {
    validate_scenario(s, test_plant(), std::size_t{1} << 40);
  } catch (const ScenarioValueError& error) {
    EXPECT_EQ(std::string(error.what()), "scenario: " + error.key_path() + ": " + error.problem());
    return error.key_path();
  }
  return "";
}

std::string problem_of(const std::function<void(Scenario&)>& change) {
  Scenario s = valid();
  change(s);
  try {
    validate_scenario(s, test_plant(), std::size_t{1} << 40);
  } catch (const ScenarioValueError& error) {
    return error.problem();
  }
  return "";
}

}  // namespace

TEST(ScenarioValidation, TheValidScenarioPasses) { EXPECT_EQ(key_of([](Scenario&) {}), ""); }

TEST(ScenarioValidation, ScalarsNameTheirKeys) {
  EXPECT_EQ(key_of([](Scenario& s) { s.t_end = -1.0; }), "t_end");
  EXPECT_EQ(key_of([](Scenario& s) { s.t_end = 2e7; }), "t_end");
  EXPECT_EQ(problem_of([](Scenario& s) { s.t_end = 2e7; }), "t_end = 2e7 s; at most 1e7 s");
  EXPECT_EQ(key_of([](Scenario& s) { s.sample_period = 200.0; }), "sample_period");
  EXPECT_EQ(key_of([](Scenario& s) { s.dq_rel = -1e-3; }), "quantum.dq_rel");
  EXPECT_EQ(key_of([](Scenario& s) { s.horizon.length = 0.0; }), "horizon.length");
  EXPECT_EQ(key_of([](Scenario& s) { s.horizon.length = std::nextafter(Horizon::kLongest, 1e9); }), "horizon.length");
  EXPECT_EQ(key_of([](Scenario& s) { s.horizon.max_length = 0.5 * s.horizon.length; }), "horizon.max_length");
  EXPECT_EQ(key_of([](Scenario& s) { s.series_terms = 201; }), "controller.series_terms");
  EXPECT_EQ(key_of([](Scenario& s) { s.boundary_layer = -0.5; }), "controller.boundary_layer");
}

TEST(ScenarioValidation, TheMethodIsARegisteredOneThatTheControllerCanRunOn) {
  EXPECT_EQ(key_of([](Scenario& s) { s.method = "rk4"; }), "quantum.method");
  EXPECT_EQ(problem_of([](Scenario& s) { s.method = "rk4"; }),
            "unknown QSS method 'rk4'; the known methods are qss1, qss2");
  // ODC ramps its inputs: not on QSS1; a sampled controller holds them and may.
  EXPECT_EQ(key_of([](Scenario& s) { s.method = "qss1"; }), "quantum.method");
  EXPECT_NE(problem_of([](Scenario& s) { s.method = "qss1"; }).find("objective directed controller"), std::string::npos);
  // (The test plant has no roles for PID's gains: some other key then, not the method.)
  EXPECT_NE(key_of([](Scenario& s) {
              s.method = "qss1";
              s.controller.kind = "pid";
            }),
            "quantum.method");
}

TEST(ScenarioValidation, StatesAndInputsAreNamedFromTheDescriptor) {
  EXPECT_EQ(key_of([](Scenario& s) { s.dq_min[4] = 0.0; }), "states.z.dq_min");
  EXPECT_EQ(problem_of([](Scenario& s) { s.dq_min[4] = -0.003; }), "the quantum must be > 0, got -0.003");
  EXPECT_EQ(key_of([](Scenario& s) { s.x0[0] = 0.0; }), "states.u.initial");
  EXPECT_EQ(key_of([](Scenario& s) { s.x0[4] = -1.0; }), "states.z.initial");
  EXPECT_EQ(key_of([](Scenario& s) { s.x0.resize(4); }), "x0");
  EXPECT_EQ(key_of([](Scenario& s) { s.rate_limit[1] = 0.0; }), "inputs.n.rate_limit");
  EXPECT_EQ(key_of([](Scenario& s) { s.upper[1] = 150.0; }), "inputs.n.upper");
  EXPECT_EQ(problem_of([](Scenario& s) { s.upper[1] = 150.0; }),
            "150 is outside the model's range [-100, 100] (the model clips there)");
  EXPECT_EQ(key_of([](Scenario& s) { s.u0[0] = 0.6; }), "inputs.a.initial");
  EXPECT_EQ(key_of([](Scenario& s) { s.u_f[1] = -101.0; }), "inputs.n.u_f");
  EXPECT_EQ(key_of([](Scenario& s) { s.P(0, 0) = -0.1; }), "inputs.a.P");
  EXPECT_EQ(key_of([](Scenario& s) { s.P(0, 1) = 0.3; }), "controller.P");  // not symmetric
  EXPECT_EQ(key_of([](Scenario& s) { s.P(0, 1) = s.P(1, 0) = 1.0; }), "controller.P");  // not positive definite
}

TEST(ScenarioValidation, ObjectivesNameTheirIndex) {
  EXPECT_EQ(key_of([](Scenario& s) { s.objectives[1].actuators.push_back("n"); }), "objectives[1].actuators");
  EXPECT_EQ(problem_of([](Scenario& s) { s.objectives[1].actuators.push_back("n"); }),
            "actuator sets overlap: n is in the sets of 'speed' and 'heading' (eq. 19)");
  EXPECT_EQ(problem_of([](Scenario& s) { s.objectives[0].actuators = {"nn"}; }), "unknown input 'nn' (did you mean 'n'?)");
  EXPECT_EQ(key_of([](Scenario& s) { s.objectives[1].states[1] = "q"; }), "objectives[1].states");
  EXPECT_EQ(key_of([](Scenario& s) { s.objectives[1].weights = {1.0}; }), "objectives[1].weights");
  EXPECT_EQ(key_of([](Scenario& s) { s.objectives[0].references = {2.5}; }), "objectives[0].references");
  EXPECT_EQ(problem_of([](Scenario& s) { s.objectives[0].references = {2.5}; }),
            "u: 2.5 is outside the model's range: expected a speed in (0, 2] m/s");
  EXPECT_EQ(key_of([](Scenario& s) { s.objectives[1].name = "speed"; }), "objectives[1].name");
  EXPECT_EQ(key_of([](Scenario& s) { s.objectives.clear(); }), "objectives");
}

TEST(ScenarioValidation, EventsAreReplayedInTheRunsOrder) {
  EXPECT_EQ(key_of([](Scenario& s) { s.reference_changes = {{10.0, "speed", "u", 3.0}}; }), "reference_changes[0].value");
  EXPECT_EQ(key_of([](Scenario& s) { s.reference_changes = {{10.0, "speed", "z", 3.0}}; }), "reference_changes[0].state");
  EXPECT_EQ(key_of([](Scenario& s) { s.reference_changes = {{101.0, "speed", "u", 1.0}}; }), "reference_changes[0].time");
  EXPECT_EQ(key_of([](Scenario& s) { s.faults = {{10.0, "a", 0.7}}; }), "faults[0].value");
  // A reallocation to an input that fails at the same time: the fault runs first.
  EXPECT_EQ(key_of([](Scenario& s) {
              s.faults = {{50.0, "a", 0.0}};
              s.reallocations = {{50.0, "heading", {"a"}}};
            }),
            "reallocations[0].actuators");
  EXPECT_EQ(problem_of([](Scenario& s) { s.reallocations = {{50.0, "heading", {"n"}}}; }),
            "actuator sets overlap: n still serves 'speed' at t = 50 s (eq. 19)");
  // In time order, not list order: the second runs first, when a still serves heading.
  EXPECT_EQ(key_of([](Scenario& s) {
              s.reallocations = {{60.0, "heading", {"n"}}, {50.0, "speed", {"a"}}};
            }),
            "reallocations[1].actuators");
}

TEST(ScenarioValidation, GuidanceUsesTheRoles) {
  const auto with = [](std::function<void(Scenario&)> more) {
    return [more](Scenario& s) {
      s.guidance.waypoints = {{100.0, 0.0, 5.0, 1.5}, {100.0, 100.0, 5.0, 1.0}, {0.0, 0.0, 5.0, 1.0}};
      more(s);
    };
  };
  EXPECT_EQ(key_of(with([](Scenario&) {})), "");
  EXPECT_EQ(key_of(with([](Scenario& s) { s.guidance.waypoints[2].speed = 2.5; })), "waypoints[2].speed");
  EXPECT_EQ(key_of(with([](Scenario& s) { s.guidance.waypoints[1].z = -1.0; })), "waypoints[1].z");
  EXPECT_EQ(key_of(with([](Scenario& s) { s.guidance.period = 1e-9; })), "guidance.period");
  EXPECT_EQ(key_of(with([](Scenario& s) { s.guidance.crab_gain = -0.1; })), "guidance.crab_gain");
  EXPECT_EQ(key_of(with([](Scenario& s) { s.objectives[1].states = {"psi"}, s.objectives[1].weights = {1.0},
                                          s.objectives[1].references = {0.0}; })),
            "waypoints");
}

TEST(ScenarioValidation, MemoryBudgetNamesTheSamplePeriod) {
  Scenario s = valid();
  try {
    validate_scenario(s, test_plant(), 1000);
    FAIL() << "no error";
  } catch (const MemoryBudgetError& error) {
    EXPECT_EQ(std::string(error.what()).rfind("scenario: sample_period: t_end / sample_period gives 202 samples", 0), 0u)
        << error.what();
  }
}

TEST(ScenarioValidation, PlantConfigAgainstTheRegistry) {
  Scenario s = valid();
  s.plant.model = "remus";
  try {
    validate_scenario(s);
    FAIL() << "no error";
  } catch (const ScenarioValueError& error) {
    EXPECT_EQ(error.key_path(), "plant.model");
    EXPECT_EQ(error.problem(), "unknown plant model 'remus' (did you mean 'remus100'?)");
  }
  PlantModel model{"m", "", {"one", "two"}, {{"gain", "", "", 1.0}}, nullptr, nullptr};
  PlantConfig config{"m", "three", {}};
  EXPECT_THROW(validate_plant_config(config, model), ScenarioValueError);
  config.variant = "two";
  EXPECT_NO_THROW(validate_plant_config(config, model));
  config.parameters["gian"] = 1.0;
  try {
    validate_plant_config(config, model);
    FAIL() << "no error";
  } catch (const ScenarioValueError& error) {
    EXPECT_EQ(error.key_path(), "plant.gian");
    EXPECT_EQ(error.problem(), "unknown parameter of m 'gian' (did you mean 'gain'?)");
  }
}

TEST(ScenarioValidation, SuggestionsFollowDifflib) {
  // difflib.get_close_matches(name, known, n=1, cutoff=0.6): the best ratio, ties to the larger name.
  EXPECT_EQ(suggest_name("delta_x", {"delta_r", "delta_s", "n"}), " (did you mean 'delta_s'?)");
  EXPECT_EQ(suggest_name("atleast", {"adaptive", "literal", "fixed", "at_least"}), " (did you mean 'at_least'?)");
  EXPECT_EQ(suggest_name("future", {"predicted", "current"}), "; expected one of: predicted, current");
  EXPECT_EQ(suggest_name("stp", {"warn", "stop", "ignore"}), " (did you mean 'stop'?)");
}
