// A closed-loop scenario: the NPS AUV II under objective directed control, with reference
// changes, actuator faults and reallocations as time events. Runs without Python.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "controller.hpp"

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
  bool profile = true;
};

// The paper's section 4 manoeuvre, with our default quantum and horizon.
Scenario paper_scenario();

struct ScenarioResult {
  std::vector<double> t;
  std::vector<double> x, u, u_dot;  // row-major (len(t), n) / (len(t), m)
  std::vector<double> horizon;      // tau of the last control calculation before each sample
  std::vector<double> objective_values;  // (len(t), number of objectives)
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

ScenarioResult run_scenario(const Scenario& scenario);

// Lookup of names in the plant, with errors that list what exists.
int index_of(const std::vector<std::string>& names, const std::string& name, const char* what);

}  // namespace qsscontrol
