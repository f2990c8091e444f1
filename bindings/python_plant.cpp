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

py::array_t<double> PythonPlant::call_arrays(const py::function& function, const char* what,
                                             const double* x, const double* u) const {
  py::gil_scoped_acquire gil;
  py::array_t<double> xa(n_, x), ua(m_, u);
  try {
    return py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(function(xa, ua));
  } catch (py::error_already_set& error) {
    // Keep the user's own exception type and traceback; say where it came from.
    std::string note = name_ + "." + what + " raised at x = " + describe(x, n_) + ", u = " + describe(u, m_);
    if (py::hasattr(error.value(), "add_note")) error.value().attr("add_note")(note);
    throw;
  }
}

void PythonPlant::derivatives(const double* x, const double* u, double* xdot) const {
  py::gil_scoped_acquire gil;
  py::array_t<double> result = call_arrays(f_, "f", x, u);
  if (!result || result.ndim() != 1 || result.shape(0) != n_)
    throw std::invalid_argument(name_ + ": f(x, u) must return an array of shape (" + std::to_string(n_) +
                                ",), got " + (result ? shape_of(result) : std::string("a non-array")));
  std::copy(result.data(), result.data() + n_, xdot);
}

void PythonPlant::jacobian_column(const double* x, const double* u, int k, double* column) const {
  py::gil_scoped_acquire gil;
  Vector z(n_ + m_);
  std::copy(x, x + n_, z.data());
  std::copy(u, u + m_, z.data() + n_);
  if (cached_z_.size() != z.size() || cached_z_ != z) {
    py::array_t<double> xa(n_, x), ua(m_, u);
    py::object result;
    try {
      result = (*jacobian_)(xa, ua);
    } catch (py::error_already_set& error) {
      std::string note = name_ + ".jacobian raised at x = " + describe(x, n_) + ", u = " + describe(u, m_);
      if (py::hasattr(error.value(), "add_note")) error.value().attr("add_note")(note);
      throw;
    }
    const std::string expected = "(A, B) with shapes (" + std::to_string(n_) + ", " + std::to_string(n_) +
                                 ") and (" + std::to_string(n_) + ", " + std::to_string(m_) + ")";
    py::tuple parts;
    try {
      parts = result.cast<py::tuple>();
    } catch (const py::cast_error&) {
      throw std::invalid_argument(name_ + ": jacobian(x, u) must return " + expected);
    }
    if (parts.size() != 2) throw std::invalid_argument(name_ + ": jacobian(x, u) must return " + expected);
    auto A = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(parts[0]);
    auto B = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(parts[1]);
    const bool b_ok = B && ((B.ndim() == 2 && B.shape(0) == n_ && B.shape(1) == m_) || (m_ == 0 && B.size() == 0));
    if (!A || A.ndim() != 2 || A.shape(0) != n_ || A.shape(1) != n_ || !b_ok)
      throw std::invalid_argument(name_ + ": jacobian(x, u) must return " + expected);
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
