#include "python_plant.hpp"

#include <sstream>

namespace py = pybind11;

namespace qsscontrol {

namespace {
std::string describe(const double* values, int count) {
  std::ostringstream out;
  out.precision(17);
  out << '[';
  for (int i = 0; i < count; ++i) out << (i ? ", " : "") << values[i];
  out << ']';
  return out.str();
}

std::string shape_of(const py::array& a) {
  std::ostringstream out;
  out << '(';
  for (py::ssize_t d = 0; d < a.ndim(); ++d) out << (d ? ", " : "") << a.shape(d);
  out << (a.ndim() == 1 ? ",)" : ")");
  return out.str();
}
}  // namespace

PythonPlant::PythonPlant(py::function f, int n_states, int n_inputs,
                         std::optional<py::function> jacobian,
                         std::optional<std::vector<std::string>> state_names,
                         std::optional<std::vector<std::string>> input_names, std::string name)
    : f_(std::move(f)), jacobian_(std::move(jacobian)), n_(n_states), m_(n_inputs), name_(std::move(name)) {
  if (n_ <= 0) throw std::invalid_argument("PythonPlant: n_states must be > 0, got " + std::to_string(n_));
  if (m_ < 0) throw std::invalid_argument("PythonPlant: n_inputs must be >= 0, got " + std::to_string(m_));
  if (state_names) {
    if (static_cast<int>(state_names->size()) != n_)
      throw std::invalid_argument("PythonPlant: state_names needs " + std::to_string(n_) + " names");
    state_names_ = *state_names;
  }
  if (input_names) {
    if (static_cast<int>(input_names->size()) != m_)
      throw std::invalid_argument("PythonPlant: input_names needs " + std::to_string(m_) + " names");
    input_names_ = *input_names;
  }
}

std::vector<std::string> PythonPlant::state_names() const {
  return state_names_.empty() ? Plant::state_names() : state_names_;
}
std::vector<std::string> PythonPlant::input_names() const {
  return input_names_.empty() ? Plant::input_names() : input_names_;
}

py::object PythonPlant::call(const py::function& function, const char* what, const double* x,
                             const double* u) const {
  py::gil_scoped_acquire gil;
  py::array_t<double> xa(n_, x), ua(m_, u);
  try {
    return function(xa, ua);
  } catch (py::error_already_set& error) {
    // Keep the user's own exception type and traceback; say where it came from.
    std::string note = name_ + "." + what + " raised at x = " + describe(x, n_) + ", u = " + describe(u, m_);
    if (py::hasattr(error.value(), "add_note")) error.value().attr("add_note")(note);
    throw;
  }
}

py::array_t<double> PythonPlant::real_array(const py::object& value, const std::string& what,
                                            const std::string& expected) const {
  const std::string prefix = name_ + ": " + what + " must return " + expected + ", got ";
  if (value.is_none()) throw std::invalid_argument(prefix + "None");
  py::array array;
  try {
    array = py::array::ensure(value);
  } catch (const py::error_already_set&) {
  }
  if (!array) throw std::invalid_argument(prefix + "a " + std::string(py::str(py::type::of(value).attr("__name__"))));
  const char kind = array.dtype().kind();
  if (kind == 'c') throw std::invalid_argument(prefix + "complex values");
  if (kind != 'f' && kind != 'i' && kind != 'u' && kind != 'b')
    throw std::invalid_argument(prefix + "an array of dtype " + std::string(py::str(array.dtype())));
  return py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(array);
}

void PythonPlant::derivatives(const double* x, const double* u, double* xdot) const {
  py::gil_scoped_acquire gil;
  const std::string expected = "an array of shape (" + std::to_string(n_) + ",)";
  py::array_t<double> result = real_array(call(f_, "f", x, u), "f(x, u)", expected);
  if (result.ndim() != 1 || result.shape(0) != n_)
    throw std::invalid_argument(name_ + ": f(x, u) must return " + expected + ", got shape " + shape_of(result));
  std::copy(result.data(), result.data() + n_, xdot);
}

void PythonPlant::jacobian_column(const double* x, const double* u, int k, double* column) const {
  py::gil_scoped_acquire gil;
  Vector z(n_ + m_);
  std::copy(x, x + n_, z.data());
  std::copy(u, u + m_, z.data() + n_);
  if (cached_z_.size() != z.size() || cached_z_ != z) {
    const py::object result = call(*jacobian_, "jacobian", x, u);
    const std::string expected = "(A, B) with shapes (" + std::to_string(n_) + ", " + std::to_string(n_) +
                                 ") and (" + std::to_string(n_) + ", " + std::to_string(m_) + ")";
    if (!(py::isinstance<py::tuple>(result) || py::isinstance<py::list>(result)) || py::len(result) != 2)
      throw std::invalid_argument(name_ + ": jacobian(x, u) must return " + expected + ", got " +
                                  (result.is_none() ? std::string("None")
                                                    : "a " + std::string(py::str(py::type::of(result).attr("__name__")))));
    const py::sequence parts = result.cast<py::sequence>();
    const auto A = real_array(parts[0], "jacobian(x, u)", expected);
    const auto B = real_array(parts[1], "jacobian(x, u)", expected);
    const bool b_ok = (B.ndim() == 2 && B.shape(0) == n_ && B.shape(1) == m_) || (m_ == 0 && B.size() == 0);
    if (A.ndim() != 2 || A.shape(0) != n_ || A.shape(1) != n_ || !b_ok)
      throw std::invalid_argument(name_ + ": jacobian(x, u) must return " + expected + ", got shapes " +
                                  shape_of(A) + " and " + shape_of(B));
    cached_jacobian_.resize(n_, n_ + m_);
    for (int j = 0; j < n_; ++j) {
      for (int i = 0; i < n_; ++i) cached_jacobian_(j, i) = A.at(j, i);
      for (int i = 0; i < m_; ++i) cached_jacobian_(j, n_ + i) = B.at(j, i);
    }
    cached_z_ = z;
  }
  Eigen::Map<Vector>(column, n_) = cached_jacobian_.col(k);
}

}  // namespace qsscontrol
