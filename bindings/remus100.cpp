// Python binding of the REMUS 100 plant. The Plant base (n_states, derivatives, jacobian, ...)
// is registered in bindings/plants.cpp before bind_remus100 is called.
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <memory>
#include <stdexcept>
#include <string>

#include "plants/remus100.hpp"

namespace py = pybind11;
using qsscontrol::Remus100;
using qsscontrol::Vector;

void bind_remus100(py::module_& m) {
  py::class_<Remus100, qsscontrol::Plant, std::shared_ptr<Remus100>> cls(m, "Remus100", R"doc(
REMUS 100 AUV exactly as the MSS toolbox's remus100.m computes it (Fossen; Allen et al. 2000),
Euler-angle form, with the toolbox's ocean current.

States: [u, v, w, p, q, r, x, y, z, phi, theta, psi] in m/s, rad/s, m (NED, z down), rad.
Inputs: [delta_r, delta_s, n]: rudder and stern planes (rad), propeller speed (rpm).

current_speed Vc (m/s, >= 0) flows towards the NED direction current_direction betaVc (rad);
current_vertical w_c (m/s) is positive down. f clips the planes to +-20 deg and n to +-1525 rpm
(saturation_lower/upper). The Jacobian is exact (forward-mode dual numbers). Outside the
model's domain (theta = +-pi/2, u + v^2 < 0 where the toolbox's surge damping turns complex,
and for the Jacobian u + v^2 = 0 and u_r = w_r = 0) evaluation raises ModelDomainError.
See docs/remus100.md.
)doc");

  cls.def(py::init<double, double, double>(), py::arg("current_speed") = 0.0,
          py::arg("current_direction") = 0.0, py::arg("current_vertical") = 0.0,
          "Remus100(current_speed=0.0, current_direction=0.0, current_vertical=0.0); "
          "ValueError for a negative or non-finite value.")
      .def_property_readonly("current_speed", &Remus100::current_speed, "Vc (m/s).")
      .def_property_readonly("current_direction", &Remus100::current_direction,
                             "betaVc (rad), NED direction the current flows towards.")
      .def_property_readonly("current_vertical", &Remus100::current_vertical,
                             "w_c (m/s), positive down.")
      .def_property_readonly("state_units", &Remus100::state_units,
                             "Units of the states: m/s, rad/s, m, rad.")
      .def_property_readonly("input_units", &Remus100::input_units,
                             "Units of the inputs: rad for the fins, rpm for n.")
      .def_property_readonly("saturation_lower",
                             [](const Remus100&) { return Remus100::saturation_lower(); },
                             "Lower clip applied inside f: fins -20 deg, n -1525 rpm.")
      .def_property_readonly("saturation_upper",
                             [](const Remus100&) { return Remus100::saturation_upper(); },
                             "Upper clip applied inside f: fins +20 deg, n +1525 rpm.")
      .def_property_readonly_static(
          "mass_matrix",
          [](const py::object&) { return Remus100::MassMatrix(Remus100::mass_matrix()); },
          "The constant 6x6 mass matrix M = MRB + MA.")
      .def(
          "generalized_forces",
          [](const Remus100& auv, const Vector& x, const Vector& u) {
            auv.check_sizes(x, u);
            return auv.generalized_forces(x.data(), u.data());
          },
          py::arg("x"), py::arg("u"),
          "tau + tau_liftdrag + tau_crossflow - C nu_r - D nu_r - g (N, N m): "
          "udot..rdot = Dnu_c + solve(mass_matrix, these).")
      .def("__repr__", [](const Remus100& auv) {
        // Python's shortest round-trip form of each float.
        const auto r = [](double v) { return std::string(py::repr(py::float_(v))); };
        return "Remus100(current_speed=" + r(auv.current_speed()) + ", current_direction=" +
               r(auv.current_direction()) + ", current_vertical=" + r(auv.current_vertical()) + ")";
      });

  cls.attr("PLANE_LIMIT") = Remus100::kPlaneLimit;
  cls.attr("SHAFT_SPEED_LIMIT") = Remus100::kShaftSpeedLimit;
}
