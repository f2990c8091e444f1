// The controllers a scenario can choose, by kind name and a flat table of named numeric gains.
// Each kind is registered (register_controller_kind) with its factory and its law's gain table;
// nothing here switches on a kind's name. The built-in kinds:
//   "odc": objective directed control (the scenario's objectives, P, horizon); no gains.
//   "pid": PidAutopilot (SIMremus100.m structure), gains = pid_gain_table().
//   "smc": SmcAutopilot (Healey and Lienard 1993), gains = smc_gain_table().
//   "mpc": Python's MPC (qsscontrol.mpc, OSQP); the kind is known here, its factory is supplied
//          from Python (set_controller_kind_factory) at import.
// A law's defaults are its table's; a vehicle's tuned values (PlantDescriptor::baseline_gains,
// from the tuning scripts, docs/baselines.md) complete them; a given gain overrides both. A
// plant without a tuned set for the kind needs every gain. Errors (std::invalid_argument) name
// the key: "controller.pid.pitch_kp must be >= 0".
//
// The scenario file's layout (docs/baselines.md):
//   [controller]
//   kind = "pid"
//   [controller.pid]
//   pitch_kp = 3.2
// gives make_controller_factory("pid", {{"pitch_kp", 3.2}}, scenario.plant).
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "controllers/baseline_controllers.hpp"
#include "controllers/gain_table.hpp"
#include "scenario.hpp"

namespace qsscontrol::baselines {

// What a kind's factory is given: the resolved gains (defaults and vehicle values under the
// scenario's), the plant, the scenario when the run has one (a kind whose settings are not gains
// reads its own table there) and where to record each calculation's wall time (may be null).
struct ControllerRequest {
  std::string kind;
  Gains gains;
  PlantConfig plant;
  const Scenario* scenario = nullptr;
  std::shared_ptr<UpdateTimes> times;
};

using ControllerKindFactory = std::function<ControllerFactory(const ControllerRequest&)>;
// The law configuration a run would build, checked (validate_scenario calls it when the scenario
// gives its inputs' sizes); initial and preset are the thrust input's start and u_f.
using ControllerKindCheck = std::function<void(const Gains& resolved, const PlantDescriptor& d,
                                               const Vector& rate_limit, double initial, double preset)>;

struct ControllerKind {
  std::string name, description;
  std::vector<GainRow> gains;  // the law's table (name, rule, default, doc)
  // A sampled-data law held between samples. false: the closed loop's own event-driven ODC, which
  // a run takes without a factory.
  bool sampled = true;
  // Its law runs in Python: the factory is supplied from Python at import. Without gain rows its
  // settings are Python's table ([controller.<kind>] is not a gain table for the core, as mpc's).
  bool needs_python = false;
  ControllerKindFactory make;  // may be empty until supplied (needs_python)
  ControllerKindCheck check;   // optional
  // Why the kind cannot run without its factory (needs_python), and why it takes no gains.
  std::string unavailable, no_gains;
};

// Adds a kind; one with the name of a registered kind replaces it (a test's or Python's own
// version). The name and description must not be empty, the gain names unique.
void register_controller_kind(ControllerKind kind);
// Supplies (or replaces) the factory of a registered kind (Python's MPC at import).
void set_controller_kind_factory(const std::string& name, ControllerKindFactory make);
// A copy of the kind (a registration may replace it meanwhile), or std::invalid_argument
// "controller.kind: unknown controller '<name>'; known: ...".
ControllerKind controller_kind(const std::string& name);
std::optional<ControllerKind> find_controller_kind(const std::string& name);
std::vector<std::string> controller_kinds();  // in registration order: "odc", "pid", "smc", "mpc", ...

// The gains of `kind` for the plant model (its defaults; empty for a kind without gains). Throws
// for an unknown kind or a plant without a tuned set (naming controller.<kind>).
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
// baselines record each calculation's wall time into `times` when it is given. A kind without
// its factory (needs_python, not supplied) throws std::invalid_argument with its `unavailable`.
ControllerFactory make_controller_factory(const std::string& kind, const Gains& gains, const PlantConfig& plant,
                                          std::shared_ptr<UpdateTimes> times = nullptr,
                                          const Scenario* scenario = nullptr);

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
