// Small plants with known behaviour, used to validate the QSS2 engine.
#pragma once

#include "plant.hpp"

namespace qsscontrol {

// x1' = x2, x2' = mu (1 - x1^2) x2 - x1 (+ u when it has an input).
class VanDerPol final : public Plant {
 public:
  explicit VanDerPol(double mu = 1.0);
  double mu() const { return mu_; }
  int n_states() const override { return 2; }
  int n_inputs() const override { return 0; }
  std::string name() const override { return "VanDerPol"; }
  void derivatives(const double* x, const double* u, double* xdot) const override;
  bool has_jacobian() const override { return true; }
  void jacobian_column(const double* x, const double* u, int k, double* column) const override;
  void directional_derivative(const double* x, const double* u, const double* dx, const double* du,
                              double* out) const override;
  DependencyPattern dependency_pattern() const override;

 private:
  double mu_;
};

// The predator-prey model of qss-solver's lotka_volterra example:
// x1' = a x1 - b x1 x2, x2' = c x1 x2 - d x2 (all coefficients 0.1 by default).
class LotkaVolterra final : public Plant {
 public:
  LotkaVolterra(double a = 0.1, double b = 0.1, double c = 0.1, double d = 0.1);
  int n_states() const override { return 2; }
  int n_inputs() const override { return 0; }
  std::string name() const override { return "LotkaVolterra"; }
  void derivatives(const double* x, const double* u, double* xdot) const override;
  bool has_jacobian() const override { return true; }
  void jacobian_column(const double* x, const double* u, int k, double* column) const override;
  void directional_derivative(const double* x, const double* u, const double* dx, const double* du,
                              double* out) const override;
  // f and the tangents in one call (the QSS2 event's pass), with the same arithmetic as
  // derivatives and directional_derivative: no virtual call per seed.
  void derivatives_and_tangents(const double* x, const double* u, int count, const double* seeds, double* xdot,
                                double* tangents) const override;
  DependencyPattern dependency_pattern() const override;

 private:
  double a_, b_, c_, d_;
};

// x' = A x + B u.
class LinearPlant final : public Plant {
 public:
  LinearPlant(Matrix A, Matrix B);
  const Matrix& A() const { return A_; }
  const Matrix& B() const { return B_; }
  int n_states() const override { return static_cast<int>(A_.rows()); }
  int n_inputs() const override { return static_cast<int>(B_.cols()); }
  std::string name() const override { return "LinearPlant"; }
  void derivatives(const double* x, const double* u, double* xdot) const override;
  bool has_jacobian() const override { return true; }
  void jacobian_column(const double* x, const double* u, int k, double* column) const override;
  void directional_derivative(const double* x, const double* u, const double* dx, const double* du,
                              double* out) const override;
  DependencyPattern dependency_pattern() const override;

 private:
  Matrix A_, B_;
};

}  // namespace qsscontrol
