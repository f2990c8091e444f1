// Bindings of the controller's building blocks and of closed-loop scenario runs. Scenarios
// cross the boundary as plain dicts; the Python package gives them their dataclasses.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <atomic>
#include <optional>

#include "arrays.hpp"

#include "scenario.hpp"
#include "simulation.hpp"

namespace py = pybind11;
using namespace qsscontrol;
using qsscontrol::bindings::take;
using qsscontrol::bindings::take_rows;

namespace {


template <class T>
T required(const py::dict& d, const char* key) {
  if (!d.contains(key)) throw std::invalid_argument(std::string("scenario: missing key '") + key + "'");
  try {
    return d[key].cast<T>();
  } catch (const py::cast_error&) {
    throw std::invalid_argument(std::string("scenario: key '") + key + "' has the wrong type");
  }
}

template <class T>
T optional_key(const py::dict& d, const char* key, T fallback) {
  return d.contains(key) ? required<T>(d, key) : fallback;
}

Scenario scenario_from_dict(const py::dict& d) {
  Scenario s;
  // The plant: `plant_variant` as before, `plant_model` and `plant_parameters` optional.
  s.plant.model = optional_key<std::string>(d, "plant_model", "npsauv");
  s.plant.variant = required<std::string>(d, "plant_variant");
  s.plant.parameters = optional_key<std::map<std::string, double>>(d, "plant_parameters", {});
  s.x0 = required<Vector>(d, "x0");
  s.u0 = required<Vector>(d, "u0");
  for (const auto& item : required<py::list>(d, "objectives")) {
    const py::dict o = item.cast<py::dict>();
    s.objectives.push_back({required<std::string>(o, "name"), required<std::vector<std::string>>(o, "states"),
                            required<std::vector<double>>(o, "weights"), required<std::vector<double>>(o, "references"),
                            required<std::vector<std::string>>(o, "actuators")});
  }
  s.rate_limit = required<Vector>(d, "rate_limit");
  s.lower = required<Vector>(d, "lower");
  s.upper = required<Vector>(d, "upper");
  s.u_f = required<Vector>(d, "u_f");
  s.P = required<Matrix>(d, "P");
  s.dq_rel = required<double>(d, "dq_rel");
  s.dq_min = required<Vector>(d, "dq_min");
  s.horizon.policy = horizon_policy(required<std::string>(d, "horizon_policy"));
  s.horizon.length = required<double>(d, "horizon_length");
  s.horizon.max_length = required<double>(d, "horizon_max_length");
  s.series_terms = required<int>(d, "series_terms");
  s.boundary_layer = required<double>(d, "boundary_layer");
  s.gradient = gradient_point(required<std::string>(d, "gradient"));
  s.envelope_guard = required<bool>(d, "envelope_guard");
  s.t_end = required<double>(d, "t_end");
  s.sample_period = required<double>(d, "sample_period");
  for (const auto& item : required<py::list>(d, "reference_changes")) {
    const py::dict e = item.cast<py::dict>();
    s.reference_changes.push_back({required<double>(e, "time"), required<std::string>(e, "objective"),
                                   required<std::string>(e, "state"), required<double>(e, "value")});
  }
  for (const auto& item : required<py::list>(d, "faults")) {
    const py::dict e = item.cast<py::dict>();
    s.faults.push_back({required<double>(e, "time"), required<std::string>(e, "input"), required<double>(e, "value")});
  }
  for (const auto& item : required<py::list>(d, "reallocations")) {
    const py::dict e = item.cast<py::dict>();
    s.reallocations.push_back({required<double>(e, "time"), required<std::string>(e, "objective"),
                               required<std::vector<std::string>>(e, "actuators")});
  }
  for (const auto& item : required<py::list>(d, "waypoints")) {
    const py::dict w = item.cast<py::dict>();
    s.guidance.waypoints.push_back({required<double>(w, "x"), required<double>(w, "y"), required<double>(w, "z"),
                                    required<double>(w, "speed")});
  }
  s.guidance.acceptance_radius = required<double>(d, "acceptance_radius");
  s.guidance.lookahead = required<double>(d, "lookahead");
  s.guidance.period = required<double>(d, "guidance_period");
  s.guidance.crab_gain = required<double>(d, "crab_gain");
  s.on_violation = envelope_action(required<std::string>(d, "envelope_on_violation"));
  s.profile = required<bool>(d, "profile");
  return s;
}

py::dict scenario_to_dict(const Scenario& s) {
  py::dict d;
  d["plant_variant"] = s.plant.variant;
  d["plant_model"] = s.plant.model;
  d["plant_parameters"] = s.plant.parameters;
  d["x0"] = s.x0;
  d["u0"] = s.u0;
  py::list objectives;
  for (const auto& o : s.objectives) {
    py::dict od;
    od["name"] = o.name;
    od["states"] = o.states;
    od["weights"] = o.weights;
    od["references"] = o.references;
    od["actuators"] = o.actuators;
    objectives.append(od);
  }
  d["objectives"] = objectives;
  d["rate_limit"] = s.rate_limit;
  d["lower"] = s.lower;
  d["upper"] = s.upper;
  d["u_f"] = s.u_f;
  d["P"] = s.P;
  d["dq_rel"] = s.dq_rel;
  d["dq_min"] = s.dq_min;
  d["horizon_policy"] = horizon_policy_name(s.horizon.policy);
  d["horizon_length"] = s.horizon.length;
  d["horizon_max_length"] = s.horizon.max_length;
  d["series_terms"] = s.series_terms;
  d["boundary_layer"] = s.boundary_layer;
  d["gradient"] = gradient_point_name(s.gradient);
  d["envelope_guard"] = s.envelope_guard;
  d["t_end"] = s.t_end;
  d["sample_period"] = s.sample_period;
  d["reference_changes"] = py::list();
  d["faults"] = py::list();
  d["reallocations"] = py::list();
  d["waypoints"] = py::list();
  d["acceptance_radius"] = s.guidance.acceptance_radius;
  d["lookahead"] = s.guidance.lookahead;
  d["guidance_period"] = s.guidance.period;
  d["crab_gain"] = s.guidance.crab_gain;
  d["envelope_on_violation"] = envelope_action_name(s.on_violation);
  d["profile"] = s.profile;
  return d;
}

// The sample arrays move into numpy (no copy); the small lists are converted.
py::dict result_to_dict(ScenarioResult&& r) {
  const auto terms = static_cast<py::ssize_t>(r.reference_labels.size());
  // The plant's sizes, from the result (any registered plant).
  const auto n = static_cast<py::ssize_t>(r.state_names.size());
  const auto m = static_cast<py::ssize_t>(r.input_names.size());
  py::dict out;
  out["state_names"] = r.state_names;
  out["input_names"] = r.input_names;
  out["t"] = take(std::move(r.t));
  out["x"] = take_rows(std::move(r.x), n);
  out["u"] = take_rows(std::move(r.u), m);
  out["u_dot"] = take_rows(std::move(r.u_dot), m);
  out["horizon"] = take(std::move(r.horizon));
  out["objective_horizons"] = take_rows(std::move(r.objective_horizons), r.n_objectives);
  out["control_counts"] = take(std::move(r.control_counts));
  out["objective_values"] = take_rows(std::move(r.objective_values), r.n_objectives);
  out["reference_labels"] = r.reference_labels;
  out["references"] = take_rows(std::move(r.references), terms);
  out["waypoint_index"] = take(std::move(r.waypoint_index));
  out["waypoint_reached_times"] = r.waypoint_reached_times;
  out["waypoint_reached_distances"] = r.waypoint_reached_distances;
  // Each violation with its rule, the full state and the message a stopped run would raise.
  py::list violations;
  for (const auto& v : r.envelope_violations) {
    const EnvelopeRule& rule = r.envelope_rules[v.rule];
    py::dict vd;
    vd["rule"] = rule.description;
    vd["state"] = r.state_names[rule.state];
    vd["lower"] = rule.lower;
    vd["upper"] = rule.upper;
    vd["time"] = v.time;
    vd["value"] = v.value;
    vd["x"] = v.x;
    vd["message"] = describe_violation(rule, v, r.state_names, r.state_units);
    violations.append(vd);
  }
  out["envelope_violations"] = violations;
  out["control_calculations"] = r.control_calculations;
  out["integrator_events"] = r.integrator_events;
  out["input_events"] = r.input_events;
  out["f_evaluations"] = r.f_evaluations;
  out["events_per_state"] = take(std::move(r.events_per_state));
  out["wall_time"] = r.wall_time;
  out["qss2_fraction"] = r.qss2_fraction;
  out["control_fraction"] = r.control_fraction;
  out["executor_fraction"] = r.executor_fraction;
  return out;
}

// A ScenarioRun as Python sees it. advance() releases the GIL, so without a guard two Python
// threads could step the same executor at once (garbage states, hangs). A flag taken with an
// atomic exchange, never waited on: the second caller gets an error at once, and no lock is
// held across the GIL (which could deadlock).
class GuardedScenarioRun {
 public:
  GuardedScenarioRun(const Scenario& scenario, std::size_t memory_budget) : run_(scenario, memory_budget) {}

