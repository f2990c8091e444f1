// A closed-loop scenario: a registered plant (the NPS AUV II by default) under objective
// directed control, with reference changes, actuator faults and reallocations as time events.
// Runs without Python; closed_loop.hpp assembles it.
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "controllers/odc/odc_controller.hpp"
#include "estimation/estimation_config.hpp"
#include "guidance.hpp"
#include "plant_descriptor.hpp"

namespace qsscontrol {

struct ObjectiveSpec {
  std::string name;
  std::vector<std::string> states;
  std::vector<double> weights;
  std::vector<double> references;
  std::vector<std::string> actuators;  // the actuator set a_k
};

struct ReferenceChange {
  double time;
  std::string objective;
  std::string state;
  double value;
};

struct InputFault {  // the input sticks at `value` and leaves every actuator set
  double time;
  std::string input;
  double value;
};

struct Reallocation {  // objective gets a new actuator set
  double time;
  std::string objective;
  std::vector<std::string> actuators;
};

// What a run does when the state leaves the plant's safe envelope (Plant::safe_envelope).
enum class EnvelopeAction { Ignore, Warn, Stop };
EnvelopeAction envelope_action(const std::string& name);  // "ignore", "warn" or "stop"
std::string envelope_action_name(EnvelopeAction action);

// The [controller] kind of a scenario and its [controller.<kind>] gains (flat names, over the
// vehicle's tuned defaults; controllers/controller_registry.hpp lists them). "odc" (the
// default): objective directed control from the scenario's objectives, no gains; "pid", "smc":
// the baselines, built by make_controller_factory. "mpc" is accepted by validation (its table
// lives in Python, qsscontrol.mpc) but the core cannot run it without a factory from Python.
struct ControllerChoice {
  std::string kind = "odc";
  std::map<std::string, double> gains;
};

struct Scenario {
  // The [plant] table: model (registry name, default "npsauv"), variant (empty: the model's
  // default), named parameters.
  PlantConfig plant;
  Vector x0;  // one value per state of the plant
  // One value per input; empty: the plant's trim at x0. Empty rate_limit, lower, upper, P,
  // u_f or dq_min: the plant descriptor's (u_f: the trim at the references), see
  // complete_scenario in closed_loop.hpp.
  Vector u0;
  std::vector<ObjectiveSpec> objectives;
  Vector rate_limit, lower, upper, u_f;
  Matrix P;
  double dq_rel = 1e-3;
  Vector dq_min;
  // [quantum] method: a registered QSS method (qss/methods.hpp); a closed loop needs one that
  // follows input ramps (QSS2).
  std::string method = "qss2";
  Horizon horizon;
  int series_terms = 0;
  // The slope rule (ControllerConfig): a boundary layer half the penalty's curvature
  // wide, the gradient where the free response will be after tau. The paper's own rule is
  // boundary_layer = 0 with the Current gradient.
  double boundary_layer = 0.5;
  ControllerConfig::Gradient gradient = ControllerConfig::Gradient::Predicted;
  // The plant's safe envelope as a constraint on the slopes (ControllerConfig::envelope_guard).
  bool envelope_guard = true;
  double guard_lookahead = ControllerConfig::kDefaultGuardLookahead;
  double t_end = 300.0;
  double sample_period = 0.1;
  std::vector<ReferenceChange> reference_changes;
  std::vector<InputFault> faults;
  std::vector<Reallocation> reallocations;
  // Waypoint guidance; none when empty. It sets the references of the terms in u, psi and z.
  GuidanceConfig guidance;
  // Warn: record the first violation of each rule of the safe envelope; Stop: also end the
  // run there with a SimulationError; Ignore: do not check.
  EnvelopeAction on_violation = EnvelopeAction::Warn;
  bool profile = true;
  // Which controller flies the scenario (ScenarioRun builds it unless given a factory).
  ControllerChoice controller;
  // [truth], [current], [sensors.<name>], [estimator]: a truth apart from the controller's
  // model (estimation/estimated_loop.hpp). None of them (the default): the paper's loop.
  estimation::EstimationSettings estimation;
};

// The paper's section 4 manoeuvre, with our default quantum and horizon (adaptive,
// T = Horizon::kDefaultLength).
Scenario paper_scenario();

// The controller a scenario describes (quadratic objectives by name, limits, P, horizon).
ControllerConfig controller_config(const Scenario& scenario, const Plant& plant);

// The first time the run left one rule of the safe envelope. The state is checked at each of
// its own integrator events (and at the start): it is then at most one quantum beyond the
// bound, so a breach shallower than one quantum may go unreported.
struct EnvelopeViolation {
  int rule;               // index into ScenarioResult::envelope_rules
  double time;            // [s]
  double value;           // the rule's state then
  std::vector<double> x;  // the full state then
};

struct ScenarioResult {
  std::vector<std::string> state_names, state_units, input_names;  // the plant's
  std::vector<double> t;
  std::vector<double> x, u, u_dot;  // row-major (len(t), n) / (len(t), m)
  std::vector<double> horizon;      // tau of the last control calculation before each sample (largest over objectives)
  std::vector<double> objective_horizons;  // (len(t), n_objectives): tau per objective
  std::vector<std::int64_t> control_counts;  // control calculations so far, at each sample
  int n_objectives = 0;
  std::vector<double> objective_values;  // (len(t), n_objectives)
  std::vector<std::string> reference_labels;  // "objective.state", one per objective term
  std::vector<double> references;        // (len(t), number of terms); angles on the state's branch
  std::vector<int> waypoint_index;       // the active waypoint at each sample (-1: no guidance)
  std::vector<double> waypoint_reached_times;
  std::vector<double> waypoint_reached_distances;
  std::vector<EnvelopeRule> envelope_rules;  // the plant's (empty when not checked)
  std::vector<EnvelopeViolation> envelope_violations;  // in the order they happened
  std::int64_t control_calculations = 0;
  std::int64_t integrator_events = 0;
  std::int64_t input_events = 0;
  std::int64_t f_evaluations = 0;
  std::vector<std::int64_t> events_per_state;
  double wall_time = 0.0;
  double t_end = 0.0;
  // Share of the wall time in QSS2 model updates, control calculations and the executor.
  double qss2_fraction = 0.0, control_fraction = 0.0, executor_fraction = 0.0;
  // With a separate truth (Scenario::estimation): x above is the truth's; the model, the
  // covariance, the measurements and the innovations are here.
  estimation::EstimationRecord estimation;
};

// The samples a scenario records (every sample_period from 0, and t_end) and the bytes each
// takes in the result: what the memory budget is checked against before a run starts.
std::size_t scenario_sample_count(double t_end, double sample_period);
std::size_t scenario_sample_bytes(const Scenario& scenario);

// Builds the controller of a closed loop from its components and the scenario's controller
// settings (objectives, actuator sets, P, u_f, horizon). Empty: objective directed control.
using ControllerFactory = std::function<std::unique_ptr<ClosedLoopController>(
    Integrator& integrator, Actuators& actuators, const StateSource& source, const ControllerConfig& config)>;

// A run that can be advanced in pieces (for progress reports); the pieces change nothing.
class ScenarioRun {
 public:
  // make_controller given: it builds the controller (whatever scenario.controller says); empty:
  // the scenario's controller.kind from the controller registry ("odc": OdcController; a
  // sampled kind: its factory with controller.gains; a kind whose factory Python supplies, such
  // as "mpc", without it: ScenarioValueError).
  // memory_budget in bytes, 0: default_memory_budget() (simulation.hpp). A run whose samples
  // would take more is refused here with MemoryBudgetError, before anything runs.
  explicit ScenarioRun(const Scenario& scenario, std::size_t memory_budget = 0,
                       const ControllerFactory& make_controller = {});
  ~ScenarioRun();
  ScenarioRun(const ScenarioRun&) = delete;
  ScenarioRun& operator=(const ScenarioRun&) = delete;
  // Runs every event up to min(until, t_end); returns the time reached. `poll` as for
  // Simulation::run.
  double advance(double until, const std::function<void()>& poll = {});
  double now() const;
  double t_end() const;
  // The result, moved out (no copy of the samples); the run cannot go on afterwards.
  ScenarioResult take_result();

 private:
  struct State;
  std::unique_ptr<State> state_;
};

ScenarioResult run_scenario(const Scenario& scenario, std::size_t memory_budget = 0,
                            const ControllerFactory& make_controller = {});

// "safe envelope left at t = ... s: <rule>: z = -0.01 m (bound 0 m); state u = ..., ..."
std::string describe_violation(const EnvelopeRule& rule, const EnvelopeViolation& violation,
                               const std::vector<std::string>& state_names,
                               const std::vector<std::string>& state_units);

// Lookup of names in the plant, with errors that list what exists.
int index_of(const std::vector<std::string>& names, const std::string& name, const char* what);

}  // namespace qsscontrol
