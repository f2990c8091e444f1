#include "scenario.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

#include "closed_loop.hpp"
#include "controllers/controller_registry.hpp"
#include "scenario_validation.hpp"
#include "simulation.hpp"

namespace qsscontrol {

int index_of(const std::vector<std::string>& names, const std::string& name, const char* what) {
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return static_cast<int>(i);
  std::ostringstream msg;
  msg << "unknown " << what << " '" << name << "'; known: ";
  for (std::size_t i = 0; i < names.size(); ++i) msg << (i ? ", " : "") << names[i];
  throw std::invalid_argument(msg.str());
}

Scenario paper_scenario() {
  Scenario s;
  s.plant = {"npsauv", "toolbox", {}};
  const PlantDescriptor nps = describe_plant(s.plant);
  const auto states = nps.state_names();
  const int u = index_of(states, "u", "state"), z = index_of(states, "z", "state");
  const double u_start = 1.1, u_ref = 1.5, z_start = 10.0;
  s.x0 = Vector::Zero(nps.n_states());
  s.x0[u] = u_start;
  s.x0[z] = z_start;
  s.u0 = nps.trim(s.x0);
  s.objectives = {
      {"speed", {"u"}, {10.0}, {u_ref}, {"n"}},
      {"heading", {"psi"}, {2.0}, {0.9}, {"delta_r", "delta_b"}},
      {"depth", {"z", "q"}, {1.0, 3.0}, {z_start + 20.0, 0.0}, {"delta_s", "delta_bs", "delta_bp"}},
  };
  // The paper's limits, rate limits and penalties, as the descriptor holds them.
  const int m = nps.n_inputs();
  s.rate_limit.resize(m);
  s.lower.resize(m);
  s.upper.resize(m);
  Vector penalties(m);
  for (int i = 0; i < m; ++i) {
    s.rate_limit[i] = nps.inputs[i].rate_limit;
    s.lower[i] = nps.inputs[i].lower;
    s.upper[i] = nps.inputs[i].upper;
    penalties[i] = nps.inputs[i].penalty;
  }
  s.P = penalties.asDiagonal();
  Vector target = s.x0;
  target[u] = u_ref;
  s.u_f = nps.trim(target);
  s.dq_rel = 1e-3;
  // 0.3 dq_rel times the state scales: velocities 0.3 mm/s, rates 3e-5 rad/s, positions 3 mm,
  // angles 3e-4 rad. Small against the manoeuvre's tolerances, and an update rate of the
  // paper's order (tens of Hz); the rate grows as dQ^(-1/2).
  // Written out, not computed, so that scenario files show round numbers.
  s.dq_min = (Vector(12) << 3e-4, 3e-4, 3e-4, 3e-5, 3e-5, 3e-5, 3e-3, 3e-3, 3e-3, 3e-4, 3e-4, 3e-4).finished();
  s.horizon.policy = Horizon::Policy::Adaptive;
  s.horizon.length = Horizon::kDefaultLength;
  s.t_end = 300.0;
  s.sample_period = 0.1;
  return s;
}

EnvelopeAction envelope_action(const std::string& name) {
  if (name == "ignore") return EnvelopeAction::Ignore;
  if (name == "warn") return EnvelopeAction::Warn;
  if (name == "stop") return EnvelopeAction::Stop;
  throw std::invalid_argument("scenario: unknown envelope action '" + name + "'; known: ignore, warn, stop");
}

std::string envelope_action_name(EnvelopeAction action) {
  switch (action) {
    case EnvelopeAction::Ignore:
      return "ignore";
    case EnvelopeAction::Warn:
      return "warn";
    case EnvelopeAction::Stop:
      return "stop";
  }
  throw std::invalid_argument("scenario: unknown envelope action value");
}

std::string describe_violation(const EnvelopeRule& rule, const EnvelopeViolation& violation,
                               const std::vector<std::string>& state_names,
                               const std::vector<std::string>& state_units) {
  std::ostringstream msg;
  msg.precision(6);
  const auto unit = [&](int i) {
    return static_cast<std::size_t>(i) < state_units.size() && !state_units[i].empty() ? " " + state_units[i] : "";
  };
  const bool below = violation.value < rule.lower;
  msg << "safe envelope left at t = " << violation.time << " s: " << rule.description << ": "
      << state_names[rule.state] << " = " << violation.value << unit(rule.state) << " ("
      << (below ? "lower bound " : "upper bound ") << (below ? rule.lower : rule.upper) << unit(rule.state)
      << "); state:";
  for (std::size_t i = 0; i < violation.x.size(); ++i)
    msg << (i ? ", " : " ") << state_names[i] << " = " << violation.x[i] << unit(static_cast<int>(i));
  return msg.str();
}


std::size_t scenario_sample_count(double t_end, double sample_period) {
  // As ScenarioSampler schedules them: 0, period, 2 period, ..., and t_end; one spare.
  return static_cast<std::size_t>(std::floor(t_end / sample_period + 1e-9)) + 2;
}

std::size_t scenario_sample_bytes(const Scenario& s) {
  std::size_t terms = 0;
  for (const auto& objective : s.objectives) terms += objective.states.size();
  const std::size_t doubles = 1 + static_cast<std::size_t>(s.x0.size()) + 2 * static_cast<std::size_t>(s.u0.size()) +
                              1 + 2 * s.objectives.size() + terms;  // t, x, u, u_dot, horizon, tau and value
                                                                      // per objective, references
  return sizeof(double) * doubles + sizeof(std::int64_t) + sizeof(int);  // control_counts, waypoint_index
}

ControllerConfig controller_config(const Scenario& s, const Plant& plant) {
  const auto state_names = plant.state_names();
  const auto input_names = plant.input_names();
  ControllerConfig config;
  for (std::size_t k = 0; k < s.objectives.size(); ++k) {
    const ObjectiveSpec& spec = s.objectives[k];
    for (std::size_t j = 0; j < k; ++j)
      if (s.objectives[j].name == spec.name) throw std::invalid_argument("scenario: two objectives named '" + spec.name + "'");
    std::vector<int> states, actuators;
    std::vector<bool> angles;
    for (const auto& name : spec.states) {
      states.push_back(index_of(state_names, name, "state"));
      angles.push_back(plant.is_angle(states.back()));
    }
    for (const auto& name : spec.actuators) actuators.push_back(index_of(input_names, name, "input"));
    config.objectives.push_back(std::make_shared<QuadraticObjective>(spec.name, states, spec.weights, spec.references, angles));
    config.actuator_sets.push_back(actuators);
  }
  config.rate_limit = s.rate_limit;
  config.lower = s.lower;
  config.upper = s.upper;
  config.P = s.P;
  config.u_f = s.u_f;
  config.series_terms = s.series_terms;
  config.boundary_layer = s.boundary_layer;
  config.gradient = s.gradient;
  config.envelope_guard = s.envelope_guard;
  config.guard_lookahead = s.guard_lookahead;
  config.horizon = s.horizon;
  return config;
}

namespace {

// The factory of a run: the one given, else the scenario's controller.kind. The registry's
// factory is built when the closed loop calls it, after validate_scenario, so that a bad gain
// is reported as a ScenarioValueError with its key path rather than by the registry itself.
ControllerFactory chosen_factory(const Scenario& s, const ControllerFactory& given) {
  if (given) return given;
  // An unknown kind is left to validate_scenario, which names it by its key.
  const auto kind = baselines::find_controller_kind(s.controller.kind);
  if (kind && !kind->sampled) return given;  // the loop's own objective directed control
  if (kind && !kind->make) throw ScenarioValueError("controller.kind", kind->unavailable);
  return [choice = s.controller, scenario = std::make_shared<const Scenario>(s)](
             Integrator& integrator, Actuators& actuators, const StateSource& source, const ControllerConfig& config) {
    return baselines::make_controller_factory(choice.kind, choice.gains, scenario->plant, nullptr, scenario.get())(
        integrator, actuators, source, config);
  };
}

}  // namespace

// The run's state is the assembled closed loop.
struct ScenarioRun::State : ClosedLoop {
  using ClosedLoop::ClosedLoop;
};

ScenarioRun::ScenarioRun(const Scenario& scenario, std::size_t memory_budget, const ControllerFactory& make_controller)
    : state_(std::make_unique<State>(scenario, memory_budget, chosen_factory(scenario, make_controller))) {}
ScenarioRun::~ScenarioRun() = default;

double ScenarioRun::now() const { return state_->executor.now(); }
double ScenarioRun::t_end() const { return state_->scenario.t_end; }

double ScenarioRun::advance(double until, const std::function<void()>& poll) {
  if (std::isnan(until)) throw std::invalid_argument("ScenarioRun::advance: the time is NaN");
  State& st = *state_;
  if (st.taken) throw std::logic_error("ScenarioRun::advance: the result has been taken; the run cannot go on");
  const double stop = std::min(until, st.scenario.t_end);
  const auto started = std::chrono::steady_clock::now();
  std::int64_t events = 0;
  while (st.executor.step(stop))
    if (poll && ++events % Simulation::kPollEvents == 0) poll();
  st.executor.set_now(std::max(st.executor.now(), stop));
  st.wall_time += std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return stop;
}

ScenarioResult ScenarioRun::take_result() {
  State& st = *state_;
  if (st.taken) throw std::logic_error("ScenarioRun::take_result: the result has been taken already");
  st.taken = true;
  ScenarioResult result = std::move(st.result);
  result.wall_time = st.wall_time;
  result.control_calculations = st.controller->calculations();
  result.integrator_events = st.executor.counters().per_kind[static_cast<int>(EventKind::Integrator)];
  result.input_events = st.qss->input_events();
  result.f_evaluations = st.qss->f_evaluations();
  result.events_per_state = st.qss->events_per_state();
  if (st.guidance) {
    result.waypoint_reached_times = st.guidance->reached_times();
    result.waypoint_reached_distances = st.guidance->reached_distances();
  }
  if (st.scenario.profile && result.wall_time > 0.0) {
    result.qss2_fraction = st.profile.qss2 / result.wall_time;
    result.control_fraction = st.profile.control / result.wall_time;
    result.executor_fraction = std::max(0.0, 1.0 - result.qss2_fraction - result.control_fraction);
  }
  return result;
}

ScenarioResult run_scenario(const Scenario& scenario, std::size_t memory_budget,
                            const ControllerFactory& make_controller) {
  ScenarioRun run(scenario, memory_budget, make_controller);
  run.advance(scenario.t_end);
  return run.take_result();
}

}  // namespace qsscontrol