  double advance(double until) {
    const Busy busy(busy_);
    py::gil_scoped_release release;
    return run_.advance(until, qsscontrol::bindings::check_python_signals);
  }
  // The first call moves the result out of the run (no copy); later calls return the same dict.
  py::dict result() {
    const Busy busy(busy_);
    if (!result_) result_ = result_to_dict(run_.take_result());
    return *result_;
  }
  double now() const { return run_.now(); }
  double t_end() const { return run_.t_end(); }

 private:
  struct Busy {
    explicit Busy(std::atomic<bool>& flag) : flag_(flag) {
      if (flag_.exchange(true)) throw std::runtime_error("ScenarioRun is already running in another thread");
    }
    ~Busy() { flag_.store(false); }
    Busy(const Busy&) = delete;
    Busy& operator=(const Busy&) = delete;
    std::atomic<bool>& flag_;
  };
  ScenarioRun run_;
  std::atomic<bool> busy_{false};
  std::optional<py::dict> result_;
};

py::dict run(const py::dict& scenario_dict, std::size_t memory_budget) {
  const Scenario scenario = scenario_from_dict(scenario_dict);
  ScenarioRun runner(scenario, memory_budget);
  {
    py::gil_scoped_release release;
    runner.advance(scenario.t_end, qsscontrol::bindings::check_python_signals);
  }
  return result_to_dict(runner.take_result());
}

// (samples, bytes per sample) of a scenario's result, as ScenarioRun checks them against the
// memory budget: the Python validation uses the same figures.
std::pair<std::size_t, std::size_t> scenario_record(double t_end, double sample_period, int n_objectives,
                                                    int n_terms, int n_states, int n_inputs) {
  if (!(t_end > 0.0) || !(sample_period > 0.0) || !std::isfinite(t_end / sample_period) || n_objectives < 0 ||
      n_terms < 0 || n_states < 1 || n_inputs < 1)
    throw std::invalid_argument("scenario_record: t_end, sample_period > 0, counts >= 0, sizes >= 1");
  Scenario s;
  s.x0 = Vector::Zero(n_states);
  s.u0 = Vector::Zero(n_inputs);
  s.objectives.resize(static_cast<std::size_t>(n_objectives));
  if (n_objectives > 0) s.objectives.front().states.resize(static_cast<std::size_t>(n_terms));
  return {scenario_sample_count(t_end, sample_period), scenario_sample_bytes(s)};
}

}  // namespace

