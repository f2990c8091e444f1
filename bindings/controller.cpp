// Bindings of the controller's building blocks and of closed-loop scenario runs. The scenario
// structures are bound field by field; the Python package gives them their dataclasses.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <atomic>
#include <optional>
#include <sstream>

#include "arrays.hpp"

#include "closed_loop.hpp"
#include "controllers/odc/series.hpp"
#include "scenario.hpp"
#include "scenario_validation.hpp"
#include "simulation.hpp"

namespace py = pybind11;
using namespace qsscontrol;

py::dict estimation_record_to_dict(qsscontrol::estimation::EstimationRecord&& r);  // bindings/estimation.cpp
using qsscontrol::bindings::take;
using qsscontrol::bindings::take_rows;

namespace {


// An enum field as its name, refused with the names there are (and a near miss) otherwise.
template <class Enum>
Enum named(const std::string& name, const char* what, const std::vector<std::string>& names,
           Enum (*parse)(const std::string&)) {
  if (std::find(names.begin(), names.end(), name) == names.end())
    throw std::invalid_argument("unknown " + std::string(what) + " '" + name + "'" + suggest_name(name, names));
  return parse(name);
}

const std::vector<std::string> kHorizonPolicies{"adaptive", "literal", "fixed", "at_least"};
const std::vector<std::string> kGradientPoints{"predicted", "current"};
const std::vector<std::string> kEnvelopeActions{"warn", "stop", "ignore"};

ControllerConfig::Gradient parse_gradient(const std::string& name) { return gradient_point(name); }
Horizon::Policy parse_policy(const std::string& name) { return horizon_policy(name); }
EnvelopeAction parse_action(const std::string& name) { return envelope_action(name); }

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
  out["estimation"] = estimation_record_to_dict(std::move(r.estimation));
  return out;
}

// A Python exception raised inside a run (a PythonPlant's f, a registered model's trim, Ctrl-C)
// keeps its type and traceback; the note says when in the run it came (the plant's own note
// gives the state). Called with the GIL held.
void note_run_time(py::error_already_set& error, double now) {
  std::ostringstream note;
  note.precision(10);
  note << "in the closed-loop run at t = " << now << " s";
  if (py::hasattr(error.value(), "add_note")) error.value().attr("add_note")(note.str());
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
    try {
      py::gil_scoped_release release;
      return run_.advance(until, qsscontrol::bindings::check_python_signals);
    } catch (py::error_already_set& error) {
      note_run_time(error, run_.now());
      throw;
    }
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

py::dict run(const Scenario& scenario, std::size_t memory_budget) {
  ScenarioRun runner(scenario, memory_budget);
  try {
    py::gil_scoped_release release;
    runner.advance(scenario.t_end, qsscontrol::bindings::check_python_signals);
  } catch (py::error_already_set& error) {
    note_run_time(error, runner.now());
    throw;
  }
  return result_to_dict(runner.take_result());
}

}  // namespace

// A list field read as a list of copies: def_readwrite would hand out references into the
// vector, left dangling once the field is assigned a new list (`r = s.faults[0]; s.faults = []`).
template <class Owner, class Item>
auto copied(std::vector<Item> Owner::*field) {
  return [field](const Owner& owner) { return owner.*field; };
}
template <class Owner, class Item>
auto assigned(std::vector<Item> Owner::*field) {
  return [field](Owner& owner, std::vector<Item> items) { owner.*field = std::move(items); };
}

