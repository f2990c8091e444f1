#include "closed_loop.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "estimation/estimated_loop.hpp"
#include "scenario_validation.hpp"

namespace qsscontrol {

// Checks every rule of the safe envelope after every integrator and input event of any state
// (the controller's calculations happen there too) and at every sample time, on the exact
// state polynomials. A state's own events alone would not do: its quantised trajectory is a
// ramp, so it may cross a bound and go on for seconds without an event of its own. A check
// costs one polynomial evaluation per rule (4 for the AUV) against about 14 plant passes per
// event; a rule is recorded once, at its first violation.
class EnvelopeMonitor : public IntegratorObserver {
 public:
  EnvelopeMonitor(Integrator& qss, std::vector<EnvelopeRule> rules, EnvelopeAction action, std::vector<std::string> names,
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

  // With the truth apart from the controller's model (estimated_loop.hpp) the envelope is the
  // truth's: the vehicle, not what the controller believes of it. The truth then calls
  // check_all after each of its steps (and the sampler at each sample).
  void check_truth(const StateSource& truth) {
    truth_ = &truth;
    truth_x_.assign(static_cast<std::size_t>(truth.n_states()), 0.0);
  }

  void after_event(Integrator&, EventKind, int, double time) override { check_all(time); }

 private:
  void check(int r, double time) {
    if (violated_[r]) return;
    const EnvelopeRule& rule = rules_[r];
    if (truth_) truth_->state(time, truth_x_.data());
    const double value = truth_ ? truth_x_[static_cast<std::size_t>(rule.state)] : qss_.state(rule.state, time);
    if (value >= rule.lower && value <= rule.upper) return;
    violated_[r] = 1;
    EnvelopeViolation violation{r, time, value, std::vector<double>(static_cast<std::size_t>(qss_.n_states()))};
    if (truth_)
      violation.x = truth_x_;
    else
      qss_.states(time, violation.x.data());
    out_.push_back(std::move(violation));
    if (action_ == EnvelopeAction::Stop) throw SimulationError(describe_violation(rule, out_.back(), names_, units_));
  }

  Integrator& qss_;
  std::vector<EnvelopeRule> rules_;
  EnvelopeAction action_;
  std::vector<std::string> names_, units_;
  std::vector<char> violated_;
  std::vector<EnvelopeViolation>& out_;
  const StateSource* truth_ = nullptr;
  std::vector<double> truth_x_;
};

// Records the closed loop at fixed times: the exact state polynomials, the input ramps.
class ScenarioSampler : public Component {
 public:
  ScenarioSampler(Executor& executor, Integrator& qss, const ClosedLoopController& controller, const OdcController* odc,
                  const std::vector<std::shared_ptr<QuadraticObjective>>& objectives, const Guidance* guidance,
                  double period, double t_end, ScenarioResult& out)
      : executor_(executor), qss_(qss), controller_(controller), odc_(odc), objectives_(objectives), guidance_(guidance),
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
  // A run with a separate truth records the truth as x and the model beside it.
  void set_estimated(estimation::EstimatedLoop* loop) {
    estimated_ = loop;
    const std::size_t count = out_.t.capacity();
    out_.estimation.x_model.reserve(count * static_cast<std::size_t>(qss_.n_states()));
    if (loop->ekf()) out_.estimation.sigma.reserve(count * static_cast<std::size_t>(qss_.n_states()));
  }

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
    out_.x.resize(row + static_cast<std::size_t>(qss_.n_states()));  // within the reserved size
    if (estimated_) {
      estimated_->truth_state(time, out_.x.data() + row);
      estimated_->record_sample(time);
    } else {
      qss_.states(time, out_.x.data() + row);
    }
    for (int k = 0; k < qss_.n_inputs(); ++k) {
      out_.u.push_back(qss_.input(k, time));
      out_.u_dot.push_back(qss_.input_slope(k));
    }
    // Horizons are ODC's; another controller records 0.
    out_.horizon.push_back(odc_ ? odc_->last_horizon() : 0.0);
    if (odc_)
      for (double tau : odc_->last_horizons()) out_.objective_horizons.push_back(tau);
    else
      out_.objective_horizons.resize(out_.objective_horizons.size() + objectives_.size(), 0.0);
    out_.control_counts.push_back(controller_.calculations());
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
  Integrator& qss_;
  const ClosedLoopController& controller_;
  const OdcController* odc_;
  const std::vector<std::shared_ptr<QuadraticObjective>>& objectives_;
  const Guidance* guidance_;
  double period_, t_end_;
  ScenarioResult& out_;
  EnvelopeMonitor* envelope_ = nullptr;
  estimation::EstimatedLoop* estimated_ = nullptr;
  int id_ = -1;
  std::int64_t samples_ = 0;
};


Scenario complete_scenario(const Scenario& scenario, const PlantDescriptor& plant) {
  // Only fills what is left out; every size and value rule is validate_scenario's, which runs
  // on the result and names the key. A part it cannot fill yet (x0 of the wrong size, an
  // objective term in no state) is left for it to report.
  Scenario s = scenario;
  const int n = plant.n_states(), m = plant.n_inputs();
  const bool x0_usable = s.x0.size() == n && s.x0.allFinite();
  if (s.u0.size() == 0 && plant.trim && x0_usable) s.u0 = plant.trim(s.x0);
  if (s.u_f.size() == 0 && plant.trim && x0_usable) {
    // The trim of the state the objectives ask for: each reference put in its state.
    Vector target = s.x0;
    const auto names = plant.state_names();
    for (const auto& objective : s.objectives)
      for (std::size_t i = 0; i < objective.states.size() && i < objective.references.size(); ++i) {
        const auto found = std::find(names.begin(), names.end(), objective.states[i]);
        if (found != names.end() && std::isfinite(objective.references[i])) target[found - names.begin()] = objective.references[i];
      }
    s.u_f = plant.trim(target);
  }
  auto from_inputs = [&](Vector& v, double InputInfo::*field) {
    if (v.size() != 0) return;
    v.resize(m);
    for (int i = 0; i < m; ++i) v[i] = plant.inputs[i].*field;
  };
  from_inputs(s.rate_limit, &InputInfo::rate_limit);
  from_inputs(s.lower, &InputInfo::lower);
  from_inputs(s.upper, &InputInfo::upper);
  if (s.P.size() == 0) {
    Vector penalties(m);
    for (int i = 0; i < m; ++i) penalties[i] = plant.inputs[i].penalty;
    s.P = penalties.asDiagonal();
  }
  if (s.dq_min.size() == 0) {
    s.dq_min.resize(n);
    for (int i = 0; i < n; ++i) s.dq_min[i] = 0.3 * s.dq_rel * plant.states[i].scale;
  }
  return s;
}

int ClosedLoop::objective_named(const std::string& name) const {
  auto found = objective_index.find(name);
  if (found == objective_index.end()) throw std::invalid_argument("scenario: unknown objective '" + name + "'");
  return found->second;
}

double ClosedLoop::thrust_preset(double speed, double time) const {
  Vector x(qss->n_states());
  qss->states(time, x.data());
  x[descriptor.roles.surge] = speed;
  return descriptor.trim(x)[descriptor.roles.thrust];
}

ClosedLoop::ClosedLoop(const Scenario& s, std::size_t memory_budget, const ControllerFactory& make_controller)
    : descriptor((validate_plant_config(s.plant), describe_plant(s.plant))), plant(make_plant(s.plant)) {
  // The plant's values where the scenario leaves them out, then every value rule, once, with
  // the scenario's key paths (scenario_validation.cpp).
  scenario = complete_scenario(s, descriptor);
  validate_scenario(scenario, descriptor, memory_budget);
  const int n = plant->n_states();

  // The integrator of the scenario's method (validated above: a closed-loop one). Initial
  // angles in (-pi, pi]: 6.0 rad and 6.0 - 2 pi are the same heading.
  QssOptions qss_options;
  qss_options.dq_rel = Vector::Constant(n, scenario.dq_rel);
  qss_options.dq_min = scenario.dq_min;
  Vector x0 = scenario.x0;
  for (int i = 0; i < n; ++i)
    if (plant->is_angle(i) && std::isfinite(x0[i])) x0[i] = wrap_angle(x0[i]);
  qss = make_integrator(scenario.method, plant, executor, x0, scenario.u0, qss_options);
  if (scenario.profile) qss->set_profile(&profile);

  // The actuators, the state source and the controller, run by its driver.
  const ControllerConfig config = controller_config(scenario, *plant);
  for (std::size_t k = 0; k < config.objectives.size(); ++k) {
    objective_index[scenario.objectives[k].name] = static_cast<int>(k);
    quadratic.push_back(std::static_pointer_cast<QuadraticObjective>(config.objectives[k]));
  }
  actuators = std::make_unique<Actuators>(*qss, ActuatorLimits{config.rate_limit, config.lower, config.upper});
  source = std::make_unique<TrueState>(*qss);
  if (make_controller) {
    controller = make_controller(*qss, *actuators, *source, config);
    if (!controller) throw std::invalid_argument("scenario: the controller factory returned no controller");
  } else {
    // Validated for the scenario's controller.kind; this is ODC whatever the kind says.
    if (const std::string problem = odc_method_problem(scenario.method); !problem.empty())
      throw ScenarioValueError("quantum.method", problem);
    auto objective_directed = std::make_unique<OdcController>(*qss, *actuators, *source, config);
    odc = objective_directed.get();
    controller = std::move(objective_directed);
  }
  driver = std::make_unique<ControllerDriver>(*qss, *controller);
  // Truth and model apart (the estimation tables): attached after the driver, so that at the
  // start the controller's first inputs are what the truth reads.
  if (scenario.estimation.enabled())
    estimated = std::make_unique<estimation::EstimatedLoop>(scenario.estimation, scenario.plant, plant, descriptor,
                                                            *qss, *controller, x0, executor, result.estimation);

  // Reference changes, faults and reallocations, then guidance: the reference sources.
  time_events.attach(executor);
  add_scenario_events();
  if (!scenario.guidance.waypoints.empty())
    guidance = std::make_unique<Guidance>(*qss, *controller, descriptor, scenario.guidance);

  // What is recorded: samples, and the safe envelope.
  result.t_end = scenario.t_end;
  result.n_objectives = static_cast<int>(scenario.objectives.size());
  result.state_names = descriptor.state_names();
  result.input_names = descriptor.input_names();
  for (const auto& state : descriptor.states) result.state_units.push_back(state.unit);
  for (const auto& spec : scenario.objectives)
    for (const auto& state : spec.states) result.reference_labels.push_back(spec.name + "." + state);
  sampler = std::make_unique<ScenarioSampler>(executor, *qss, *controller, odc, quadratic, guidance.get(),
                                              scenario.sample_period, scenario.t_end, result);
  if (estimated) sampler->set_estimated(estimated.get());
  if (scenario.on_violation != EnvelopeAction::Ignore) {
    result.envelope_rules = descriptor.safe_envelope;
    envelope = std::make_unique<EnvelopeMonitor>(*qss, result.envelope_rules, scenario.on_violation,
                                                 result.state_names, result.state_units, result.envelope_violations);
    if (estimated) {
      envelope->check_truth(estimated->truth());
      estimated->set_after_step([monitor = envelope.get()](double time) { monitor->check_all(time); });
    } else {
      qss->add_observer(envelope.get());
    }
    sampler->set_envelope(envelope.get());
    envelope->check_all(executor.now());
  }
}

ClosedLoop::~ClosedLoop() = default;

void ClosedLoop::add_scenario_events() {
  const Scenario& s = scenario;
  const auto state_names = descriptor.state_names();
  const auto input_names = descriptor.input_names();
  const PlantRoles& roles = descriptor.roles;
  for (const auto& change : s.reference_changes) {
    const int k = objective_named(change.objective);
    const int state = index_of(state_names, change.state, "state");
    const auto& terms = s.objectives[k].states;
    if (std::find(terms.begin(), terms.end(), change.state) == terms.end())
      throw std::invalid_argument("scenario: objective '" + change.objective + "' has no term in " + change.state);
    if (!std::isfinite(change.value)) throw std::invalid_argument("scenario: reference change to a non-finite value");
    if (const ReferenceRange* range = descriptor.reference_range(state))
      if (change.value < range->lower || change.value > range->upper) {
        std::ostringstream msg;
        msg << "scenario: reference " << change.state << " = " << change.value << " is outside [" << range->lower
            << ", " << range->upper << "], " << range->reason;
        throw std::invalid_argument(msg.str());
      }
    // With the paper's P for n the penalty term outweighs the speed objective, so the
    // propeller settles at its preset level: u_f must follow the speed reference (the
    // feed-forward of section 4.1), as the waypoint guidance does.
    const bool feed_forward = state == roles.surge && roles.thrust >= 0 && descriptor.trim;
    time_events.add(change.time, [this, k, state, feed_forward, value = change.value](double t) {
      if (odc)
        odc->set_reference(k, state, value);  // the term of the named objective
      else
        controller->set_reference(state, value);
      if (feed_forward) controller->set_preset(descriptor.roles.thrust, thrust_preset(value, t));
      controller->update(t);
    });
  }
  for (const auto& fault : s.faults) {
    const int input = index_of(input_names, fault.input, "input");
    time_events.add(fault.time, [this, input, value = fault.value](double t) {
      actuators->fail(t, input, value);
      controller->input_failed(input);
      controller->update(t);
    });
  }
  if (!s.reallocations.empty() && !odc)
    throw std::invalid_argument("scenario: reallocations need objective directed control (actuator sets)");
  for (const auto& change : s.reallocations) {
    const int k = objective_named(change.objective);
    std::vector<int> inputs;
    for (const auto& name : change.actuators) inputs.push_back(index_of(input_names, name, "input"));
    time_events.add(change.time, [this, k, inputs](double t) {
      auto sets = odc->config().actuator_sets;
      sets[k] = inputs;
      odc->set_actuator_sets(sets);
      controller->update(t);
    });
  }
}

}  // namespace qsscontrol
