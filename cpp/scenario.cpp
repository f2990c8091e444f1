#include "scenario.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

#include "plants/npsauv.hpp"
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
  const double u_start = 1.1, u_ref = 1.5, z_start = 10.0;
  s.x0 = Vector::Zero(12);
  s.x0[NpsAuv::kU] = u_start;
  s.x0[NpsAuv::kZ] = z_start;
  s.u0 = Vector::Zero(6);
  s.u0[NpsAuv::kShaftSpeed] = NpsAuv::trim_rpm(u_start);
  s.objectives = {
      {"speed", {"u"}, {10.0}, {u_ref}, {"n"}},
      {"heading", {"psi"}, {2.0}, {0.9}, {"delta_r", "delta_b"}},
      {"depth", {"z", "q"}, {1.0, 3.0}, {z_start + 20.0, 0.0}, {"delta_s", "delta_bs", "delta_bp"}},
  };
  s.rate_limit = (Vector(6) << 0.2, 0.4, 0.2, 0.4, 0.4, 1.2).finished();
  s.lower = NpsAuv::input_lower();
  s.upper = NpsAuv::input_upper();
  s.P = (Vector(6) << 0.2, 0.1, 0.2, 0.1, 0.1, 0.001).finished().asDiagonal();
  s.u_f = Vector::Zero(6);
  s.u_f[NpsAuv::kShaftSpeed] = NpsAuv::trim_rpm(u_ref);
  s.dq_rel = 1e-3;
  // 0.3 dq_rel times the state scales: velocities 0.3 mm/s, rates 3e-5 rad/s, positions 3 mm,
  // angles 3e-4 rad. Small against the manoeuvre's tolerances, and an update rate of the
  // paper's order (tens of Hz); the rate grows as dQ^(-1/2).
  // Written out, not computed, so that scenario files show round numbers.
  s.dq_min = (Vector(12) << 3e-4, 3e-4, 3e-4, 3e-5, 3e-5, 3e-5, 3e-3, 3e-3, 3e-3, 3e-4, 3e-4, 3e-4).finished();
  s.horizon.policy = Horizon::Policy::Adaptive;
  s.horizon.length = 1.8;
  s.t_end = 300.0;
  s.sample_period = 0.1;
  return s;
}

namespace {

// Checks every rule of the safe envelope after every integrator and input event of any state
// (the controller's calculations happen there too) and at every sample time, on the exact
// state polynomials. A state's own events alone would not do: its quantised trajectory is a
// ramp, so it may cross a bound and go on for seconds without an event of its own. A check
// costs one polynomial evaluation per rule (4 for the AUV) against about 14 plant passes per
// event; a rule is recorded once, at its first violation.
class EnvelopeMonitor : public Qss2Observer {
 public:
  EnvelopeMonitor(Qss2& qss, std::vector<EnvelopeRule> rules, EnvelopeAction action, std::vector<std::string> names,
                  std::vector<std::string> units, std::vector<EnvelopeViolation>& out)
      : qss_(qss), rules_(std::move(rules)), action_(action), names_(std::move(names)), units_(std::move(units)),
        violated_(rules_.size(), 0), out_(out) {
    for (const auto& rule : rules_)
      if (rule.state < 0 || rule.state >= qss.n_states())
        throw std::invalid_argument("safe envelope: rule '" + rule.description + "' names no state");
    out_.reserve(rules_.size());
  }

  void check_all(double time) {
    for (std::size_t r = 0; r < rules_.size(); ++r) check(static_cast<int>(r), time);
  }

  void after_event(Qss2&, EventKind, int, double time) override { check_all(time); }

 private:
  void check(int r, double time) {
    if (violated_[r]) return;
    const EnvelopeRule& rule = rules_[r];
    const double value = qss_.state(rule.state, time);
    if (value >= rule.lower && value <= rule.upper) return;
    violated_[r] = 1;
    EnvelopeViolation violation{r, time, value, std::vector<double>(static_cast<std::size_t>(qss_.n_states()))};
    qss_.states(time, violation.x.data());
    out_.push_back(std::move(violation));
    if (action_ == EnvelopeAction::Stop) throw SimulationError(describe_violation(rule, out_.back(), names_, units_));
  }