// The scenario structures are bound as they are in C++ (scenario.hpp), one line per field:
// the Python package's dataclasses convert to and from them by the table in schema.py.
void bind_scenario(py::module_& m) {
  static py::exception<ScenarioValueError> value_error(m, "ScenarioValueError", PyExc_ValueError);
  // The key path and the problem as attributes, so that Python re-raises them as its
  // ScenarioError with the file's name.
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const ScenarioValueError& error) {
      py::object type = value_error;
      py::object instance = type(error.what());
      instance.attr("key_path") = error.key_path();
      instance.attr("problem") = error.problem();
      PyErr_SetObject(type.ptr(), instance.ptr());
    }
  });
  py::class_<PlantConfig>(m, "PlantConfig", "The [plant] table: model, variant, named parameters.")
      .def(py::init<>())
      .def_readwrite("model", &PlantConfig::model)
      .def_readwrite("variant", &PlantConfig::variant)
      .def_readwrite("parameters", &PlantConfig::parameters);
  py::class_<ObjectiveSpec>(m, "ObjectiveSpec")
      .def(py::init<>())
      .def_readwrite("name", &ObjectiveSpec::name)
      .def_readwrite("states", &ObjectiveSpec::states)
      .def_readwrite("weights", &ObjectiveSpec::weights)
      .def_readwrite("references", &ObjectiveSpec::references)
      .def_readwrite("actuators", &ObjectiveSpec::actuators);
  py::class_<ReferenceChange>(m, "ReferenceChange")
      .def(py::init<>())
      .def_readwrite("time", &ReferenceChange::time)
      .def_readwrite("objective", &ReferenceChange::objective)
      .def_readwrite("state", &ReferenceChange::state)
      .def_readwrite("value", &ReferenceChange::value);
  py::class_<InputFault>(m, "InputFault")
      .def(py::init<>())
      .def_readwrite("time", &InputFault::time)
      .def_readwrite("input", &InputFault::input)
      .def_readwrite("value", &InputFault::value);
  py::class_<Reallocation>(m, "Reallocation")
      .def(py::init<>())
      .def_readwrite("time", &Reallocation::time)
      .def_readwrite("objective", &Reallocation::objective)
      .def_readwrite("actuators", &Reallocation::actuators);
  py::class_<Waypoint>(m, "Waypoint")
      .def(py::init<>())
      .def_readwrite("x", &Waypoint::x)
      .def_readwrite("y", &Waypoint::y)
      .def_readwrite("z", &Waypoint::z)
      .def_readwrite("speed", &Waypoint::speed);
  py::class_<Horizon>(m, "Horizon")
      .def(py::init<>())
      .def_property(
          "policy", [](const Horizon& h) { return std::string(horizon_policy_name(h.policy)); },
          [](Horizon& h, const std::string& name) {
            h.policy = named(name, "horizon policy", kHorizonPolicies, parse_policy);
          })
      .def_readwrite("length", &Horizon::length)
      .def_readwrite("max_length", &Horizon::max_length);
  py::class_<GuidanceConfig>(m, "GuidanceConfig")
      .def(py::init<>())
      .def_property("waypoints", copied(&GuidanceConfig::waypoints), assigned(&GuidanceConfig::waypoints))
      .def_readwrite("acceptance_radius", &GuidanceConfig::acceptance_radius)
      .def_readwrite("lookahead", &GuidanceConfig::lookahead)
      .def_readwrite("period", &GuidanceConfig::period)
      .def_readwrite("crab_gain", &GuidanceConfig::crab_gain);
  py::class_<ControllerChoice>(m, "ControllerChoice",
                               "The [controller] kind (odc, pid, smc, mpc) and its flat gains (a dict, copied).")
      .def(py::init<>())
      .def_readwrite("kind", &ControllerChoice::kind)
      .def_readwrite("gains", &ControllerChoice::gains);
  py::class_<Scenario>(m, "Scenario", "A closed-loop scenario as the core holds it (cpp/scenario.hpp).")
      .def(py::init<>())
      .def_readwrite("plant", &Scenario::plant)
      .def_readwrite("x0", &Scenario::x0)
      .def_readwrite("u0", &Scenario::u0)
      .def_property("objectives", copied(&Scenario::objectives), assigned(&Scenario::objectives))
      .def_readwrite("rate_limit", &Scenario::rate_limit)
      .def_readwrite("lower", &Scenario::lower)
      .def_readwrite("upper", &Scenario::upper)
      .def_readwrite("u_f", &Scenario::u_f)
      .def_readwrite("P", &Scenario::P)
      .def_readwrite("dq_rel", &Scenario::dq_rel)
      .def_readwrite("dq_min", &Scenario::dq_min)
      .def_readwrite("method", &Scenario::method)
      .def_readwrite("horizon", &Scenario::horizon)
      .def_readwrite("series_terms", &Scenario::series_terms)
      .def_readwrite("boundary_layer", &Scenario::boundary_layer)
      .def_property(
          "gradient", [](const Scenario& s) { return std::string(gradient_point_name(s.gradient)); },
          [](Scenario& s, const std::string& name) {
            s.gradient = named(name, "gradient point", kGradientPoints, parse_gradient);
          })
      .def_readwrite("envelope_guard", &Scenario::envelope_guard)
      .def_readwrite("guard_lookahead", &Scenario::guard_lookahead)
      .def_readwrite("t_end", &Scenario::t_end)
      .def_readwrite("sample_period", &Scenario::sample_period)
      .def_property("reference_changes", copied(&Scenario::reference_changes), assigned(&Scenario::reference_changes))
      .def_property("faults", copied(&Scenario::faults), assigned(&Scenario::faults))
      .def_property("reallocations", copied(&Scenario::reallocations), assigned(&Scenario::reallocations))
      .def_readwrite("guidance", &Scenario::guidance)
      .def_property(
          "on_violation", [](const Scenario& s) { return envelope_action_name(s.on_violation); },
          [](Scenario& s, const std::string& name) {
            s.on_violation = named(name, "envelope action", kEnvelopeActions, parse_action);
          })
      .def_readwrite("profile", &Scenario::profile)
      .def_readwrite("controller", &Scenario::controller);
  m.def("validate_scenario", [](const Scenario& s, std::size_t memory_budget) { validate_scenario(s, memory_budget); },
        py::arg("scenario"), py::arg("memory_budget") = 0,
        "Every value rule of the scenario against its plant; ScenarioValueError (key_path, problem) or "
        "MemoryBudgetError for the first problem.");
  m.def(
      "validate_plant_config",
      [](const PlantConfig& c) {
        validate_plant_config(c);
        // The sizes are what the scenario's shape checks need: returning them here spares every
        // run the whole descriptor as a Python dict (a quarter of the Python side of a run).
        const PlantDescriptor d = describe_plant(c);
        return std::make_pair(d.states.size(), d.inputs.size());
      },
      py::arg("plant"),
      "A known model, one of its variants, only its parameters; ScenarioValueError naming plant.<key>. Returns "
      "the plant's numbers of states and inputs.");
  m.def("scenario_limits", [] {
          py::dict d;
          d["horizon_longest"] = Horizon::kLongest;
          d["horizon_longest_cap"] = Horizon::kLongestCap;
          d["longest_run"] = ScenarioLimits::kLongestRun;
          d["most_samples"] = ScenarioLimits::kMostSamples;
          d["shortest_guidance_period"] = ScenarioLimits::kShortestGuidancePeriod;
          return d;
        }, "The bounds every scenario keeps, whatever its plant (scenario_validation.hpp).");
  m.def("memory_budget_origin", &memory_budget_origin, "Where the default memory budget comes from, for messages.");
  m.def("complete_scenario", [](const Scenario& s) { return complete_scenario(s, describe_plant(s.plant)); },
        py::arg("scenario"),
        "The scenario with what it leaves out (empty u0, u_f, limits, P, dq_min) taken from its plant's "
        "descriptor: u0 = trim(x0), u_f = trim(x0 with every reference in its state).");
}

