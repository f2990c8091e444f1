#include "plants/basic.hpp"

#include <cmath>

namespace qsscontrol {

namespace {
void require_finite(double value, const char* what) {
  if (!std::isfinite(value)) throw std::invalid_argument(std::string(what) + " must be finite");
}
}  // namespace

VanDerPol::VanDerPol(double mu) : mu_(mu) { require_finite(mu, "VanDerPol: mu"); }

void VanDerPol::derivatives(const double* x, const double*, double* xdot) const {
  xdot[0] = x[1];
  xdot[1] = mu_ * (1.0 - x[0] * x[0]) * x[1] - x[0];
}

void VanDerPol::jacobian_column(const double* x, const double*, int k, double* column) const {
  if (k == 0) {
    column[0] = 0.0;
    column[1] = -2.0 * mu_ * x[0] * x[1] - 1.0;
  } else {
    column[0] = 1.0;
    column[1] = mu_ * (1.0 - x[0] * x[0]);
  }
}

void VanDerPol::directional_derivative(const double* x, const double*, const double* dx,
                                       const double*, double* out) const {
  out[0] = dx[1];
  out[1] = (-2.0 * mu_ * x[0] * x[1] - 1.0) * dx[0] + mu_ * (1.0 - x[0] * x[0]) * dx[1];
}

DependencyPattern VanDerPol::dependency_pattern() const {
  DependencyPattern p(2, 2);
  p << false, true, true, true;
  return p;
}

LotkaVolterra::LotkaVolterra(double a, double b, double c, double d) : a_(a), b_(b), c_(c), d_(d) {
  require_finite(a, "LotkaVolterra: a");
  require_finite(b, "LotkaVolterra: b");
  require_finite(c, "LotkaVolterra: c");
  require_finite(d, "LotkaVolterra: d");
}

void LotkaVolterra::derivatives(const double* x, const double*, double* xdot) const {
  xdot[0] = a_ * x[0] - b_ * x[0] * x[1];
  xdot[1] = c_ * x[0] * x[1] - d_ * x[1];
}

void LotkaVolterra::jacobian_column(const double* x, const double*, int k, double* column) const {
  if (k == 0) {
    column[0] = a_ - b_ * x[1];
    column[1] = c_ * x[1];
  } else {
    column[0] = -b_ * x[0];
    column[1] = c_ * x[0] - d_;
  }
}

void LotkaVolterra::directional_derivative(const double* x, const double*, const double* dx,
                                           const double*, double* out) const {
  out[0] = (a_ - b_ * x[1]) * dx[0] - b_ * x[0] * dx[1];
  out[1] = c_ * x[1] * dx[0] + (c_ * x[0] - d_) * dx[1];
}

namespace {
// The tangent loop of LotkaVolterra::derivatives_and_tangents. Seeds and tangents are distinct
// arrays: restrict (on parameters, where GCC honours it) spares the loop the run-time overlap
// checks that cost more than its two or three iterations.
void lotka_volterra_tangents(double a, double b, double c, double d, const double* __restrict x, int count,
                             const double* __restrict seeds, double* __restrict tangents) {
  for (int j = 0; j < count; ++j) {
    const double* dx = seeds + 2 * j;  // z = x: no inputs
    tangents[2 * j] = (a - b * x[1]) * dx[0] - b * x[0] * dx[1];
    tangents[2 * j + 1] = c * x[1] * dx[0] + (c * x[0] - d) * dx[1];
  }
}
}  // namespace

void LotkaVolterra::derivatives_and_tangents(const double* x, const double*, int count, const double* seeds,
                                             double* xdot, double* tangents) const {
  xdot[0] = a_ * x[0] - b_ * x[0] * x[1];
  xdot[1] = c_ * x[0] * x[1] - d_ * x[1];
  lotka_volterra_tangents(a_, b_, c_, d_, x, count, seeds, tangents);
}

DependencyPattern LotkaVolterra::dependency_pattern() const {
  return DependencyPattern::Constant(2, 2, true);
}

LinearPlant::LinearPlant(Matrix A, Matrix B) : A_(std::move(A)), B_(std::move(B)) {
  if (A_.rows() == 0 || A_.rows() != A_.cols())
    throw std::invalid_argument("LinearPlant: A must be square and non-empty, got " +
                                std::to_string(A_.rows()) + "x" + std::to_string(A_.cols()));
  if (B_.rows() != A_.rows())
    throw std::invalid_argument("LinearPlant: B must have as many rows as A (" +
                                std::to_string(A_.rows()) + "), got " + std::to_string(B_.rows()));
  if (!A_.allFinite()) throw std::invalid_argument("LinearPlant: A has non-finite entries");
  if (!B_.allFinite()) throw std::invalid_argument("LinearPlant: B has non-finite entries");
}

void LinearPlant::derivatives(const double* x, const double* u, double* xdot) const {
  Eigen::Map<Vector> out(xdot, n_states());
  out.noalias() = A_ * Eigen::Map<const Vector>(x, n_states());
  if (n_inputs() > 0) out.noalias() += B_ * Eigen::Map<const Vector>(u, n_inputs());
}

void LinearPlant::jacobian_column(const double*, const double*, int k, double* column) const {
  Eigen::Map<Vector> out(column, n_states());
  out = k < n_states() ? A_.col(k) : B_.col(k - n_states());
}

void LinearPlant::directional_derivative(const double*, const double*, const double* dx,
                                         const double* du, double* out) const {
  Eigen::Map<Vector> result(out, n_states());
  result.noalias() = A_ * Eigen::Map<const Vector>(dx, n_states());
  if (n_inputs() > 0) result.noalias() += B_ * Eigen::Map<const Vector>(du, n_inputs());
}

DependencyPattern LinearPlant::dependency_pattern() const {
  DependencyPattern p(n_states(), n_states() + n_inputs());
  p << (A_.array() != 0.0), (B_.array() != 0.0);
  return p;
}

}  // namespace qsscontrol
