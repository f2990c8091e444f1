// Bindings of the executor's event kinds and of one QSS run (QSS2 unless told otherwise).
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "arrays.hpp"

#include "python_plant.hpp"
#include "simulation.hpp"

namespace py = pybind11;
using namespace qsscontrol;
using qsscontrol::bindings::take;
using qsscontrol::bindings::take_rows;

namespace {

JacobianMode jacobian_mode(const std::string& name) {
  if (name == "plant") return JacobianMode::Plant;
  if (name == "numerical") return JacobianMode::Numerical;
  throw std::invalid_argument("jacobian must be 'plant' or 'numerical', got '" + name + "'");
}

SecondDerivative second_derivative_mode(const std::string& name) {
  if (name == "directional") return SecondDerivative::Directional;
  if (name == "held_jacobian") return SecondDerivative::HeldJacobian;
  throw std::invalid_argument("second_derivative must be 'directional' or 'held_jacobian', got '" + name + "'");
}


py::dict counters_dict(const Executor::Counters& counters) {
  py::dict out;
  for (int k = 0; k < kEventKinds; ++k)
    out[event_kind_name(static_cast<EventKind>(k))] = counters.per_kind[k];
  return out;
}

py::dict simulate(std::shared_ptr<Plant> plant, const Vector& x0, double t_end, const Vector& dq_rel,
                  const Vector& dq_min, const Vector& u0, const std::vector<double>& sample_times,
                  const std::string& jacobian, const std::string& second_derivative, bool log_events,
                  std::size_t memory_budget, const std::string& method) {
  SimulationOptions options;
  options.t_end = t_end;
  options.method = method;
  options.qss.dq_rel = dq_rel;
  options.qss.dq_min = dq_min;
  options.qss.jacobian = jacobian_mode(jacobian);
  options.qss.second_derivative = second_derivative_mode(second_derivative);
  options.qss.log_events = log_events;
  options.sample_times = sample_times;
  options.memory_budget = memory_budget;
  Simulation simulation(plant, x0, u0, options);
  {
    // A C++ plant runs without the GIL; a Python plant needs it on every call anyway.
    std::optional<py::gil_scoped_release> release;
    if (!std::dynamic_pointer_cast<PythonPlant>(plant)) release.emplace();
    simulation.run(qsscontrol::bindings::check_python_signals);
  }
  Integrator& qss = simulation.qss();
  const int n = qss.n_states();
  py::dict result;
  // The samples move into numpy: the only copy of them is the one the run recorded.
  result["t"] = take(simulation.sampler().take_times());
  result["x"] = take_rows(simulation.sampler().take_values(), n);
  result["events_per_state"] = py::array_t<std::int64_t>(n, qss.events_per_state().data());
  result["event_counts"] = counters_dict(simulation.executor().counters());
  result["f_evaluations"] = qss.f_evaluations();
  result["wall_time"] = simulation.wall_time();
  result["jacobian"] = qss.jacobian();
  result["jacobian_points"] = qss.jacobian_points();
  Vector q(n);
  for (int i = 0; i < n; ++i) q[i] = qss.quantised(i, t_end);
  result["quantised_state"] = q;
  if (log_events) {
    const auto& log = qss.event_log();
    py::array_t<double> times(log.size());
    py::array_t<int> kinds(log.size()), indices(log.size());
    for (std::size_t e = 0; e < log.size(); ++e) {
      times.mutable_at(e) = log[e].time;
      kinds.mutable_at(e) = static_cast<int>(log[e].kind);
      indices.mutable_at(e) = log[e].index;
    }
    result["event_log"] = py::make_tuple(times, kinds, indices);
  }
  return result;
}

}  // namespace

void bind_executor(py::module_& m) {
  py::enum_<EventKind>(m, "EventKind", "The kinds of executor events, each with its own counter.")
      .value("integrator", EventKind::Integrator)
      .value("input", EventKind::Input)
      .value("time", EventKind::Time)
      .value("controller", EventKind::Controller)
      .value("sample", EventKind::Sample);
}

void bind_qss2(py::module_& m) {
  m.def("simulate", &simulate, py::arg("plant"), py::arg("x0"), py::arg("t_end"), py::arg("dq_rel"),
        py::arg("dq_min"), py::arg("u0"), py::arg("sample_times"), py::arg("jacobian") = "plant",
        py::arg("second_derivative") = "directional", py::arg("log_events") = false,
        py::arg("memory_budget") = 0, py::arg("method") = "qss2",
        "Runs the QSS method `method` (qss_methods()) on plant from x0 to t_end; dq_rel and dq_min "
        "hold one value per state. memory_budget: bytes for the samples and the event log, 0 for the "
        "default. Returns a dict; qsscontrol.simulate wraps it in a SimulationResult.");
  m.def("qss_methods", &qss_method_names, "The registered QSS methods' names (qsscontrol.simulate's method).");
  m.def("default_memory_budget", &default_memory_budget,
        "The memory budget of a run when none is given, in bytes: QSSCONTROL_MEMORY_BUDGET, "
        "else a quarter of the physical memory.");
  m.def("physical_memory", &physical_memory, "The machine's physical memory in bytes (0 if unknown).");
}
