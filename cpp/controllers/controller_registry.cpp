#include "controllers/controller_registry.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "controllers/odc/odc_controller.hpp"

namespace qsscontrol::baselines {

namespace {

// The kinds in registration order (the order controller_kinds() lists them and errors name them).
// Lookups hand out copies, since a registration may replace a kind; the mutex guards it against a
// lookup on another thread (a Python import while a run starts).
struct Registry {
  std::mutex mutex;
  std::deque<ControllerKind> kinds;
  ControllerKind* find(const std::string& name) {
    for (auto& k : kinds)
      if (k.name == name) return &k;
    return nullptr;
  }
};

std::vector<ControllerKind> builtin_controller_kinds();

Registry& registry() {
  static Registry* r = [] {
    auto* out = new Registry;  // never destroyed: a kind may be looked up during shutdown
    for (auto& k : builtin_controller_kinds()) out->kinds.push_back(std::move(k));
    return out;
  }();
  return *r;
}

std::string known_kinds(const Registry& r) {
  std::string all;
  for (const auto& k : r.kinds) all += (all.empty() ? "" : ", ") + k.name;
  return all;
}

// The vehicle's tuned set for the kind: the law's defaults completed by the descriptor's values.
// A law whose table defaults every gain needs nothing of the vehicle; otherwise a vehicle
// without a set for the kind gets none (then every gain is given: a set is tuned as a whole).
Gains tuned_gains(const ControllerKind& kind, const PlantDescriptor& d) {
  const auto it = d.baseline_gains.find(kind.name);
  const bool complete =
      std::all_of(kind.gains.begin(), kind.gains.end(), [](const GainRow& g) { return g.has_default; });
  if (it == d.baseline_gains.end() && !complete) return {};
  Gains g;
  for (const auto& row : kind.gains)
    if (row.has_default) g[row.name] = row.default_value;
  if (it != d.baseline_gains.end())
    for (const auto& [name, value] : it->second) g[name] = value;
  return g;
}

int state_named(const PlantDescriptor& d, const std::string& kind, const char* name) {
  const auto names = d.state_names();
  const auto it = std::find(names.begin(), names.end(), name);
  if (it == names.end())
    throw std::invalid_argument("controller." + kind + ": plant '" + d.model + "' has no state '" + name + "'");
  return static_cast<int>(it - names.begin());
}

int input_named(const PlantDescriptor& d, const std::string& kind, const char* name) {
  const auto names = d.input_names();
  const auto it = std::find(names.begin(), names.end(), name);
  if (it == names.end())
    throw std::invalid_argument("controller." + kind + ": plant '" + d.model + "' has no input '" + name + "'");
  return static_cast<int>(it - names.begin());
}

double plane_limit(const PlantDescriptor& d, int input) {
  const InputInfo& info = d.inputs[static_cast<std::size_t>(input)];
  return std::min(-info.lower, info.upper);
}

// The law's own check, with its message put under the controller's key.
template <class Config>
void check_config(const Config& c, const std::string& kind) {
  try {
    c.check();
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument("controller." + kind + "." + e.what());
  }
}

}  // namespace

void register_controller_kind(ControllerKind kind) {
  if (kind.name.empty()) throw std::invalid_argument("register_controller_kind: the kind needs a name");
  if (kind.description.empty())
    throw std::invalid_argument("register_controller_kind: kind '" + kind.name + "' needs a description");
  for (std::size_t i = 0; i < kind.gains.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (kind.gains[i].name == kind.gains[j].name)
        throw std::invalid_argument("register_controller_kind: kind '" + kind.name + "' lists gain '" +
                                    kind.gains[i].name + "' twice");
  for (const auto& row : kind.gains)
    if (row.has_default) check_gain(row.rule, row.default_value, "controller." + kind.name + "." + row.name);
  if (!kind.sampled && kind.needs_python)
    throw std::invalid_argument("register_controller_kind: kind '" + kind.name +
                                "': only a sampled law can run in Python");
  Registry& r = registry();
  const std::lock_guard<std::mutex> lock(r.mutex);
  if (ControllerKind* old = r.find(kind.name)) *old = std::move(kind);
  else r.kinds.push_back(std::move(kind));
}

void set_controller_kind_factory(const std::string& name, ControllerKindFactory make) {
  Registry& r = registry();
  const std::lock_guard<std::mutex> lock(r.mutex);
  ControllerKind* kind = r.find(name);
  if (!kind)
    throw std::invalid_argument("set_controller_kind_factory: unknown controller '" + name + "'; known: " +
                                known_kinds(r));
  kind->make = std::move(make);
}

std::optional<ControllerKind> find_controller_kind(const std::string& name) {
  Registry& r = registry();
  const std::lock_guard<std::mutex> lock(r.mutex);
  const ControllerKind* kind = r.find(name);
  if (!kind) return std::nullopt;
  return *kind;
}

ControllerKind controller_kind(const std::string& name) {
  if (auto kind = find_controller_kind(name)) return *std::move(kind);
  Registry& r = registry();
  const std::lock_guard<std::mutex> lock(r.mutex);
  throw std::invalid_argument("controller.kind: unknown controller '" + name + "'; known: " + known_kinds(r));
}

std::vector<std::string> controller_kinds() {
  Registry& r = registry();
  const std::lock_guard<std::mutex> lock(r.mutex);
  std::vector<std::string> out;
  for (const auto& k : r.kinds) out.push_back(k.name);
  return out;
}

std::vector<std::string> gain_names(const std::string& kind) {
  std::vector<std::string> out;
  for (const auto& row : controller_kind(kind).gains) out.push_back(row.name);
  return out;
}

Gains default_gains(const std::string& kind, const std::string& plant_model) {
  const ControllerKind k = controller_kind(kind);
  if (k.gains.empty()) return {};
  PlantConfig plant;
  plant.model = plant_model;
  Gains g = tuned_gains(k, describe_plant(plant));
  if (g.empty()) {
    std::string tuned;
    for (const auto& name : plant_model_names()) {
      PlantConfig other;
      other.model = name;
      if (describe_plant(other).baseline_gains.count(kind)) tuned += (tuned.empty() ? "" : ", ") + name;
    }
    throw std::invalid_argument("controller." + kind + ": no tuned gains for plant '" + plant_model + "' (tuned: " +
                                tuned + "); give every gain");
  }
  return g;
}

Gains simremus100_pid_gains() { return read_gains(pid_gain_table(), PidAutopilotConfig::simremus100()); }

Gains resolve_gains(const std::string& kind, const Gains& gains, const PlantConfig& plant) {
  const ControllerKind k = controller_kind(kind);
  const auto& rows = k.gains;
  for (const auto& [name, value] : gains) {
    (void)value;
    const bool known = std::any_of(rows.begin(), rows.end(), [&](const GainRow& row) { return name == row.name; });
    if (!known) {
      std::ostringstream msg;
      msg << "controller." << kind << "." << name << ": unknown gain";
      if (rows.empty() && !k.no_gains.empty()) msg << " (" << k.no_gains << ")";
      else msg << "; known: " << [&] {
          std::string all;
          for (const auto& row : rows) all += (all.empty() ? "" : ", ") + row.name;
          return all;
        }();
      throw std::invalid_argument(msg.str());
    }
  }
  Gains resolved = rows.empty() ? Gains{} : tuned_gains(k, describe_plant(plant));
  for (const auto& [name, value] : gains) resolved[name] = value;
  for (const auto& row : rows) {
    const auto it = resolved.find(row.name);
    if (it == resolved.end())
      throw std::invalid_argument("controller." + kind + "." + row.name +
                                  ": missing gain (no tuned default for plant '" + plant.model + "')");
    check_gain(row.rule, it->second, "controller." + kind + "." + row.name);
  }
  return resolved;
}

PidAutopilotConfig pid_config(const Gains& g, const PlantDescriptor& d, const Vector& rate_limit, double initial_rpm,
                              double feedforward_rpm) {
  const std::string kind = "pid";
  PidAutopilotConfig c;
  AutopilotIndices& ix = c.indices;
  ix.n_states = d.n_states();
  ix.n_inputs = d.n_inputs();
  ix.surge = state_named(d, kind, "u");
  ix.heave = state_named(d, kind, "w");
  ix.pitch_rate = state_named(d, kind, "q");
  ix.yaw_rate = state_named(d, kind, "r");
  ix.depth = state_named(d, kind, "z");
  ix.pitch = state_named(d, kind, "theta");
  ix.heading = state_named(d, kind, "psi");
  ix.rudder = input_named(d, kind, "delta_r");
  ix.stern = input_named(d, kind, "delta_s");
  ix.propeller = d.roles.thrust;
  apply_gains(pid_gain_table(), g, c);
  c.rudder_limit = plane_limit(d, ix.rudder);
  c.stern_limit = plane_limit(d, ix.stern);
  if (ix.propeller >= 0) {
    c.speed.initial = initial_rpm;
    c.speed.feedforward = feedforward_rpm;
    c.speed.rate_per_step = rate_limit[ix.propeller] * c.period;
    c.speed.limit = d.inputs[static_cast<std::size_t>(ix.propeller)].upper;
  }
  check_config(c, kind);
  return c;
}

SmcAutopilotConfig smc_config(const Gains& g, const PlantDescriptor& d, const Vector& rate_limit, double initial_rpm,
                              double feedforward_rpm) {
  const std::string kind = "smc";
  SmcAutopilotConfig c;
  c.n_states = d.n_states();
  c.n_inputs = d.n_inputs();
  c.surge = state_named(d, kind, "u");
  c.propeller = d.roles.thrust;
  // The channels' structure; their gains come from smc_gain_table() below (slots as the table's).
  const auto channel = [&](const char* input, std::vector<const char*> states, const char* reference) {
    SlidingModeChannelConfig ch;
    ch.input = input_named(d, kind, input);
    for (std::size_t i = 0; i < states.size(); ++i) {
      const int s = state_named(d, kind, states[i]);
      ch.states.push_back(s);
      ch.trim.push_back(0.0);  // straight and level: every slot's trim is 0 (depth tracked as an error)
      ch.wrap.push_back(d.states[static_cast<std::size_t>(s)].angle);
      if (std::string(states[i]) == reference) ch.reference_slot = static_cast<int>(i);
    }
    // The gains' slots, written from the table below.
    ch.k.assign(states.size(), 0.0);
    ch.s.assign(states.size(), 0.0);
    ch.error_limit.assign(states.size(), 0.0);
    ch.input_trim = 0.0;
    ch.limit = plane_limit(d, ch.input);
    return ch;
  };
  c.steering = channel("delta_r", {"v", "r", "psi"}, "psi");
  c.diving = channel("delta_s", {"w", "q", "theta", "z"}, "z");
  apply_gains(smc_gain_table(), g, c);
  if (c.propeller >= 0) {
    c.speed.initial = initial_rpm;
    c.speed.feedforward = feedforward_rpm;
    c.speed.rate_per_step = rate_limit[c.propeller] * c.period;
    c.speed.limit = d.inputs[static_cast<std::size_t>(c.propeller)].upper;
  }
  check_config(c, kind);
  return c;
}

void initial_references(const ControllerConfig& config, const PlantRoles& roles, Integrator& integrator,
                        double& depth, double& heading, double& speed) {
  const double now = integrator.executor().now();
  depth = roles.depth >= 0 ? integrator.state(roles.depth, now) : 0.0;
  heading = roles.heading >= 0 ? integrator.state(roles.heading, now) : 0.0;
  speed = roles.surge >= 0 ? integrator.state(roles.surge, now) : 0.0;
  for (const auto& objective : config.objectives) {
    const auto quadratic = std::dynamic_pointer_cast<QuadraticObjective>(objective);
    if (!quadratic) continue;
    for (std::size_t i = 0; i < quadratic->states().size(); ++i) {
      const int s = quadratic->states()[i];
      const double r = quadratic->references()[i];
      if (s == roles.depth) depth = r;
      if (s == roles.heading) heading = r;
      if (s == roles.surge) speed = r;
    }
  }
}

ControllerFactory make_controller_factory(const std::string& kind, const Gains& gains, const PlantConfig& plant,
                                          std::shared_ptr<UpdateTimes> times, const Scenario* scenario) {
  const ControllerKind k = controller_kind(kind);
  Gains resolved = resolve_gains(kind, gains, plant);
  if (!k.make)
    throw std::invalid_argument(k.unavailable.empty() ? "controller." + kind + ": the kind has no factory"
                                                      : k.unavailable);
  return k.make({kind, std::move(resolved), plant, scenario, std::move(times)});
}

namespace {

// The starting values a sampled baseline needs from the loop at its construction.
struct SampledStart {
  double depth = 0.0, heading = 0.0, speed = 0.0, initial_rpm = 0.0, feedforward = 0.0;
};

SampledStart sampled_start(const PlantDescriptor& d, Integrator& integrator, const ControllerConfig& config) {
  SampledStart s;
  initial_references(config, d.roles, integrator, s.depth, s.heading, s.speed);
  const int thrust = d.roles.thrust;
  const double now = integrator.executor().now();
  s.initial_rpm = thrust >= 0 ? integrator.input(thrust, now) : 0.0;
  s.feedforward = thrust >= 0 && config.u_f.size() > thrust ? config.u_f[thrust] : s.initial_rpm;
  return s;
}

ControllerKind odc_kind() {
  ControllerKind k;
  k.name = "odc";
  k.description = "objective directed control (the scenario's objectives, P and horizon)";
  k.sampled = false;
  k.no_gains = "objective directed control takes its settings from the scenario";
  k.make = [](const ControllerRequest& r) -> ControllerFactory {
    if (!r.times) return {};
    return [times = r.times](Integrator& integrator, Actuators& actuators, const StateSource& source,
                             const ControllerConfig& config) -> std::unique_ptr<ClosedLoopController> {
      return std::make_unique<TimedController>(
          std::make_unique<OdcController>(integrator, actuators, source, config), times, &integrator);
    };
  };
  return k;
}

// A sampled baseline's kind (PID, SMC): its law's config from the resolved gains and the
// plant's descriptor, flown by its closed-loop adapter on the inputs the config drives.
template <class Autopilot, class MakeConfig, class DrivenInputs>
ControllerKind sampled_baseline_kind(const char* name, const char* description, std::vector<GainRow> gains,
                                     MakeConfig make_config, DrivenInputs driven_inputs) {
  ControllerKind k;
  k.name = name;
  k.description = description;
  k.gains = std::move(gains);
  k.make = [name, make_config, driven_inputs](const ControllerRequest& r) -> ControllerFactory {
    const PlantDescriptor d = describe_plant(r.plant);
    return [name, make_config, driven_inputs, resolved = r.gains, d, times = r.times](
               Integrator& integrator, Actuators& actuators, const StateSource& source,
               const ControllerConfig& config) -> std::unique_ptr<ClosedLoopController> {
      const SampledStart s = sampled_start(d, integrator, config);
      const auto c = make_config(resolved, d, config.rate_limit, s.initial_rpm, s.feedforward);
      auto controller = std::make_unique<SampledBaseline<Autopilot>>(
          name, Autopilot(c), integrator, actuators, source, d.roles, driven_inputs(c), s.depth, s.heading, s.speed,
          times);
      controller->mirror_references(config.objectives);
      return controller;
    };
  };
  k.check = [make_config](const Gains& g, const PlantDescriptor& d, const Vector& rate_limit, double initial,
                          double preset) { make_config(g, d, rate_limit, initial, preset); };
  return k;
}

ControllerKind pid_kind() {
  return sampled_baseline_kind<PidAutopilot>(
      "pid", "PID autopilots in the structure of SIMremus100.m (heading, depth, speed)", gain_rows(pid_gain_table()),
      pid_config, [](const PidAutopilotConfig& c) {
        std::vector<int> driven = {c.indices.rudder, c.indices.stern};
        if (c.indices.propeller >= 0) driven.push_back(c.indices.propeller);
        return driven;
      });
}

ControllerKind smc_kind() {
  return sampled_baseline_kind<SmcAutopilot>(
      "smc", "sliding-mode autopilots after Healey and Lienard (1993), steering and diving",
      gain_rows(smc_gain_table()), smc_config, [](const SmcAutopilotConfig& c) {
        std::vector<int> driven = {c.steering.input, c.diving.input};
        if (c.propeller >= 0) driven.push_back(c.propeller);
        return driven;
      });
}

// Python's MPC: known to the core (a scenario may choose it, validation knows it), flown through
// the callback controller once Python supplies the factory at import.
ControllerKind mpc_kind() {
  ControllerKind k;
  k.name = "mpc";
  k.description = "linear time-varying MPC in Python (qsscontrol.mpc, OSQP) through the callback controller";
  k.needs_python = true;
  k.unavailable =
      "'mpc' runs in Python (qsscontrol.mpc, OSQP) through a Python controller; the C++ core cannot run it on its "
      "own: use qsscontrol.run";
  k.no_gains = "the MPC's settings are not gains: the core takes none";
  return k;
}

std::vector<ControllerKind> builtin_controller_kinds() { return {odc_kind(), pid_kind(), smc_kind(), mpc_kind()}; }

}  // namespace

}  // namespace qsscontrol::baselines
