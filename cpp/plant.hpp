// The plant interface: xdot = f(x, u), with optional exact Jacobian columns and a declared
// dependency pattern. Everything the QSS2 engine and the controller need from a model.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace qsscontrol {

using Vector = Eigen::VectorXd;
using Matrix = Eigen::MatrixXd;
// pattern(j, k) is true when f_j may depend on z_k, z = [x; u].
using DependencyPattern = Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic>;

// Raised by a plant evaluated outside the domain of its model (a singularity, a complex value).
// The message names the condition; the simulator adds the time and the state.
class ModelDomainError : public std::domain_error {
 public:
  using std::domain_error::domain_error;
};

// Raised when a simulation cannot go on; the message names the time and the state.
class SimulationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// One bound of a plant's safe envelope: the run is safe while lower <= x[state] <= upper
// (either bound may be infinite). `description` says what leaving it means.
struct EnvelopeRule {
  int state;
  double lower, upper;
  std::string description;
};

class Plant {
 public:
  virtual ~Plant() = default;

  virtual int n_states() const = 0;
  virtual int n_inputs() const = 0;
  virtual std::string name() const = 0;
  // Defaults: x0, x1, ... and u0, u1, ...
  virtual std::vector<std::string> state_names() const;
  virtual std::vector<std::string> input_names() const;
  // True for a state that is an angle (x and x + 2 pi are the same attitude): objectives take
  // its wrapped error and its relative quantum follows the wrapped value.
  virtual bool is_angle(int /*state*/) const { return false; }

  // xdot = f(x, u). Arrays of n_states, n_inputs and n_states doubles. Throws
  // ModelDomainError outside the model's domain; never returns NaN silently.
  virtual void derivatives(const double* x, const double* u, double* xdot) const = 0;

  // Column k of df/dz, z = [x; u], computed exactly. Only called when has_jacobian().
  virtual bool has_jacobian() const { return false; }
  virtual void jacobian_column(const double* x, const double* u, int k, double* column) const;
  // (df/dx) dx + (df/du) du at (x, u), exactly. Only called when has_jacobian(). The default
  // sums the columns; plants that can do it in one pass (dual numbers) override it.
  virtual void directional_derivative(const double* x, const double* u, const double* dx,
                                      const double* du, double* out) const;
  // f(x, u) and the products (df/dz) s_j with `count` seed directions s_j, z = [x; u], in as
  // few passes as the plant can (dual numbers carry f as their value part). `seeds` holds the
  // s_j as columns of an (n + m) x count column-major array; `tangents` receives n x count.
  // Only called when has_jacobian(). The default evaluates f and each product separately.
  virtual void derivatives_and_tangents(const double* x, const double* u, int count, const double* seeds,
                                        double* xdot, double* tangents) const;

  // A plant capability for the integrator event that prefetches the input columns: f, the
  // products (df/dz) s_j for count <= input_columns_pass_seeds() seeds (laid out as above) and
  // all m input columns df/du (input_columns: n x m, column-major) in one pass, bit for bit what
  // derivatives_and_tangents gives with the seeds s_j followed by the m input unit vectors.
  // 0 (the default): not offered, the integrator calls derivatives_and_tangents.
  virtual int input_columns_pass_seeds() const { return 0; }
  virtual void derivatives_tangents_and_input_columns(const double* /*x*/, const double* /*u*/, int /*count*/,
                                                      const double* /*seeds*/, double* /*xdot*/,
                                                      double* /*tangents*/, double* /*input_columns*/) const {
    throw std::logic_error(name() + ": derivatives_tangents_and_input_columns is not offered");
  }

  // The structural pattern of df/dz, n_states x (n_states + n_inputs). An empty matrix
  // means "not declared": the simulator then finds it by probing.
  virtual DependencyPattern dependency_pattern() const { return {}; }

  // The bounds within which a run of this plant is safe (none declared by default). A
  // closed-loop scenario records the first time and state at which each is left.
  virtual std::vector<EnvelopeRule> safe_envelope() const { return {}; }

  // Convenience wrappers with size checks, for callers outside the hot loop.
  Vector evaluate(const Vector& x, const Vector& u) const;
  // df/dz as one n x (n + m) matrix: exact columns when has_jacobian(), otherwise central
  // differences with a step scaled to each variable.
  Matrix jacobian(const Vector& x, const Vector& u) const;

  void check_sizes(const Vector& x, const Vector& u) const;
  // Raises ModelDomainError naming the first non-finite component of f.
  void check_finite_derivatives(const double* xdot) const;
};

// An angle in (-pi, pi].
inline double wrap_angle(double angle) {
  const double wrapped = std::remainder(angle, 2.0 * 3.14159265358979323846);  // in [-pi, pi]
  return wrapped <= -3.14159265358979323846 ? wrapped + 2.0 * 3.14159265358979323846 : wrapped;
}

// Finds the dependency pattern by perturbing each z_k around a few points near (x, u).
DependencyPattern probe_dependency_pattern(const Plant& plant, const Vector& x, const Vector& u);

// Forward-difference step for z_k: the square root of machine epsilon, relative to |z_k|
// but never below that absolute size, so that zero-valued variables are still perturbed.
double difference_step(double z);

}  // namespace qsscontrol