// For the other binding files (bindings/baselines.cpp runs scenarios under other controllers).
namespace qsscontrol::bindings {
py::dict scenario_result_to_python(ScenarioResult&& r) { return result_to_dict(std::move(r)); }
}  // namespace qsscontrol::bindings

void bind_controller(py::module_& m) {
  bind_scenario(m);
  py::class_<GuardedScenarioRun>(m, "ScenarioRun",
                                 "A closed-loop run advanced in pieces (for progress reports). One thread at a time: "
                                 "a call while another thread advances it raises RuntimeError.")
      .def(py::init([](const Scenario& s, std::size_t memory_budget) {
             return std::make_unique<GuardedScenarioRun>(s, memory_budget);
           }),
           py::arg("scenario"), py::arg("memory_budget") = 0)
      .def("advance", &GuardedScenarioRun::advance, py::arg("until"),
           "Runs every event up to min(until, t_end); returns the time reached.")
      .def_property_readonly("now", &GuardedScenarioRun::now)
      .def_property_readonly("t_end", &GuardedScenarioRun::t_end)
      .def("result", &GuardedScenarioRun::result,
           "The result (its arrays moved out of the run, no copy); the run cannot go on afterwards.");
  m.def("paper_scenario", [] { return paper_scenario(); }, "The paper's manoeuvre (the C++ definition).");
  m.def("run_scenario", &run, py::arg("scenario"), py::arg("memory_budget") = 0,
        "Runs a closed-loop scenario; memory_budget in bytes, 0 for the default.");
  m.def("gamma_exact",
        [](const Matrix& A, const Matrix& B, double tau, const std::optional<Matrix>& E) {
          return gamma_exact(A, B, tau, E ? &*E : nullptr);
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
          return adaptive_horizons(A, B, term_states, actuator_sets, h);
        },
        py::arg("A"), py::arg("B"), py::arg("term_states"), py::arg("actuator_sets"), py::arg("length"),
        py::arg("max_length"), "The adaptive policy's tau per objective for the linear model (A, B).");
  m.def("gamma", &gamma_series, py::arg("A"), py::arg("B"), py::arg("tau"), py::arg("terms"),
        "Gamma(tau) = sum_{k<terms} A^k tau^(k+1)/(k+1)! B.");
}