  Qss2& qss_;
  std::vector<EnvelopeRule> rules_;
  EnvelopeAction action_;
  std::vector<std::string> names_, units_;
  std::vector<char> violated_;
  std::vector<EnvelopeViolation>& out_;
};

// Records the closed loop at fixed times: the exact state polynomials, the input ramps.
class ScenarioSampler : public Component {
 public:
  ScenarioSampler(Executor& executor, Qss2& qss, Controller& controller,
                  const std::vector<std::shared_ptr<QuadraticObjective>>& objectives, const Guidance* guidance,
                  double period, double t_end, ScenarioResult& out)
      : executor_(executor), qss_(qss), controller_(controller), objectives_(objectives), guidance_(guidance),
        period_(period), t_end_(t_end), out_(out) {
    id_ = executor.attach(*this, EventKind::Sample, 1);
    // Every array at its final size at once: what the memory budget was checked against, and
    // no doubling that would hold up to three times the samples while a vector grows.
    const std::size_t count = scenario_sample_count(t_end, period);
    std::size_t terms = 0;
    for (const auto& objective : objectives) terms += objective->references().size();
    out_.t.reserve(count);
    out_.x.reserve(count * qss.n_states());
    out_.u.reserve(count * qss.n_inputs());
    out_.u_dot.reserve(count * qss.n_inputs());
    out_.horizon.reserve(count);
    out_.control_counts.reserve(count);
    out_.objective_values.reserve(count * objectives.size());
    out_.objective_horizons.reserve(count * objectives.size());
    out_.references.reserve(count * terms);
    out_.waypoint_index.reserve(count);
    executor.schedule(id_, 0, executor.now());
  }

  void set_envelope(EnvelopeMonitor* envelope) { envelope_ = envelope; }

  void on_event(int, double time) override {
    record(time);
    if (envelope_) envelope_->check_all(time);
    ++samples_;
    // Every period, and t_end itself even when the period does not divide it.
    double next = std::min(samples_ * period_, t_end_);
    if (t_end_ - next < 1e-9 * period_) next = t_end_;  // no sliver of an interval before t_end
    executor_.schedule(id_, 0, time < t_end_ ? next : kNever);
  }

 private:
  void record(double time) {
    out_.t.push_back(time);
    const std::size_t row = out_.x.size();
    for (int i = 0; i < qss_.n_states(); ++i) out_.x.push_back(qss_.state(i, time));
    for (int k = 0; k < qss_.n_inputs(); ++k) {
      out_.u.push_back(qss_.input(k, time));
      out_.u_dot.push_back(qss_.input_slope(k));
    }
    out_.horizon.push_back(controller_.last_horizon());
    for (double tau : controller_.last_horizons()) out_.objective_horizons.push_back(tau);
    out_.control_counts.push_back(controller_.control_calculations());
    for (const auto& objective : objectives_) {
      const double* x = out_.x.data() + row;
      out_.objective_values.push_back(objective->value(x));
      for (std::size_t i = 0; i < objective->references().size(); ++i) {
        const double reference = objective->references()[i];
        // An angle's reference on the branch of the (unwrapped) state, so that state minus
        // reference is the wrapped error the objective uses.
        const double state = x[objective->states()[i]];
        out_.references.push_back(objective->angles()[i] ? state - wrap_angle(state - reference) : reference);
      }
    }
    out_.waypoint_index.push_back(guidance_ ? guidance_->active_waypoint() : -1);
  }

  Executor& executor_;
  Qss2& qss_;
  Controller& controller_;
  const std::vector<std::shared_ptr<QuadraticObjective>>& objectives_;
  const Guidance* guidance_;
  double period_, t_end_;
  ScenarioResult& out_;
  EnvelopeMonitor* envelope_ = nullptr;
  int id_ = -1;
  std::int64_t samples_ = 0;
};

}  // namespace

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
  config.horizon = s.horizon;
  return config;
}

struct ScenarioRun::State {
  Scenario scenario;
  std::shared_ptr<NpsAuv> plant;
  Executor executor;
  std::unique_ptr<Qss2> qss;
  Profile profile;
  std::vector<std::shared_ptr<QuadraticObjective>> quadratic;
  std::map<std::string, int> objective_index;
  std::unique_ptr<Controller> controller;
  TimeEvents time_events;
  std::unique_ptr<Guidance> guidance;
  ScenarioResult result;
  std::unique_ptr<ScenarioSampler> sampler;
  std::unique_ptr<EnvelopeMonitor> envelope;
  double wall_time = 0.0;

  State(const Scenario& s, std::size_t memory_budget);
  bool taken = false;
  int objective_named(const std::string& name) const {
    auto found = objective_index.find(name);
    if (found == objective_index.end()) throw std::invalid_argument("scenario: unknown objective '" + name + "'");
    return found->second;
  }
  QuadraticObjective* term_in(int state) const {
    for (const auto& objective : quadratic)
      if (std::find(objective->states().begin(), objective->states().end(), state) != objective->states().end())
        return objective.get();
    return nullptr;
  }
};

