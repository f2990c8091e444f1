#include "plant.hpp"

#include <cmath>
#include <limits>
#include <sstream>

namespace qsscontrol {

namespace {
std::vector<std::string> numbered(const char* prefix, int count) {
  std::vector<std::string> names;
  names.reserve(count);
  for (int i = 0; i < count; ++i) names.push_back(prefix + std::to_string(i));
  return names;
}
}  // namespace

std::vector<std::string> Plant::state_names() const { return numbered("x", n_states()); }
std::vector<std::string> Plant::input_names() const { return numbered("u", n_inputs()); }

void Plant::jacobian_column(const double*, const double*, int, double*) const {
  throw std::logic_error(name() + ": jacobian_column called on a plant without a Jacobian");
}

void Plant::directional_derivative(const double* x, const double* u, const double* dx,
                                   const double* du, double* out) const {
  const int n = n_states(), m = n_inputs();
  Eigen::Map<Vector> result(out, n);
  result.setZero();
  Vector column(n);
  for (int k = 0; k < n + m; ++k) {
    const double weight = k < n ? dx[k] : du[k - n];
    if (weight == 0.0) continue;
    jacobian_column(x, u, k, column.data());
    result += weight * column;
  }
}

void Plant::derivatives_and_tangents(const double* x, const double* u, int count, const double* seeds,
                                     double* xdot, double* tangents) const {
  const int n = n_states(), z = n + n_inputs();
  derivatives(x, u, xdot);
  for (int j = 0; j < count; ++j)
    directional_derivative(x, u, seeds + j * z, seeds + j * z + n, tangents + j * n);
}

void Plant::check_sizes(const Vector& x, const Vector& u) const {
  if (x.size() != n_states()) {
    std::ostringstream msg;
    msg << name() << ": x has " << x.size() << " elements, expected " << n_states();
    throw std::invalid_argument(msg.str());
  }
  if (u.size() != n_inputs()) {
    std::ostringstream msg;
    msg << name() << ": u has " << u.size() << " elements, expected " << n_inputs();
    throw std::invalid_argument(msg.str());
  }
  for (int i = 0; i < x.size(); ++i)
    if (!std::isfinite(x[i]))
      throw std::invalid_argument(name() + ": x[" + std::to_string(i) + "] (" +
                                  state_names()[i] + ") is not finite");
  for (int i = 0; i < u.size(); ++i)
    if (!std::isfinite(u[i]))
      throw std::invalid_argument(name() + ": u[" + std::to_string(i) + "] (" +
                                  input_names()[i] + ") is not finite");
}

Vector Plant::evaluate(const Vector& x, const Vector& u) const {
  check_sizes(x, u);
  Vector xdot(n_states());
  derivatives(x.data(), u.data(), xdot.data());
  check_finite_derivatives(xdot.data());
  return xdot;
}

void Plant::check_finite_derivatives(const double* xdot) const {
  for (int j = 0; j < n_states(); ++j)
    if (!std::isfinite(xdot[j]))
      throw ModelDomainError(name() + ": f(x, u)[" + std::to_string(j) + "] (d" + state_names()[j] +
                             "/dt) is not finite");
}

double difference_step(double z) {
  return std::sqrt(std::numeric_limits<double>::epsilon()) * std::max(1.0, std::abs(z));
}

Matrix Plant::jacobian(const Vector& x, const Vector& u) const {
  check_sizes(x, u);
  const int n = n_states(), m = n_inputs();
  Matrix J(n, n + m);
  if (has_jacobian()) {
    for (int k = 0; k < n + m; ++k) jacobian_column(x.data(), u.data(), k, J.col(k).data());
    return J;
  }
  // Central differences: the step balances truncation (h^2) against rounding (eps/h).
  Vector z(n + m);
  z << x, u;
  Vector fp(n), fm(n);
  for (int k = 0; k < n + m; ++k) {
    const double h = std::cbrt(std::numeric_limits<double>::epsilon()) * std::max(1.0, std::abs(z[k]));
    Vector zp = z, zm = z;
    zp[k] += h;
    zm[k] -= h;
    derivatives(zp.data(), zp.data() + n, fp.data());
    derivatives(zm.data(), zm.data() + n, fm.data());
    J.col(k) = (fp - fm) / (zp[k] - zm[k]);
  }
  return J;
}

DependencyPattern probe_dependency_pattern(const Plant& plant, const Vector& x, const Vector& u) {
  const int n = plant.n_states(), m = plant.n_inputs();
  DependencyPattern pattern = DependencyPattern::Constant(n, n + m, false);
  Vector z(n + m);
  z << x, u;
  Vector f0(n), f1(n);
  // Three base points guard against a derivative that happens to vanish at one point.
  const double offsets[] = {0.0, 0.137, -0.291};
  for (double offset : offsets) {
    Vector base = z;
    for (int k = 0; k < n + m; ++k) base[k] += offset * difference_step(z[k]) * 1e4;
    plant.derivatives(base.data(), base.data() + n, f0.data());
    for (int k = 0; k < n + m; ++k) {
      Vector probe = base;
      probe[k] += 1e-3 * std::max(1.0, std::abs(base[k]));
      plant.derivatives(probe.data(), probe.data() + n, f1.data());
      for (int j = 0; j < n; ++j)
        if (f1[j] != f0[j]) pattern(j, k) = true;
    }
  }
  return pattern;
}

}  // namespace qsscontrol
