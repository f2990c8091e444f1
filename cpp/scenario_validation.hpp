// The one definition of a valid scenario: every value rule, checked against the plant's
// descriptor (its names, limits and reference ranges), with the key path of the scenario file
// in every error. Python checks only the types and shapes of what it reads and then asks this.
#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

#include "plant_descriptor.hpp"
#include "scenario.hpp"

namespace qsscontrol {

// A scenario value that cannot run. key_path() is the key as the TOML file spells it
// ("objectives[1].actuators", "inputs.n.rate_limit", "horizon.length"), empty when no one key
// is to blame; what() is "scenario: <key_path>: <problem>".
class ScenarioValueError : public std::invalid_argument {
 public:
  ScenarioValueError(std::string key_path, std::string problem);
  const std::string& key_path() const { return key_path_; }
  const std::string& problem() const { return problem_; }

 private:
  std::string key_path_, problem_;
};

// Bounds of a scenario that no plant changes. A run holds all its samples in memory; Gamma
// is exact for every horizon within Horizon::kLongest / kLongestCap (tests/cpp/test_gamma.cpp).
struct ScenarioLimits {
  static constexpr double kLongestRun = 1e7;   // [s], bound on t_end
  static constexpr double kMostSamples = 5e7;  // bound on t_end / sample_period
  // Every guidance update is a control calculation; the references need not move faster than
  // the controller acts (tens of Hz), and 1 kHz is 20x beyond that. 1e-9 s would make a 10 s
  // scenario run for minutes.
  static constexpr double kShortestGuidancePeriod = 1e-3;  // [s]
  static constexpr int kMostSeriesTerms = 200;
  // The thrust models of the AUVs are singular at zero surge speed: below this the vehicle is
  // not flying (checked on the state with the surge role).
  static constexpr double kMinSurgeSpeed = 1e-3;  // [m/s]
};

// The plant part: a known model (plant.model), one of its variants (plant.variant) and only
// its parameters, finite (plant.<name>).
void validate_plant_config(const PlantConfig& config, const PlantModel& model);
// The same against the registry, plant.model first.
void validate_plant_config(const PlantConfig& config);

// Every value rule of the scenario against the plant it runs (the first problem found, in the
// order a reader of the file meets the keys). memory_budget in bytes (0: the default) bounds
// the recorded samples; that problem is a MemoryBudgetError (key sample_period).
void validate_scenario(const Scenario& scenario, const PlantDescriptor& plant, std::size_t memory_budget = 0);

// validate_plant_config with the registry's model, then describe_plant and validate_scenario.
void validate_scenario(const Scenario& scenario, std::size_t memory_budget = 0);

// "' (did you mean 'x'?)'" for a near miss of `name` in `known`, else "; known: a, b, c".
std::string suggest_name(const std::string& name, const std::vector<std::string>& known);

}  // namespace qsscontrol
