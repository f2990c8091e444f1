// A Python control law as a sampled controller of the C++ QSS2 closed loop (the MPC in
// the comparison runs as one). The law is any object with the baselines' methods:
//   step(t, x, u) -> u_cmd        required; x, u: fresh float64 arrays (n,), (m,)
//   set_references(depth, heading, speed), reset(x), set_speed_feedforward(rpm)   optional
// It runs through CallbackController (cpp/controllers/callback_controller.hpp): the same
// sampling, rate limit and zero-order hold as the C++ PID and SMC. The run releases the GIL; each
// callback takes it for the call only.
//
// x and u are copies, not views of the controller's buffers: a law may keep them (a previous
// state for a difference), and the buffers change every sample and end with the run. The returned
// array is read in place when it is already float64 and contiguous.
//
// Errors: an exception in the law ends the run with ControlLawError ("... raised at t = ... s")
// chained to the law's own exception; a command of the wrong shape or a non-finite command in a
// driven input is a ControlLawError naming the input and the time. KeyboardInterrupt (Ctrl-C
// while the law runs) stays a KeyboardInterrupt; between samples the run polls signals as every
// run does.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <cstring>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "arrays.hpp"
#include "closed_loop.hpp"
#include "controllers/controller_registry.hpp"
#include "controllers/callback_controller.hpp"
#include "plant_descriptor.hpp"
#include "scenario.hpp"

namespace py = pybind11;

namespace qsscontrol::bindings {
pybind11::dict scenario_result_to_python(ScenarioResult&& r);  // bindings/controller.cpp
}  // namespace qsscontrol::bindings

namespace {

using qsscontrol::baselines::CallbackLaw;
using qsscontrol::baselines::UpdateTimes;
using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

class ControlLawError : public qsscontrol::SimulationError {
 public:
  using qsscontrol::SimulationError::SimulationError;
};

py::handle control_law_error_type;

std::string at_time(double t) {
  std::ostringstream s;
  s.precision(10);
  s << "t = " << t << " s";
  return s.str();
}

// The law and its bound methods, looked up once. Owned by the binding call (shared with the
// callbacks), so that the last reference goes with the GIL held, after the run.
struct PythonLaw {
  std::string name;
  std::vector<std::string> input_names;
  std::vector<int> driven;
  py::object step, references, reset, feedforward;
  int n = 0, m = 0;

  // Turns the law's exception into a ControlLawError naming `what` (chained: its traceback
  // stays); Ctrl-C stays Ctrl-C. GIL held.
  [[noreturn]] void fail(py::error_already_set& error, const std::string& what) const {
    if (error.matches(PyExc_KeyboardInterrupt)) throw;
    // Type and message only (what() would add the whole traceback; the chained cause keeps it).
    const std::string message = "control law '" + name + "' raised in " + what + ": " +
                                py::str(error.type().attr("__name__")).cast<std::string>() + ": " +
                                py::str(error.value()).cast<std::string>();
    py::raise_from(error, control_law_error_type.ptr(), message.c_str());
    throw py::error_already_set();
  }

  void call_step(double t, const double* x, const double* u_held, double* u_cmd) const {
    py::gil_scoped_acquire gil;
    try {
      py::array_t<double> xa(n), ua(m);
      std::memcpy(xa.mutable_data(), x, sizeof(double) * static_cast<std::size_t>(n));
      std::memcpy(ua.mutable_data(), u_held, sizeof(double) * static_cast<std::size_t>(m));
      const py::object out = step(t, xa, ua);
      const Array command = Array::ensure(out);
      if (!command || command.ndim() != 1 || command.shape(0) != m) {
        std::string shape = "not an array of numbers";
        if (command) {
          shape = "shape (";
          for (py::ssize_t k = 0; k < command.ndim(); ++k) shape += (k ? ", " : "") + std::to_string(command.shape(k));
          shape += command.ndim() == 1 ? ",)" : ")";
        }
        throw ControlLawError("control law '" + name + "': step() at " + at_time(t) + " returned " + shape +
                              ", expected " + std::to_string(m) + " inputs (" + std::to_string(m) + ",)");
      }
      const double* c = command.data();
      for (int i : driven) {
        if (!std::isfinite(c[i]))
          throw ControlLawError("control law '" + name + "': step() at " + at_time(t) + " commanded " +
                                std::to_string(c[i]) + " for input " + input_names[static_cast<std::size_t>(i)]);
        u_cmd[i] = c[i];
      }
    } catch (py::error_already_set& error) {
      fail(error, "step() at " + at_time(t));
    }
  }

