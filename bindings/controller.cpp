// Bindings of the controller's building blocks and of closed-loop scenario runs. Scenarios
// cross the boundary as plain dicts; the Python package gives them their dataclasses.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <optional>

#include "arrays.hpp"

#include "scenario.hpp"

namespace py = pybind11;
using namespace qsscontrol;
using qsscontrol::bindings::rows;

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

Scenario scenario_from_dict(const py::dict& d) {
  Scenario s;
  s.plant_variant = required<std::string>(d, "plant_variant");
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
  s.profile = required<bool>(d, "profile");
  return s;
}

py::dict scenario_to_dict(const Scenario& s) {
  py::dict d;
  d["plant_variant"] = s.plant_variant;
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
  d["t_end"] = s.t_end;
  d["sample_period"] = s.sample_period;
  d["reference_changes"] = py::list();
  d["faults"] = py::list();
  d["reallocations"] = py::list();
  d["waypoints"] = py::list();
  d["acceptance_radius"] = s.guidance.acceptance_radius;
  d["lookahead"] = s.guidance.lookahead;
  d["guidance_period"] = s.guidance.period;
  d["profile"] = s.profile;
  return d;
}

py::dict result_to_dict(const ScenarioResult& r) {
  py::dict out;
  out["t"] = py::array_t<double>(r.t.size(), r.t.data());
  out["x"] = rows(r.x, 12);
  out["u"] = rows(r.u, 6);
  out["u_dot"] = rows(r.u_dot, 6);
  out["horizon"] = py::array_t<double>(r.horizon.size(), r.horizon.data());
  out["objective_horizons"] = rows(r.objective_horizons, r.n_objectives);
  out["control_counts"] = py::array_t<std::int64_t>(r.control_counts.size(), r.control_counts.data());
  out["objective_values"] = rows(r.objective_values, r.n_objectives);
  out["reference_labels"] = r.reference_labels;
  out["references"] = rows(r.references, static_cast<py::ssize_t>(r.reference_labels.size()));
  out["waypoint_index"] = py::array_t<int>(r.waypoint_index.size(), r.waypoint_index.data());
  out["waypoint_reached_times"] = r.waypoint_reached_times;
  out["waypoint_reached_distances"] = r.waypoint_reached_distances;
  out["control_calculations"] = r.control_calculations;
  out["integrator_events"] = r.integrator_events;
  out["input_events"] = r.input_events;
  out["f_evaluations"] = r.f_evaluations;
  out["events_per_state"] = py::array_t<std::int64_t>(r.events_per_state.size(), r.events_per_state.data());
  out["wall_time"] = r.wall_time;
  out["qss2_fraction"] = r.qss2_fraction;
  out["control_fraction"] = r.control_fraction;
  out["executor_fraction"] = r.executor_fraction;
  return out;
}

py::dict run(const py::dict& scenario_dict) {
  const Scenario scenario = scenario_from_dict(scenario_dict);
  ScenarioRun runner(scenario);
  {
    py::gil_scoped_release release;
    runner.advance(scenario.t_end, qsscontrol::bindings::check_python_signals);
  }
  return result_to_dict(runner.result());
}

}  // namespace

void bind_controller(py::module_& m) {
  py::class_<ScenarioRun>(m, "ScenarioRun", "A closed-loop run advanced in pieces (for progress reports).")
      .def(py::init([](const py::dict& d) { return std::make_unique<ScenarioRun>(scenario_from_dict(d)); }),
           py::arg("scenario"))
      .def("advance",
           [](ScenarioRun& run, double until) {
             py::gil_scoped_release release;
             return run.advance(until, qsscontrol::bindings::check_python_signals);
           },
           py::arg("until"), "Runs every event up to min(until, t_end); returns the time reached.")
      .def_property_readonly("now", &ScenarioRun::now)
      .def_property_readonly("t_end", &ScenarioRun::t_end)
      .def("result", [](const ScenarioRun& run) { return result_to_dict(run.result()); });
  m.def("paper_scenario", [] { return scenario_to_dict(paper_scenario()); },
        "The paper's manoeuvre as a dict of plain values (the C++ definition).");
  m.def("run_scenario", &run, py::arg("scenario"), "Runs a closed-loop scenario given as a dict.");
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
