// Bindings of the plant interface, the built-in small plants and the Python-callable plant.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <sstream>

#include "plant.hpp"
#include "plants/basic.hpp"
#include "python_plant.hpp"

namespace py = pybind11;
using namespace qsscontrol;

namespace {

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

// Accepts one point (1-D arrays) or many (2-D arrays with one row per point; a 1-D u is
// shared by all rows) and returns f in the same shape as x.
py::array derivatives_many(const Plant& plant, const Array& x, const Array& u_in) {
  const int n = plant.n_states(), m = plant.n_inputs();
  Array u = u_in;
  if (m == 0 && u.size() == 0) u = Array(std::vector<py::ssize_t>{0});
  if (x.ndim() == 1) {
    Vector xv = Eigen::Map<const Vector>(x.data(), x.shape(0));
    if (u.ndim() != 1) throw std::invalid_argument(plant.name() + ": a single x needs a 1-D u");
    Vector uv = Eigen::Map<const Vector>(u.data(), u.shape(0));
    return py::cast(plant.evaluate(xv, uv));
  }
  if (x.ndim() != 2 || x.shape(1) != n) {
    std::ostringstream msg;
    msg << plant.name() << ": x must have shape (" << n << ",) or (N, " << n << ")";
    throw std::invalid_argument(msg.str());
  }
  const py::ssize_t rows = x.shape(0);
  const bool shared_u = u.ndim() == 1;
  if (!shared_u && (u.ndim() != 2 || u.shape(0) != rows || u.shape(1) != m)) {
    std::ostringstream msg;
    msg << plant.name() << ": u must have shape (" << m << ",) or (" << rows << ", " << m << ")";
    throw std::invalid_argument(msg.str());
  }
  if (shared_u && u.shape(0) != m) {
    std::ostringstream msg;
    msg << plant.name() << ": u has " << u.shape(0) << " elements, expected " << m;
    throw std::invalid_argument(msg.str());
  }
  py::array_t<double> out({rows, static_cast<py::ssize_t>(n)});
  double* result = out.mutable_data();
  for (py::ssize_t r = 0; r < rows; ++r) {
    const double* xr = x.data() + r * n;
    const double* ur = shared_u ? u.data() : u.data() + r * m;
    for (int i = 0; i < n; ++i)
      if (!std::isfinite(xr[i]))
        throw std::invalid_argument(plant.name() + ": x[" + std::to_string(r) + ", " +
                                    std::to_string(i) + "] is not finite");
    for (int i = 0; i < m; ++i)
      if (!std::isfinite(ur[i]))
        throw std::invalid_argument(plant.name() + ": u[" + std::to_string(r) + ", " +
                                    std::to_string(i) + "] is not finite");
    plant.derivatives(xr, ur, result + r * n);
    plant.check_finite_derivatives(result + r * n);
  }
  return out;
}

py::tuple jacobian_ab(const Plant& plant, const Vector& x, const Vector& u) {
  const Matrix J = plant.jacobian(x, u);
  const int n = plant.n_states();
  return py::make_tuple(Matrix(J.leftCols(n)), Matrix(J.rightCols(plant.n_inputs())));
}

}  // namespace

void bind_plants(py::module_& m) {
  py::class_<Plant, std::shared_ptr<Plant>>(m, "Plant", "A model xdot = f(x, u).")
      .def_property_readonly("n_states", &Plant::n_states)
      .def_property_readonly("n_inputs", &Plant::n_inputs)
      .def_property_readonly("name", &Plant::name)
      .def_property_readonly("state_names", &Plant::state_names)
      .def_property_readonly("input_names", &Plant::input_names)
      .def_property_readonly("has_jacobian", &Plant::has_jacobian)
      .def("safe_envelope", [](const Plant& plant) {
             const auto names = plant.state_names();
             py::list rules;
             for (const auto& rule : plant.safe_envelope())
               rules.append(py::make_tuple(names[rule.state], rule.lower, rule.upper, rule.description));
             return rules;
           },
           "The plant's safe envelope: a list of (state, lower, upper, description); a run is safe "
           "while lower <= state <= upper (bounds may be infinite).")
      .def("derivatives", &derivatives_many, py::arg("x"), py::arg("u") = Array(std::vector<py::ssize_t>{0}),
           "f(x, u) for one point (1-D arrays) or many (arrays of shape (N, n) and (N, m) or (m,)).")
      .def("jacobian", &jacobian_ab, py::arg("x"), py::arg("u") = Vector(),
           "(A, B) = (df/dx, df/du) at (x, u): exact where the plant has a Jacobian, central "
           "differences otherwise.")
      .def("dependency_pattern", [](const Plant& plant, const Vector& x, const Vector& u) {
             DependencyPattern p = plant.dependency_pattern();
             if (p.size() == 0) {
               plant.check_sizes(x, u);
               p = probe_dependency_pattern(plant, x, u);
             }
             return Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic>(p);
           },
           py::arg("x"), py::arg("u") = Vector(),
           "Boolean (n, n + m) matrix: entry (j, k) is True when f_j depends on z_k, z = [x; u]. "
           "Declared by the plant, or probed around (x, u).");

  py::class_<VanDerPol, Plant, std::shared_ptr<VanDerPol>>(m, "VanDerPol",
      "Van der Pol oscillator: x1' = x2, x2' = mu (1 - x1^2) x2 - x1.")
      .def(py::init<double>(), py::arg("mu") = 1.0)
      .def_property_readonly("mu", &VanDerPol::mu);

  py::class_<LotkaVolterra, Plant, std::shared_ptr<LotkaVolterra>>(m, "LotkaVolterra",
      "Lotka-Volterra: x1' = a x1 - b x1 x2, x2' = c x1 x2 - d x2.")
      .def(py::init<double, double, double, double>(), py::arg("a") = 0.1, py::arg("b") = 0.1,
           py::arg("c") = 0.1, py::arg("d") = 0.1);

  py::class_<LinearPlant, Plant, std::shared_ptr<LinearPlant>>(m, "LinearPlant", "x' = A x + B u.")
      .def(py::init([](const Matrix& A, std::optional<Matrix> B) {
             return std::make_shared<LinearPlant>(A, B ? *B : Matrix(A.rows(), 0));
           }),
           py::arg("A"), py::arg("B") = py::none())
      .def_property_readonly("A", &LinearPlant::A)
      .def_property_readonly("B", &LinearPlant::B);

  py::class_<PythonPlant, Plant, std::shared_ptr<PythonPlant>>(m, "PythonPlant",
      "A plant whose f(x, u) -> xdot (and optionally jacobian(x, u) -> (A, B)) are Python "
      "callables on numpy arrays. Slow, for prototyping.")
      .def(py::init<py::function, int, int, std::optional<py::function>,
                    std::optional<std::vector<std::string>>, std::optional<std::vector<std::string>>,
                    std::string>(),
           py::arg("f"), py::arg("n_states"), py::arg("n_inputs") = 0, py::arg("jacobian") = py::none(),
           py::arg("state_names") = py::none(), py::arg("input_names") = py::none(),
           py::arg("name") = "PythonPlant");
}