  void call_references(double depth, double heading, double speed) const {
    py::gil_scoped_acquire gil;
    try {
      references(depth, heading, speed);
    } catch (py::error_already_set& error) {
      fail(error, "set_references()");
    }
  }

  void call_reset(const double* x) const {
    py::gil_scoped_acquire gil;
    try {
      py::array_t<double> xa(n);
      std::memcpy(xa.mutable_data(), x, sizeof(double) * static_cast<std::size_t>(n));
      reset(xa);
    } catch (py::error_already_set& error) {
      fail(error, "reset()");
    }
  }

  void call_feedforward(double rpm) const {
    py::gil_scoped_acquire gil;
    try {
      feedforward(rpm);
    } catch (py::error_already_set& error) {
      fail(error, "set_speed_feedforward()");
    }
  }
};

py::object optional_method(const py::object& law, const char* name) {
  return py::hasattr(law, name) ? law.attr(name) : py::object();
}

// The law's state for a run and the callbacks that call it. The state is released with the GIL
// held, wherever its last reference goes.
std::pair<std::shared_ptr<PythonLaw>, qsscontrol::baselines::CallbackLawMaker> python_law(
    const py::object& law, const std::string& name, const qsscontrol::PlantDescriptor& d, std::vector<int>& driven) {
  if (!py::hasattr(law, "step")) throw py::type_error("the control law has no step(t, x, u) method");
  if (driven.empty()) driven = qsscontrol::baselines::default_driven_inputs(d);
  std::shared_ptr<PythonLaw> state(new PythonLaw, [](PythonLaw* p) {
    py::gil_scoped_acquire gil;
    delete p;
  });
  state->name = name;
  state->input_names = d.input_names();
  state->driven = driven;
  state->step = law.attr("step");
  state->references = optional_method(law, "set_references");
  state->reset = optional_method(law, "reset");
  state->feedforward = optional_method(law, "set_speed_feedforward");
  const auto maker = [state](int n, int m) {
    state->n = n;
    state->m = m;
    CallbackLaw::Callbacks c;
    // The callbacks share the state: a registered kind's factory (and this maker with it) is gone
    // once the controller is built, the controller's callbacks are not.
    const std::shared_ptr<PythonLaw> s = state;
    c.step = [s](double t, const double* x, const double* u_held, double* u_cmd) { s->call_step(t, x, u_held, u_cmd); };
    if (s->references)
      c.references = [s](double depth, double heading, double speed) { s->call_references(depth, heading, speed); };
    if (s->reset) c.reset = [s](const double* x) { s->call_reset(x); };
    if (s->feedforward) c.speed_feedforward = [s](double rpm) { s->call_feedforward(rpm); };
    return c;
  };
  return {state, maker};
}

py::dict run_with_python_law(const qsscontrol::Scenario& scenario, const py::object& law, double period,
                             std::vector<int> driven, std::size_t memory_budget, bool timed,
                             const std::string& name, const py::object& progress, int chunks) {
  if (chunks < 1) throw std::invalid_argument("chunks must be a positive integer, got " + std::to_string(chunks));
  const qsscontrol::PlantDescriptor d = qsscontrol::describe_plant(scenario.plant);
  const auto [state, maker] = python_law(law, name, d, driven);
  auto times = std::make_shared<UpdateTimes>();
  const qsscontrol::ControllerFactory factory = qsscontrol::baselines::make_callback_factory(
      name, period, maker, scenario.plant, std::move(driven), timed ? times : nullptr);
  qsscontrol::ScenarioRun runner(scenario, memory_budget, factory);
  // With `progress`: in `chunks` pieces, progress(t, t_end) after each (the pieces change nothing).
  const int pieces = progress.is_none() ? 1 : chunks;
  for (int k = 1; k <= pieces; ++k) {
    double reached = 0.0;
    {
      py::gil_scoped_release release;
      reached = runner.advance(scenario.t_end * k / pieces, qsscontrol::bindings::check_python_signals);
    }
    if (!progress.is_none()) progress(reached, scenario.t_end);
  }
  py::dict out = qsscontrol::bindings::scenario_result_to_python(runner.take_result());
  std::vector<double> samples = times->samples();
  out["update_times"] = qsscontrol::bindings::take(std::move(samples));
  out["timed_updates"] = times->count();
  out["update_time_total"] = times->total();
  out["driven"] = state->driven;
  return out;
}

// A Python object kept for the life of the process: the kind registry is a static that outlives
// the interpreter, and a reference dropped after Py_Finalize would crash at exit.
py::handle forever(const py::object& object) { return object.inc_ref(); }

// A controller kind's factory from Python: make_law(scenario, gains) returns (law, period) or
// (law, period, driven), the law as run_with_python_law takes it. `scenario` is the run's
// `_core.Scenario` (None when the factory is built without one, e.g. run_with_controller has
// one, a bare make_controller_factory has not).
qsscontrol::baselines::ControllerKindFactory python_kind_factory(const py::function& make_law) {
  const py::handle held = forever(make_law);
  return [held](const qsscontrol::baselines::ControllerRequest& r) -> qsscontrol::ControllerFactory {
    py::gil_scoped_acquire gil;
    const py::object scenario = r.scenario ? py::cast(*r.scenario) : py::object(py::none());
    const py::object made = held(scenario, r.gains);
    if (!py::isinstance<py::tuple>(made) || (py::len(made) != 2 && py::len(made) != 3))
      throw py::type_error("controller kind '" + r.kind +
                           "': the factory must return (law, period) or (law, period, driven)");
    const py::tuple t = made.cast<py::tuple>();
    const double period = t[1].cast<double>();
    std::vector<int> driven = py::len(t) == 3 ? t[2].cast<std::vector<int>>() : std::vector<int>{};
    const qsscontrol::PlantDescriptor d = qsscontrol::describe_plant(r.plant);
    auto [state, maker] = python_law(t[0], r.kind, d, driven);
    (void)state;  // held by the maker
    return qsscontrol::baselines::make_callback_factory(r.kind, period, maker, r.plant, std::move(driven), r.times);
  };
}

qsscontrol::baselines::GainRule rule_named(const std::string& name) {
  using qsscontrol::baselines::GainRule;
  for (GainRule r : {GainRule::Any, GainRule::NonNegative, GainRule::Positive, GainRule::Sign, GainRule::Switch,
                     GainRule::PositiveOrInf})
    if (name == qsscontrol::baselines::gain_rule_name(r)) return r;
  throw std::invalid_argument("unknown gain rule '" + name +
                              "'; known: any, nonnegative, positive, sign, switch, positive_or_inf");
}

// register_controller_kind from Python: rows are dicts {name, rule, default (optional), doc}.
void register_python_kind(const std::string& name, const py::function& make_law, const std::string& description,
                          const std::vector<py::dict>& gains, bool needs_python) {
  qsscontrol::baselines::ControllerKind kind;
  kind.name = name;
  kind.description = description;
  kind.needs_python = needs_python;
  kind.no_gains = "the kind '" + name + "' takes no gains";
  for (std::size_t i = 0; i < gains.size(); ++i) {
    const py::dict& row = gains[i];
    const std::string here = "gains[" + std::to_string(i) + "]";
    if (!row.contains("name")) throw std::invalid_argument(here + ": missing key 'name'");
    qsscontrol::baselines::GainRow g;
    g.name = row["name"].cast<std::string>();
    g.rule = row.contains("rule") ? rule_named(row["rule"].cast<std::string>()) : qsscontrol::baselines::GainRule::Any;
    if (row.contains("default") && !row["default"].is_none()) {
      g.has_default = true;
      g.default_value = row["default"].cast<double>();
    }
    if (row.contains("doc")) g.doc = row["doc"].cast<std::string>();
    kind.gains.push_back(g);
  }
  kind.make = python_kind_factory(make_law);
  qsscontrol::baselines::register_controller_kind(std::move(kind));
}

}  // namespace

