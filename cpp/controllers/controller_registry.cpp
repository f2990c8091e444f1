#include "controllers/controller_registry.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "controllers/odc/odc_controller.hpp"

namespace qsscontrol::baselines {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// What a gain may be: any finite value, >= 0, > 0, +-1, 0 or 1 (a switch), > 0 or +inf.
enum class Rule { Any, NonNegative, Positive, Sign, Switch, PositiveOrInf };

struct GainSpec {
  const char* name;
  Rule rule;
};

const std::vector<GainSpec>& pid_specs() {
  static const std::vector<GainSpec> specs = {
      {"period", Rule::Positive},
      {"heading_ref_omega", Rule::Positive},
      {"heading_ref_zeta", Rule::Positive},
      {"heading_ref_rate_limit", Rule::Positive},
      {"heading_lambda", Rule::NonNegative},
      {"heading_kd", Rule::NonNegative},
      {"nomoto_gain", Rule::Positive},
      {"nomoto_time", Rule::Positive},
      {"rudder_sign", Rule::Sign},
      {"depth_filter_omega", Rule::Positive},
      {"depth_kp", Rule::NonNegative},
      {"depth_integral_time", Rule::PositiveOrInf},
      {"depth_gradient_gain", Rule::NonNegative},
      {"steep_ratio", Rule::NonNegative},
      {"pitch_command_limit", Rule::Positive},
      {"pitch_kp", Rule::NonNegative},
      {"pitch_kd", Rule::NonNegative},
      {"pitch_ki", Rule::NonNegative},
      {"stern_sign", Rule::Sign},
      {"speed.kp", Rule::NonNegative},
      {"speed.ki", Rule::NonNegative},
      {"speed.toolbox_dither", Rule::Switch},
      {"anti_windup", Rule::Switch},
  };
  return specs;
}

constexpr int kSteering = 3, kDiving = 4;  // (v, r, psi), (w, q, theta, z)

const std::vector<GainSpec>& smc_specs() {
  static const std::vector<GainSpec> specs = [] {
    // Names outlive the vector: kept in a static list of strings.
    static std::vector<std::string> names;
    std::vector<std::pair<std::string, Rule>> list = {{"period", Rule::Positive}};
    for (const auto& [channel, size] : {std::pair<std::string, int>{"steering", kSteering}, {"diving", kDiving}}) {
      for (int i = 0; i < size; ++i) list.emplace_back(channel + ".k" + std::to_string(i), Rule::Any);
      for (int i = 0; i < size; ++i) list.emplace_back(channel + ".s" + std::to_string(i), Rule::Any);
      list.emplace_back(channel + ".s_dot_b", Rule::Any);
      list.emplace_back(channel + ".eta", Rule::NonNegative);
      list.emplace_back(channel + ".phi", Rule::Positive);
      for (int i = 0; i < size; ++i) list.emplace_back(channel + ".error_limit" + std::to_string(i), Rule::NonNegative);
    }
    list.emplace_back("speed.kp", Rule::NonNegative);
    list.emplace_back("speed.ki", Rule::NonNegative);
    names.reserve(list.size());
    std::vector<GainSpec> out;
    for (const auto& [name, rule] : list) {
      names.push_back(name);
      out.push_back({nullptr, rule});
    }
    for (std::size_t i = 0; i < out.size(); ++i) out[i].name = names[i].c_str();
    return out;
  }();
  return specs;
}

const std::vector<GainSpec>& specs_of(const std::string& kind) {
  static const std::vector<GainSpec> none;
  if (kind == "pid") return pid_specs();
  if (kind == "smc") return smc_specs();
  if (kind == "odc") return none;
  std::ostringstream msg;
  msg << "controller.kind: unknown controller '" << kind << "'; known: odc, pid, smc";
  throw std::invalid_argument(msg.str());
}

// The tuned gains, printed by scripts/tuning/pid_design.py and smc_design.py (pole placement
// on the exact linearisation at 1.5 m/s straight and level; docs/baselines.md).
Gains pid_defaults(const std::string& model) {
  Gains g = {
      {"period", 0.05},
      {"heading_ref_omega", 0.15},
      {"heading_ref_zeta", 1.0},
      {"heading_ref_rate_limit", 0.087266462599716474},
      {"heading_lambda", 0.15},
      {"depth_filter_omega", 0.1},
      {"depth_integral_time", kInf},
      {"steep_ratio", 0.176},
      {"pitch_command_limit", 0.52359877559829882},
      {"speed.kp", 0.0},
      {"speed.ki", 0.0},
      {"speed.toolbox_dither", 0.0},
      {"anti_windup", 1.0},
  };
  if (model == "npsauv") {
    // scripts/tuning/pid_design.py npsauv (pole placement at 1.5 m/s; docs/baselines.md)
    g.insert({
        {"heading_kd", 1.8798763369738087},
        {"nomoto_gain", 0.3347573401392156},
        {"nomoto_time", 4.799793894956348},
        {"rudder_sign", -1.0},
        {"depth_kp", 0.0625},
        {"depth_gradient_gain", 0.24},
        {"pitch_kp", 4.994997973486357},
        {"pitch_kd", 4.0883214988092975},
        {"pitch_ki", 0.37851205929499765},
        {"stern_sign", -1.0},
    });
  } else if (model == "remus100") {
    // scripts/tuning/pid_design.py remus100 (pole placement at 1.5 m/s; docs/baselines.md)
    g.insert({
        {"heading_kd", 0.5},
        {"nomoto_gain", 0.793331580879207},
        {"nomoto_time", 1.0000000000000107},
        {"rudder_sign", 1.0},
        {"depth_kp", 0.0625},
        {"depth_gradient_gain", 0.24},
        {"pitch_kp", 0.3224782764274054},
        {"pitch_kd", 0.23961832855866333},
        {"pitch_ki", 0.09004008709159005},
        {"stern_sign", -1.0},
    });
  } else {
    return {};
  }
  return g;
}

Gains smc_defaults(const std::string& model) {
  Gains g = {{"period", 0.05}, {"speed.kp", 0.0}, {"speed.ki", 0.0}};
  if (model == "npsauv") {
    // scripts/tuning/smc_design.py npsauv (Healey-Lienard design at 1.5 m/s; docs/baselines.md)
    g.insert({
        {"steering.k0", 0.9136294623064295},
        {"steering.k1", -1.2864942261787489},
        {"steering.k2", 0.0},
        {"steering.s0", 0.13585837278704277},
        {"steering.s1", 0.822244571598546},
        {"steering.s2", 0.5526810717044511},
        {"steering.s_dot_b", -0.07345894176993611},
        {"steering.eta", 0.03},
        {"steering.phi", 0.1},
        {"steering.error_limit0", 0.0},
        {"steering.error_limit1", 0.0},
        {"steering.error_limit2", 0.3},
        {"diving.k0", -1.8549659829843137},
        {"diving.k1", 0.4483586698281221},
        {"diving.k2", -0.488218278546355},
        {"diving.k3", 0.0},
        {"diving.s0", -0.16173086047611973},
        {"diving.s1", 0.8034267612953486},
        {"diving.s2", 0.5690202534942058},
        {"diving.s3", -0.0675612249556704},
        {"diving.s_dot_b", -0.09519533124186318},
        {"diving.eta", 0.03},
        {"diving.phi", 0.1},
        {"diving.error_limit0", 0.0},
        {"diving.error_limit1", 0.0},
        {"diving.error_limit2", 0.0},
        {"diving.error_limit3", 3.0},
    });
  } else if (model == "remus100") {
    // scripts/tuning/smc_design.py remus100 (Healey-Lienard design at 1.5 m/s; docs/baselines.md)
    g.insert({
        {"steering.k0", -0.5786044170387585},
        {"steering.k1", 0.34486013323400494},
        {"steering.k2", 0.0},
        {"steering.s0", 0.6789510874861886},
        {"steering.s1", 0.18697726793234465},
        {"steering.s2", 0.7099752968081905},
        {"steering.s_dot_b", 0.061088870196565295},
        {"steering.eta", 0.03},
        {"steering.phi", 0.1},
        {"steering.error_limit0", 0.0},
        {"steering.error_limit1", 0.0},
        {"steering.error_limit2", 0.3},
        {"diving.k0", -0.021177015068225974},
        {"diving.k1", 0.48446040583203137},
        {"diving.k2", 0.5329446238337591},
        {"diving.k3", 0.0},
        {"diving.s0", -0.1311709853971763},
        {"diving.s1", 0.6761880498679754},
        {"diving.s2", 0.717646898214581},
        {"diving.s3", -0.1026977277677995},
        {"diving.s_dot_b", -0.7283214816059018},
        {"diving.eta", 0.03},
        {"diving.phi", 0.1},
        {"diving.error_limit0", 0.0},
        {"diving.error_limit1", 0.0},
        {"diving.error_limit2", 0.0},
        {"diving.error_limit3", 3.0},
    });
  } else {
    return {};
  }
  return g;
}

void check_value(const std::string& kind, const GainSpec& spec, double v) {
  const std::string key = "controller." + kind + "." + spec.name;
  auto fail = [&](const char* what) {
    std::ostringstream msg;
    msg << key << " must be " << what << ", got " << v;
    throw std::invalid_argument(msg.str());
  };
  if (std::isnan(v)) fail("a number");
  switch (spec.rule) {
    case Rule::Any:
      if (!std::isfinite(v)) fail("finite");
      break;
    case Rule::NonNegative:
      if (!std::isfinite(v) || v < 0.0) fail(">= 0 and finite");
      break;
    case Rule::Positive:
      if (!std::isfinite(v) || v <= 0.0) fail("> 0 and finite");
      break;
    case Rule::Sign:
      if (v != 1.0 && v != -1.0) fail("1 or -1");
      break;
    case Rule::Switch:
      if (v != 0.0 && v != 1.0) fail("0 or 1");
      break;
    case Rule::PositiveOrInf:
      if (!(v > 0.0)) fail("> 0 (inf: off)");
      break;
  }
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

std::vector<std::string> controller_kinds() { return {"odc", "pid", "smc"}; }

std::vector<std::string> gain_names(const std::string& kind) {
  std::vector<std::string> out;
  for (const auto& spec : specs_of(kind)) out.emplace_back(spec.name);
  return out;
}

Gains default_gains(const std::string& kind, const std::string& plant_model) {
  specs_of(kind);  // unknown kind
  if (kind == "odc") return {};
  Gains g = kind == "pid" ? pid_defaults(plant_model) : smc_defaults(plant_model);
  if (g.empty())
    throw std::invalid_argument("controller." + kind + ": no tuned gains for plant '" + plant_model +
                                "' (tuned: npsauv, remus100); give every gain");
  return g;
}

Gains simremus100_pid_gains() {
  const PidAutopilotConfig c = PidAutopilotConfig::simremus100();
  return {
      {"period", c.period},
      {"heading_ref_omega", c.heading_ref_omega},
      {"heading_ref_zeta", c.heading_ref_zeta},
      {"heading_ref_rate_limit", c.heading_ref_rate_limit},
      {"heading_lambda", c.heading_lambda},
      {"heading_kd", c.heading_kd},
      {"nomoto_gain", c.nomoto_gain},
      {"nomoto_time", c.nomoto_time},
      {"rudder_sign", c.rudder_sign},
      {"depth_filter_omega", c.depth_filter_omega},
      {"depth_kp", c.depth_kp},
      {"depth_integral_time", c.depth_integral_time},
      {"depth_gradient_gain", c.depth_gradient_gain},
      {"steep_ratio", c.steep_ratio},
      {"pitch_command_limit", c.pitch_command_limit},
      {"pitch_kp", c.pitch_kp},
      {"pitch_kd", c.pitch_kd},
      {"pitch_ki", c.pitch_ki},
      {"stern_sign", c.stern_sign},
      {"speed.kp", c.speed.kp},
      {"speed.ki", c.speed.ki},
      {"speed.toolbox_dither", c.speed.toolbox_dither ? 1.0 : 0.0},
      {"anti_windup", c.anti_windup ? 1.0 : 0.0},
  };
}

Gains resolve_gains(const std::string& kind, const Gains& gains, const PlantConfig& plant) {
  const auto& specs = specs_of(kind);
  for (const auto& [name, value] : gains) {
    (void)value;
    const bool known = std::any_of(specs.begin(), specs.end(), [&](const GainSpec& s) { return name == s.name; });
    if (!known) {
      std::ostringstream msg;
      msg << "controller." << kind << "." << name << ": unknown gain";
      if (kind == "odc") msg << " (objective directed control takes its settings from the scenario)";
      else msg << "; known: " << [&] {
          std::string all;
          for (const auto& s : specs) all += (all.empty() ? "" : ", ") + std::string(s.name);
          return all;
        }();
      throw std::invalid_argument(msg.str());
    }
  }
  Gains resolved = kind == "pid" ? pid_defaults(plant.model) : kind == "smc" ? smc_defaults(plant.model) : Gains{};
  for (const auto& [name, value] : gains) resolved[name] = value;
  for (const auto& spec : specs) {
    const auto it = resolved.find(spec.name);
    if (it == resolved.end())
      throw std::invalid_argument("controller." + kind + "." + spec.name + ": missing gain (no tuned default for plant '" +
                                  plant.model + "')");
    check_value(kind, spec, it->second);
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
  const auto at = [&](const char* name) { return g.at(name); };
  c.period = at("period");
  c.heading_ref_omega = at("heading_ref_omega");
  c.heading_ref_zeta = at("heading_ref_zeta");
  c.heading_ref_rate_limit = at("heading_ref_rate_limit");
  c.heading_lambda = at("heading_lambda");
  c.heading_kd = at("heading_kd");
  c.nomoto_gain = at("nomoto_gain");
  c.nomoto_time = at("nomoto_time");
  c.rudder_sign = at("rudder_sign");
  c.rudder_limit = plane_limit(d, ix.rudder);
  c.depth_filter_omega = at("depth_filter_omega");
  c.depth_kp = at("depth_kp");
  c.depth_integral_time = at("depth_integral_time");
  c.depth_gradient_gain = at("depth_gradient_gain");
  c.steep_ratio = at("steep_ratio");
  c.pitch_command_limit = at("pitch_command_limit");
  c.pitch_kp = at("pitch_kp");
  c.pitch_kd = at("pitch_kd");
  c.pitch_ki = at("pitch_ki");
  c.stern_sign = at("stern_sign");
  c.stern_limit = plane_limit(d, ix.stern);
  c.anti_windup = at("anti_windup") != 0.0;
  if (ix.propeller >= 0) {
    c.speed.initial = initial_rpm;
    c.speed.feedforward = feedforward_rpm;
    c.speed.kp = at("speed.kp");
    c.speed.ki = at("speed.ki");
    c.speed.rate_per_step = rate_limit[ix.propeller] * c.period;
    c.speed.limit = d.inputs[static_cast<std::size_t>(ix.propeller)].upper;
    c.speed.toolbox_dither = at("speed.toolbox_dither") != 0.0;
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
  c.period = g.at("period");
  const auto channel = [&](const std::string& title, const char* input, std::vector<const char*> states,
                           const char* reference) {
    SlidingModeChannelConfig ch;
    ch.input = input_named(d, kind, input);
    for (std::size_t i = 0; i < states.size(); ++i) {
      const int s = state_named(d, kind, states[i]);
      ch.states.push_back(s);
      ch.trim.push_back(0.0);  // straight and level: every slot's trim is 0 (depth tracked as an error)
      ch.k.push_back(g.at(title + ".k" + std::to_string(i)));
      ch.s.push_back(g.at(title + ".s" + std::to_string(i)));
      ch.wrap.push_back(d.states[static_cast<std::size_t>(s)].angle);
      ch.error_limit.push_back(g.at(title + ".error_limit" + std::to_string(i)));
      if (std::string(states[i]) == reference) ch.reference_slot = static_cast<int>(i);
    }
    ch.s_dot_b = g.at(title + ".s_dot_b");
    ch.eta = g.at(title + ".eta");
    ch.phi = g.at(title + ".phi");
    ch.input_trim = 0.0;
    ch.limit = plane_limit(d, ch.input);
    return ch;
  };
  c.steering = channel("steering", "delta_r", {"v", "r", "psi"}, "psi");
  c.diving = channel("diving", "delta_s", {"w", "q", "theta", "z"}, "z");
  if (c.propeller >= 0) {
    c.speed.initial = initial_rpm;
    c.speed.feedforward = feedforward_rpm;
    c.speed.kp = g.at("speed.kp");
    c.speed.ki = g.at("speed.ki");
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
                                          std::shared_ptr<UpdateTimes> times) {
  const Gains resolved = resolve_gains(kind, gains, plant);
  if (kind == "odc") {
    if (!times) return {};
    return [times](Integrator& integrator, Actuators& actuators, const StateSource& source,
                   const ControllerConfig& config) -> std::unique_ptr<ClosedLoopController> {
      return std::make_unique<TimedController>(
          std::make_unique<OdcController>(integrator, actuators, source, config), times, &integrator);
    };
  }
  const PlantDescriptor d = describe_plant(plant);
  return [kind, resolved, d, times](Integrator& integrator, Actuators& actuators, const StateSource& source,
                                    const ControllerConfig& config) -> std::unique_ptr<ClosedLoopController> {
    double depth = 0.0, heading = 0.0, speed = 0.0;
    initial_references(config, d.roles, integrator, depth, heading, speed);
    const int thrust = d.roles.thrust;
    const double now = integrator.executor().now();
    const double initial_rpm = thrust >= 0 ? integrator.input(thrust, now) : 0.0;
    const double feedforward = thrust >= 0 && config.u_f.size() > thrust ? config.u_f[thrust] : initial_rpm;
    if (kind == "pid") {
      const PidAutopilotConfig c = pid_config(resolved, d, config.rate_limit, initial_rpm, feedforward);
      std::vector<int> driven = {c.indices.rudder, c.indices.stern};
      if (c.indices.propeller >= 0) driven.push_back(c.indices.propeller);
      auto pid = std::make_unique<PidController>("pid", PidAutopilot(c), integrator, actuators, source, d.roles,
                                                 std::move(driven), depth, heading, speed, times);
      pid->mirror_references(config.objectives);
      return pid;
    }
    const SmcAutopilotConfig c = smc_config(resolved, d, config.rate_limit, initial_rpm, feedforward);
    std::vector<int> driven = {c.steering.input, c.diving.input};
    if (c.propeller >= 0) driven.push_back(c.propeller);
    auto smc = std::make_unique<SmcController>("smc", SmcAutopilot(c), integrator, actuators, source, d.roles,
                                               std::move(driven), depth, heading, speed, times);
    smc->mirror_references(config.objectives);
    return smc;
  };
}

}  // namespace qsscontrol::baselines
