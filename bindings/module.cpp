// The private compiled module qsscontrol._core; the public API is the Python package.
#include <pybind11/pybind11.h>

#include "plant.hpp"
#include "qss2.hpp"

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
  py::register_exception<qsscontrol::ModelDomainError>(m, "ModelDomainError", PyExc_ValueError);
  auto simulation_error = py::register_exception<qsscontrol::SimulationError>(m, "SimulationError", PyExc_RuntimeError);
  // A SimulationError too: a run that does not fit its memory budget cannot go on.
  py::register_exception<qsscontrol::MemoryBudgetError>(m, "MemoryBudgetError", simulation_error);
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
