// The controllers a scenario can choose, by kind name and a flat table of named numeric gains:
//   "odc": objective directed control (the scenario's objectives, P, horizon); no gains.
//   "pid": PidAutopilot (SIMremus100.m structure), gains = PidAutopilotConfig's fields.
//   "smc": SmcAutopilot (Healey and Lienard 1993), gains = the channels' k, s, eta, phi, ...
// Every gain has a default per vehicle (npsauv, remus100: the tuning scripts' results,
// docs/baselines.md); a given gain overrides its default. A plant without defaults needs every
// gain. Errors (std::invalid_argument) name the key: "controller.pid.pitch_kp must be >= 0".
//
// The scenario file's layout (proposed, docs/baselines.md):
//   [controller]
//   kind = "pid"
//   [controller.pid]
//   pitch_kp = 3.2
// gives make_controller_factory("pid", {{"pitch_kp", 3.2}}, scenario.plant).
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "controllers/baseline_controllers.hpp"
#include "scenario.hpp"

namespace qsscontrol::baselines {

using Gains = std::map<std::string, double>;

std::vector<std::string> controller_kinds();  // "odc", "pid", "smc"

// The gains of `kind` for the plant model (its defaults; empty for "odc"). Throws for an
// unknown kind or a plant without defaults (naming controller.<kind>).
Gains default_gains(const std::string& kind, const std::string& plant_model);
// Every gain name of `kind` (the keys a [controller.<kind>] table may have).
std::vector<std::string> gain_names(const std::string& kind);

// SIMremus100.m's own PID settings (PidAutopilotConfig::simremus100()) as gains: the toolbox's
// values, no anti-windup, the propeller's dither.
Gains simremus100_pid_gains();

// The defaults with `gains` put over them, checked: unknown kind, unknown gain, missing gain
// (no default for this plant), a negative value where the law does not allow one.
Gains resolve_gains(const std::string& kind, const Gains& gains, const PlantConfig& plant);

// The factory that builds the controller in a ScenarioRun. "odc" gives an empty factory (the
// scenario's own ODC) unless `times` is given: then ODC wrapped in a TimedController. The
// baselines record each calculation's wall time into `times` when it is given.
ControllerFactory make_controller_factory(const std::string& kind, const Gains& gains, const PlantConfig& plant,
                                          std::shared_ptr<UpdateTimes> times = nullptr);

// The law configurations the factory would build for a plant whose descriptor is `d` and
// whose actuators have rate limits `rate_limit` (the scenario's). initial_rpm and
// feedforward_rpm: the propeller at the start and its preset (u_f).
PidAutopilotConfig pid_config(const Gains& resolved, const PlantDescriptor& d, const Vector& rate_limit,
                              double initial_rpm, double feedforward_rpm);
SmcAutopilotConfig smc_config(const Gains& resolved, const PlantDescriptor& d, const Vector& rate_limit,
                              double initial_rpm, double feedforward_rpm);

// The initial references of a sampled law: the scenario's objective terms in depth, heading and
// surge, else the state at the start (hold what it does).
void initial_references(const ControllerConfig& config, const PlantRoles& roles, Integrator& integrator,
                        double& depth, double& heading, double& speed);

}  // namespace qsscontrol::baselines
