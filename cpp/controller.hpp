// Objective directed control (section 3 of the paper): at every QSS2 event, for each
// objective k with actuator set a_k, c = E_k Gamma(tau)[:, a_k] + tau (u - u_f)[a_k]^T P[a_k, a_k],
// and each input slope minimises c u_dot within its bounds: bang-bang as in the paper (eq. 17),
// or, by default, in proportion to c inside a boundary layer (see objective_directed_slope),
// with E taken where the state is predicted to be after the horizon.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "executor.hpp"
#include "qss2.hpp"

namespace qsscontrol {

// A convex scalar function of the state and its gradient E = dv/dx.
class Objective {
 public:
  virtual ~Objective() = default;
  virtual std::string name() const = 0;
  virtual double value(const double* x) const = 0;
  virtual void gradient(const double* x, double* E) const = 0;
};

// v(x) = sum_i w_i (x_{s_i} - r_i)^2 over chosen states s_i.
class QuadraticObjective final : public Objective {
 public:
  QuadraticObjective(std::string name, std::vector<int> states, std::vector<double> weights,
                     std::vector<double> references);
  std::string name() const override { return name_; }
  double value(const double* x) const override;
  void gradient(const double* x, double* E) const override;
  const std::vector<int>& states() const { return states_; }
  const std::vector<double>& references() const { return references_; }
  void set_reference(int state, double reference);  // state: index into x

 private:
  std::string name_;
  std::vector<int> states_;
  std::vector<double> weights_, references_;
};

struct Horizon {
  enum class Policy { Literal, Fixed, AtLeast };
  Policy policy = Policy::AtLeast;
  // Fixed: tau = length. AtLeast: tau = max(time to next integrator event, length).
  double length = 1.8;
  // Caps the literal and at-least horizons when no integrator event is scheduled (or one is
  // very far), since Gamma grows without bound with tau.
  double max_length = 60.0;
  static constexpr double kLongest = 600.0;      // [s], bound on length
  static constexpr double kLongestCap = 3600.0;  // [s], bound on max_length
};
Horizon::Policy horizon_policy(const std::string& name);
const char* horizon_policy_name(Horizon::Policy policy);

struct ControllerConfig {
  std::vector<std::shared_ptr<Objective>> objectives;
  std::vector<std::vector<int>> actuator_sets;  // one per objective, disjoint (eq. 19)
  Vector rate_limit;  // |u_dot_i| <= rate_limit_i, > 0
  Vector lower, upper;  // saturation limits the controller keeps the inputs within
  Matrix P;  // symmetric positive definite, m x m
  Vector u_f;  // preset input levels
  int series_terms = 0;  // N terms of the Gamma series; 0 means n (the number of states)
  Horizon horizon;
  // The defaults of these two are the paper's equations; the scenario preset (scenario.hpp)
  // turns on the boundary layer and the predicted gradient.
  // The slope rule: each u_dot_i minimises c_i u_dot_i + (kappa_i / 2) u_dot_i^2 within its
  // bounds, kappa_i = boundary_layer tau^2 sum_{b in a_k} |P_bi| (the penalty's own
  // curvature in the slope; see objective_directed_slope). 0 is the paper's bang-bang rule.
  double boundary_layer = 0.0;
  static constexpr double kWidestBoundaryLayer = 1000.0;
  // Where the gradient E of each objective is taken: Current, at the quantised state x_bar
  // (eqs. 10-15 as written); Predicted, at the state the linear model's free response
  // reaches after the horizon, x(t) + integral_0^tau e^{A s} ds x_dot(t), from the QSS2 state
  // trajectory x(t) (not its quantised copy).
  enum class Gradient { Current, Predicted };
  Gradient gradient = Gradient::Current;
};
ControllerConfig::Gradient gradient_point(const std::string& name);
const char* gradient_point_name(ControllerConfig::Gradient point);

// The slope of one input: the minimiser of c u_dot + (curvature / 2) u_dot^2 over
// down <= u_dot <= up, that is -c / curvature clipped to the bounds; with curvature = 0 it is
// eq. (17): down when c > 0, up when c < 0 (0 when c = 0). The result always lies in
// [down, up] (given down <= up): the bounds of eq. (16) hold as in the paper.
double objective_directed_slope(double c, double down, double up, double curvature);

// integral_0^horizon e^{A s} ds v: how far the linear model x_ddot = A x_dot, started at
// rate v, moves the state over the horizon, to rounding. work is scratch space (n x 4,
// resized once, so repeated calls do not allocate).
void free_response_displacement(const Eigen::Ref<const Matrix>& A, const Eigen::Ref<const Vector>& v,
                                double horizon, Vector& displacement, Matrix& work);

class Controller : public Component, public Qss2Observer {
 public:
  Controller(Qss2& qss, ControllerConfig config);

  // Integrator events trigger a control calculation; the controller's own input events do not.
  void after_event(Qss2& qss, EventKind kind, int index, double time) override;
  // Slot 0..m-1: input i reaches its limit and stops there; slot m: the first calculation.
  void on_event(int slot, double time) override;

  // One control calculation at `time`: solves eq. (17) per objective and applies the slopes.
  void solve(double time);

  // Changes the allocation (e.g. an actuator failed); takes effect at the next calculation.
  void set_actuator_sets(std::vector<std::vector<int>> sets);
  // An input that failed: held at `value` with zero slope, in no actuator set.
  void fail_input(double time, int input, double value);

  // The preset level u_f of one input (e.g. the trim rpm for a new speed reference).
  void set_preset(int input, double value);

  double horizon(double time) const;
  // c_k for objective k at the current operating point, over its actuator set (in order).
  const std::vector<Vector>& last_c() const { return last_c_; }
  const ControllerConfig& config() const { return config_; }
  std::int64_t control_calculations() const { return calculations_; }
  double last_horizon() const { return last_horizon_; }
  // Gamma(tau) = sum_{k<N} A^k tau^(k+1)/(k+1)! B, formed explicitly (for tests and plots).
  static Matrix gamma(const Matrix& A, const Matrix& B, double tau, int terms);

 private:
  void validate();
  void schedule_limit(int input, double time);

  Qss2& qss_;
  ControllerConfig config_;
  int id_ = -1;
  int n_ = 0, m_ = 0;
  std::vector<char> failed_;
  std::int64_t calculations_ = 0;
  double last_horizon_ = 0.0;
  std::vector<Vector> last_c_;
  // Scratch, sized once. One row per objective, so that all objectives share each product
  // with A; row-major so that a row is the contiguous gradient an objective writes.
  using RowMajorMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  RowMajorMatrix gradients_, sums_, a_rows_;
  Vector x_bar_, new_slope_, values_, term_, next_term_;
  Vector gradient_point_, state_rate_, displacement_;
  Matrix displacement_work_;
  std::vector<int> changed_;
  std::vector<double> changed_values_, changed_slopes_;
};

}  // namespace qsscontrol
