// A closed-loop scenario: the NPS AUV II under objective directed control, with reference
// changes, actuator faults and reallocations as time events. Runs without Python.
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "controller.hpp"
#include "guidance.hpp"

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

struct Scenario {
  std::string plant_variant = "toolbox";
  Vector x0;  // 12 states
  Vector u0;  // 6 inputs, paper order
  std::vector<ObjectiveSpec> objectives;
  Vector rate_limit, lower, upper, u_f;
  Matrix P;
  double dq_rel = 1e-3;
  Vector dq_min;
  Horizon horizon;
  int series_terms = 0;
  double t_end = 300.0;
  double sample_period = 0.1;
  std::vector<ReferenceChange> reference_changes;
  std::vector<InputFault> faults;
  std::vector<Reallocation> reallocations;
  // Waypoint guidance; none when empty. It sets the references of the terms in u, psi and z.
  GuidanceConfig guidance;
  bool profile = true;
};

// The paper's section 4 manoeuvre, with our default quantum and horizon (adaptive, T = 1.8 s).
Scenario paper_scenario();

// The controller a scenario describes (quadratic objectives by name, limits, P, horizon).
ControllerConfig controller_config(const Scenario& scenario, const Plant& plant);

struct ScenarioResult {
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
  std::int64_t control_calculations = 0;
  std::int64_t integrator_events = 0;
  std::int64_t input_events = 0;
  std::int64_t f_evaluations = 0;
  std::vector<std::int64_t> events_per_state;
  double wall_time = 0.0;
  double t_end = 0.0;
  // Share of the wall time in QSS2 model updates, control calculations and the executor.
  double qss2_fraction = 0.0, control_fraction = 0.0, executor_fraction = 0.0;
};

// A run that can be advanced in pieces (for progress reports); the pieces change nothing.
class ScenarioRun {
 public:
  explicit ScenarioRun(const Scenario& scenario);
  ~ScenarioRun();
  ScenarioRun(const ScenarioRun&) = delete;
  ScenarioRun& operator=(const ScenarioRun&) = delete;
  // Runs every event up to min(until, t_end); returns the time reached. `poll` as for
  // Simulation::run.
  double advance(double until, const std::function<void()>& poll = {});
  double now() const;
  double t_end() const;
  ScenarioResult result() const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

ScenarioResult run_scenario(const Scenario& scenario);

// Lookup of names in the plant, with errors that list what exists.
int index_of(const std::vector<std::string>& names, const std::string& name, const char* what);

}  // namespace qsscontrol