void bind_python_controller(py::module_& m) {
  m.def("register_controller_kind", &register_python_kind, py::arg("name"), py::arg("make_law"),
        py::arg("description"), py::arg("gains") = std::vector<py::dict>{}, py::arg("needs_python") = true, R"doc(
Registers (or replaces) a controller kind whose law is Python's: make_law(scenario, gains) returns
(law, period) or (law, period, driven), the law as run_with_python_law takes it (step(t, x, u),
optionally set_references, reset, set_speed_feedforward), flown by the C++ callback controller.
`scenario`: the run's _core.Scenario (None without one); `gains`: the resolved [controller.<kind>]
gains. `gains` rows: dicts {name, rule (any, nonnegative, positive, sign, switch, positive_or_inf),
default (optional), doc}. A scenario may then choose kind = name.)doc");
  m.def(
      "set_controller_kind_factory",
      [](const std::string& name, const std::optional<py::function>& make_law) {
        qsscontrol::baselines::set_controller_kind_factory(
            name, make_law ? python_kind_factory(*make_law) : qsscontrol::baselines::ControllerKindFactory{});
      },
      py::arg("name"), py::arg("make_law"), R"doc(
Supplies the factory of a registered kind (the core's "mpc", whose law is qsscontrol.mpc):
make_law(scenario, gains) -> (law, period) or (law, period, driven), as register_controller_kind.
None takes it away again (the kind is then refused at run time, as before).)doc");
  // The registered type lives as long as the module (pybind11 keeps it); a borrowed handle.
  control_law_error_type = py::register_exception<ControlLawError>(m, "ControlLawError", m.attr("SimulationError"));
  m.def("run_with_python_law", &run_with_python_law, py::arg("scenario"), py::arg("law"), py::arg("period"),
        py::arg("driven") = std::vector<int>{}, py::arg("memory_budget") = 0, py::arg("timed") = true,
        py::arg("name") = "python", py::arg("progress") = py::none(), py::arg("chunks") = 100, R"doc(
Runs a closed-loop scenario (`_core.Scenario`) under a Python control law sampled every `period` s
in the C++ QSS2 loop, with the rate limit and zero-order hold of the C++ PID and SMC. The law has
step(t, x, u) -> u (required; the entries of `driven` are used) and optionally
set_references(depth, heading, speed), reset(x), set_speed_feedforward(rpm). `driven`: input
indices (empty: delta_r, delta_s and the thrust input). The result dict is run_with_controller's
(update_times per sample, timed_updates, update_time_total) plus `driven`. With `progress`, the
run advances in `chunks` pieces and calls progress(t, t_end) after each. An exception in the
law, a command of the wrong shape or a non-finite command ends the run with ControlLawError naming
the time (and the input).)doc");
  m.def(
      "pid_law_config",
      [](const qsscontrol::Scenario& scenario, const qsscontrol::baselines::Gains& gains) {
        const qsscontrol::PlantDescriptor d = qsscontrol::describe_plant(scenario.plant);
        const qsscontrol::Scenario c = qsscontrol::complete_scenario(scenario, d);
        const int thrust = d.roles.thrust;
        const double initial = thrust >= 0 ? c.u0[thrust] : 0.0;
        const double feedforward = thrust >= 0 ? c.u_f[thrust] : 0.0;
        return qsscontrol::baselines::pid_config(qsscontrol::baselines::resolve_gains("pid", gains, scenario.plant),
                                                 d, c.rate_limit, initial, feedforward);
      },
      py::arg("scenario"), py::arg("gains") = qsscontrol::baselines::Gains{},
      "The PidAutopilotConfig that run_with_controller(scenario, 'pid', gains) builds (for comparisons).");
  m.def(
      "make_plant", [](const qsscontrol::PlantConfig& plant) { return qsscontrol::make_plant(plant); },
      py::arg("plant"), "The plant model of a scenario's PlantConfig (e.g. for its exact Jacobian).");
}
