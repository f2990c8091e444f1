// The private compiled module qsscontrol._core; the public API is the Python package.
#include <pybind11/pybind11.h>

#include "plant.hpp"
#include "record_budget.hpp"

namespace py = pybind11;

void bind_executor(py::module_& m);
void bind_plants(py::module_& m);
void bind_npsauv(py::module_& m);
void bind_remus100(py::module_& m);
void bind_qss2(py::module_& m);
void bind_controller(py::module_& m);
void bind_baselines(py::module_& m);
void bind_descriptor(py::module_& m);
void bind_plant_registry(py::module_& m);
void bind_estimation(py::module_& m);
void bind_python_controller(py::module_& m);

PYBIND11_MODULE(_core, m) {
  m.doc() = "qsscontrol C++ core: executor, QSS2, plants, controller";
  m.attr("__version__") = QSSCONTROL_VERSION;
  // The error types, with the words a user looks for in help().
  auto domain_error = py::register_exception<qsscontrol::ModelDomainError>(m, "ModelDomainError", PyExc_ValueError);
  domain_error.attr("__doc__") =
      "A plant evaluated outside its model's domain (a ValueError), e.g. the NPS AUV II at u = 0; the message "
      "names the condition, and in a run the time and the state.";
  auto simulation_error = py::register_exception<qsscontrol::SimulationError>(m, "SimulationError", PyExc_RuntimeError);
  simulation_error.attr("__doc__") =
      "A simulation that cannot go on (a RuntimeError): non-finite derivatives, or a solution diverging past the "
      "doubles; the message names the time and the state.";
  // A SimulationError too: a run that does not fit its memory budget cannot go on.
  auto budget_error = py::register_exception<qsscontrol::MemoryBudgetError>(m, "MemoryBudgetError", simulation_error);
  budget_error.attr("__doc__") =
      "A run whose memory (samples, recorded events) would exceed the memory budget (a SimulationError); the "
      "message names the keys to change and the estimate.";
  bind_executor(m);
  bind_plants(m);
  bind_npsauv(m);
  bind_remus100(m);
  bind_qss2(m);
  bind_controller(m);
  bind_baselines(m);
  bind_descriptor(m);
  bind_plant_registry(m);
  bind_estimation(m);
  bind_python_controller(m);
}
