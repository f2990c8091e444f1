// Python binding of the NPS AUV II plant. The Plant base (n_states, derivatives, jacobian, ...)
// is registered in bindings/plants.cpp before bind_npsauv is called.
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <memory>
#include <stdexcept>
#include <string>

#include "plants/npsauv.hpp"

namespace py = pybind11;
using qsscontrol::NpsAuv;
using qsscontrol::Vector;

namespace {

NpsAuv::InputVector input_vector(const Vector& v, const char* what) {
  if (v.size() != NpsAuv::kInputs)
    throw std::invalid_argument(std::string("NpsAuv: ") + what + " has " +
                                std::to_string(v.size()) + " elements, expected 6");
  return v;
}

}  // namespace

void bind_npsauv(py::module_& m) {
  py::class_<NpsAuv, qsscontrol::Plant, std::shared_ptr<NpsAuv>> cls(m, "NpsAuv", R"doc(
NPS AUV II (Healey and Lienard 1993) exactly as the classic MSS toolbox function npsauv.m
computes it (12 states, 6 inputs).

States: [u, v, w, p, q, r, x, y, z, phi, theta, psi] in m/s, rad/s, m (NED, z down), rad.
Inputs, in the paper's order: [delta_r, delta_s, delta_b, delta_bs, delta_bp, n] in rad and rpm.
npsauv.m itself takes delta_bp BEFORE delta_bs; see inputs_from_toolbox_order().

f clips the planes to +-20 deg and n to +-1500 rpm (saturation_lower/upper); the controller
limits are planes +-20 deg and n in [0, 1500] rpm (input_lower/upper). The Jacobian is exact
(forward-mode dual numbers). Outside the model's domain (u = 0, theta = +-pi/2, a strongly
reversed propeller, zero cross-flow speed at a strip) evaluation raises ModelDomainError.

variant: "toolbox" (default, npsauv.m as it is) or "corrected_crossflow" (heave and pitch
cross-flow drag oppose the local flow, like sway and yaw). See docs/npsauv.md.
)doc");

  cls.def(py::init<const std::string&>(), py::arg("variant") = "toolbox",
          "NpsAuv(variant='toolbox'); ValueError for an unknown variant name.")
      .def_property_readonly("variant", py::overload_cast<>(&NpsAuv::variant_name, py::const_),
                             "'toolbox' or 'corrected_crossflow'.")
      .def_property_readonly_static(
          "variant_names", [](const py::object&) { return NpsAuv::variant_names(); },
          "The valid variant names.")
      .def_property_readonly("state_units", &NpsAuv::state_units,
                             "Units of the states: m/s, rad/s, m, rad.")
      .def_property_readonly("input_units", &NpsAuv::input_units,
                             "Units of the inputs: rad for the planes, rpm for n.")
      .def_property_readonly("input_lower", [](const NpsAuv&) { return NpsAuv::input_lower(); },
                             "Controller lower limits: planes -20 deg, n 0 rpm.")
      .def_property_readonly("input_upper", [](const NpsAuv&) { return NpsAuv::input_upper(); },
                             "Controller upper limits: planes +20 deg, n 1500 rpm.")
      .def_property_readonly("saturation_lower",
                             [](const NpsAuv&) { return NpsAuv::saturation_lower(); },
                             "Lower clip applied inside f: planes -20 deg, n -1500 rpm.")
      .def_property_readonly("saturation_upper",
                             [](const NpsAuv&) { return NpsAuv::saturation_upper(); },
                             "Upper clip applied inside f: planes +20 deg, n +1500 rpm.")
      .def_static("state_scales", &NpsAuv::state_scales,
                  "Typical state magnitudes in their own units (1 m/s, 0.1 rad/s, 10 m, 1 rad).")
      .def_static("default_dq_min", &NpsAuv::default_dq_min, py::arg("dq_rel"),
                  "Per-state quantum floor 1e-3 * dq_rel * state_scales(): the relative quantum "
                  "vanishes where a state crosses zero.")
      .def_static("trim_rpm", &NpsAuv::trim_rpm, py::arg("u"),
                  "Shaft speed (rpm) for which surge speed u (m/s) is straight level trim: "
                  "2500 u / pi.")
      .def_static(
          "inputs_to_toolbox_order",
          [](const Vector& paper) {
            return NpsAuv::inputs_to_toolbox_order(input_vector(paper, "input"));
          },
          py::arg("u"),
          "[r, s, b, bs, bp, n] (this class) -> [r, s, b, bp, bs, n] (npsauv.m).")
      .def_static(
          "inputs_from_toolbox_order",
          [](const Vector& toolbox) {
            return NpsAuv::inputs_from_toolbox_order(input_vector(toolbox, "input"));
          },
          py::arg("ui"),
          "[r, s, b, bp, bs, n] (npsauv.m) -> [r, s, b, bs, bp, n] (this class).")
      .def_property_readonly_static(
          "inverse_mass_matrix",
          [](const py::object&) { return NpsAuv::MassMatrix(NpsAuv::inverse_mass_matrix()); },
          "The rounded 6x6 inverse mass matrix hard-coded in npsauv.m.")
      .def(
          "generalized_forces",
          [](const NpsAuv& auv, const Vector& x, const Vector& u) {
            auv.check_sizes(x, u);
            return auv.generalized_forces(x.data(), u.data());
          },
          py::arg("x"), py::arg("u"),
          "Body-axis forces and moments [X, Y, Z, K, M, N] (N, N m); udot..rdot = "
          "inverse_mass_matrix @ these.")
      .def(
          "crossflow_forces",
          [](const NpsAuv& auv, const Vector& x) {
            if (x.size() != NpsAuv::kStates)
              throw std::invalid_argument("NpsAuv: x has " + std::to_string(x.size()) +
                                          " elements, expected 12");
            return auv.crossflow_forces(x.data());
          },
          py::arg("x"),
          "The cross-flow drag parts [Y, Z, M, N] of the generalized forces, with the sign "
          "they enter with in this variant.")
      .def("__repr__",
           [](const NpsAuv& auv) { return "NpsAuv(variant='" + auv.variant_name() + "')"; });

  cls.attr("PLANE_LIMIT") = NpsAuv::kPlaneLimit;
  cls.attr("SHAFT_SPEED_LIMIT") = NpsAuv::kShaftSpeedLimit;
  cls.attr("TRIM_RPM_PER_SPEED") = NpsAuv::kTrimRpmPerSpeed;
}