// For the other binding files (bindings/baselines.cpp runs scenarios under other controllers).
namespace qsscontrol::bindings {
Scenario scenario_from_python(const py::dict& d) { return scenario_from_dict(d); }
py::dict scenario_result_to_python(ScenarioResult&& r) { return result_to_dict(std::move(r)); }
}  // namespace qsscontrol::bindings

void bind_controller(py::module_& m) {
  py::class_<GuardedScenarioRun>(m, "ScenarioRun",
                                 "A closed-loop run advanced in pieces (for progress reports). One thread at a time: "
                                 "a call while another thread advances it raises RuntimeError.")
      .def(py::init([](const py::dict& d, std::size_t memory_budget) {
             return std::make_unique<GuardedScenarioRun>(scenario_from_dict(d), memory_budget);
           }),
           py::arg("scenario"), py::arg("memory_budget") = 0)
      .def("advance", &GuardedScenarioRun::advance, py::arg("until"),
           "Runs every event up to min(until, t_end); returns the time reached.")
      .def_property_readonly("now", &GuardedScenarioRun::now)
      .def_property_readonly("t_end", &GuardedScenarioRun::t_end)
      .def("result", &GuardedScenarioRun::result,
           "The result (its arrays moved out of the run, no copy); the run cannot go on afterwards.");
  m.def("paper_scenario", [] { return scenario_to_dict(paper_scenario()); },
        "The paper's manoeuvre as a dict of plain values (the C++ definition).");
  m.def("run_scenario", &run, py::arg("scenario"), py::arg("memory_budget") = 0,
        "Runs a closed-loop scenario given as a dict; memory_budget in bytes, 0 for the default.");
  m.def("scenario_record", &scenario_record, py::arg("t_end"), py::arg("sample_period"), py::arg("n_objectives"),
        py::arg("n_terms"), py::arg("n_states") = 12, py::arg("n_inputs") = 6,
        "(samples, bytes per sample) of a scenario's result, as the memory budget counts them (the plant's sizes "
        "default to the NPS AUV's).");
  m.def("gamma_exact",
        [](const Matrix& A, const Matrix& B, double tau, const std::optional<Matrix>& E) {
          return Controller::gamma_exact(A, B, tau, E ? &*E : nullptr);
        },
        py::arg("A"), py::arg("B"), py::arg("tau"), py::arg("E") = py::none(),
        "Gamma(tau) = int_0^tau e^{A s} ds B (or E Gamma) by the controller's scaling and squaring.");
  m.def("adaptive_horizons",
        [](const Matrix& A, const Matrix& B, const std::vector<std::vector<int>>& term_states,
           const std::vector<std::vector<int>>& actuator_sets, double length, double max_length) {
          Horizon h;
          h.policy = Horizon::Policy::Adaptive;
          h.length = length;
          h.max_length = max_length;
          return Controller::adaptive_horizons(A, B, term_states, actuator_sets, h);
        },
        py::arg("A"), py::arg("B"), py::arg("term_states"), py::arg("actuator_sets"), py::arg("length"),
        py::arg("max_length"), "The adaptive policy's tau per objective for the linear model (A, B).");
  m.def("gamma", &Controller::gamma, py::arg("A"), py::arg("B"), py::arg("tau"), py::arg("terms"),
        "Gamma(tau) = sum_{k<terms} A^k tau^(k+1)/(k+1)! B.");
}