ScenarioRun::State::State(const Scenario& s, std::size_t memory_budget) : scenario(s) {
  // Every value rule, with the scenario's key paths (scenario_validation.cpp).
  validate_scenario(s, memory_budget);
  plant = std::make_shared<NpsAuv>(s.plant.variant.empty() ? std::string("toolbox") : s.plant.variant);
  const auto state_names = plant->state_names();
  const auto input_names = plant->input_names();
  const int n = plant->n_states();
  Qss2Options qss_options;
  qss_options.dq_rel = Vector::Constant(n, s.dq_rel);
  qss_options.dq_min = s.dq_min;
  // Initial angles in (-pi, pi]: 6.0 rad and 6.0 - 2 pi are the same heading.
  Vector x0 = s.x0;
  if (x0.size() == n)
    for (int i = 0; i < n; ++i)
      if (plant->is_angle(i) && std::isfinite(x0[i])) x0[i] = wrap_angle(x0[i]);
  qss = std::make_unique<Qss2>(plant, executor, x0, s.u0, qss_options);
  if (s.profile) qss->set_profile(&profile);

  const ControllerConfig config = controller_config(s, *plant);
  for (std::size_t k = 0; k < config.objectives.size(); ++k) {
    objective_index[s.objectives[k].name] = static_cast<int>(k);
    quadratic.push_back(std::static_pointer_cast<QuadraticObjective>(config.objectives[k]));
  }
  controller = std::make_unique<Controller>(*qss, config);

  time_events.attach(executor);
  for (const auto& change : s.reference_changes) {
    const int k = objective_named(change.objective);
    const int state = index_of(state_names, change.state, "state");
    time_events.add(change.time, [this, k, state, value = change.value](double t) {
      quadratic[k]->set_reference(state, value);
      // With the paper's P for n the penalty term outweighs the speed objective, so the
      // propeller settles at its preset level: u_f must follow the speed reference (the
      // feed-forward of section 4.1), as the waypoint guidance does.
      if (state == NpsAuv::kU) controller->set_preset(NpsAuv::kShaftSpeed, NpsAuv::trim_rpm(value));
      controller->solve(t);
    });
  }
  for (const auto& fault : s.faults) {
    const int input = index_of(input_names, fault.input, "input");
    time_events.add(fault.time, [this, input, value = fault.value](double t) {
      controller->fail_input(t, input, value);
      controller->solve(t);
    });
  }
  for (const auto& change : s.reallocations) {
    const int k = objective_named(change.objective);
    std::vector<int> actuators;
    for (const auto& name : change.actuators) actuators.push_back(index_of(input_names, name, "input"));
    time_events.add(change.time, [this, k, actuators](double t) {
      auto sets = controller->config().actuator_sets;
      sets[k] = actuators;
      controller->set_actuator_sets(sets);
      controller->solve(t);
    });
  }
  if (!s.guidance.waypoints.empty()) {
    GuidanceTargets targets{term_in(NpsAuv::kU), term_in(NpsAuv::kPsi), term_in(NpsAuv::kZ)};
    guidance = std::make_unique<Guidance>(*qss, *controller, targets, s.guidance);
  }

  result.t_end = s.t_end;
  result.n_objectives = static_cast<int>(s.objectives.size());
  for (const auto& spec : s.objectives)
    for (const auto& state : spec.states) result.reference_labels.push_back(spec.name + "." + state);
  sampler = std::make_unique<ScenarioSampler>(executor, *qss, *controller, quadratic, guidance.get(), s.sample_period,
                                              s.t_end, result);
  if (s.on_violation != EnvelopeAction::Ignore) {
    result.envelope_rules = plant->safe_envelope();
    envelope = std::make_unique<EnvelopeMonitor>(*qss, result.envelope_rules, s.on_violation, state_names,
                                                 plant->state_units(), result.envelope_violations);
    qss->add_observer(envelope.get());
    sampler->set_envelope(envelope.get());
    envelope->check_all(executor.now());
  }
}

ScenarioRun::ScenarioRun(const Scenario& scenario, std::size_t memory_budget)
    : state_(std::make_unique<State>(scenario, memory_budget)) {}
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
  result.control_calculations = st.controller->control_calculations();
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

ScenarioResult run_scenario(const Scenario& scenario, std::size_t memory_budget) {
  ScenarioRun run(scenario, memory_budget);
  run.advance(scenario.t_end);
  return run.take_result();
}

}  // namespace qsscontrol
