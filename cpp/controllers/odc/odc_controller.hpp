// Objective directed control (section 3 of the paper): at every QSS2 event, for each
// objective k with actuator set a_k, c = E_k Gamma(tau)[:, a_k] + tau (u - u_f)[a_k]^T P[a_k, a_k],
// and each input slope minimises c u_dot within its bounds: bang-bang as in the paper (eq. 17),
// or, by default, in proportion to c inside a boundary layer (see objective_directed_slope),
// with E taken where the state is predicted to be after the horizon.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "actuators.hpp"
#include "control.hpp"
#include "executor.hpp"
#include "integrator.hpp"
#include "qss2.hpp"  // the integrator most users build the controller on
#include "state_source.hpp"

namespace qsscontrol {

// A convex scalar function of the state and its gradient E = dv/dx.
class Objective {
 public:
  virtual ~Objective() = default;
  virtual std::string name() const = 0;
  virtual double value(const double* x) const = 0;
  virtual void gradient(const double* x, double* E) const = 0;
  // The states of its terms, for the adaptive horizon (empty: the gradient as a whole). An
  // objective that declares them reads only those states in value() and gradient(), and its
  // gradient is zero elsewhere: the controller predicts only those states.
  virtual std::vector<int> term_states() const { return {}; }
};

// v(x) = sum_i w_i e_i^2 over chosen states s_i, e_i = x_{s_i} - r_i. For an angle state
// (angles[i]) e_i is the wrapped error in (-pi, pi], the shortest turn, in the value and the
// gradient alike; its reference is normalised to (-pi, pi].
class QuadraticObjective final : public Objective {
 public:
  QuadraticObjective(std::string name, std::vector<int> states, std::vector<double> weights,
                     std::vector<double> references, std::vector<bool> angles = {});
  std::string name() const override { return name_; }
  double value(const double* x) const override;
  void gradient(const double* x, double* E) const override;
  const std::vector<int>& states() const { return states_; }
  const std::vector<double>& references() const { return references_; }
  const std::vector<bool>& angles() const { return angles_; }
  void set_reference(int state, double reference);  // state: index into x
  std::vector<int> term_states() const override { return states_; }

 private:
  double error(std::size_t term, const double* x) const;
  std::string name_;
  std::vector<int> states_;
  std::vector<double> weights_, references_;
  std::vector<bool> angles_;
};


struct Horizon {
  enum class Policy { Literal, Fixed, AtLeast, Adaptive };
  Policy policy = Policy::Adaptive;
  // Fixed: tau = length. AtLeast: tau = max(time to next integrator event, length).
  // Adaptive: per actuator, from the local linear model (adaptive_multiples in odc_controller.cpp):
  // at least `length`, long enough that the actuator's predicted effect on each persistent term
  // of its objective has its long-run sign, at most the largest length 2^j <= max_length.
  double length = 1.8;
  // Caps the literal and at-least horizons when no integrator event is scheduled (or one is
  // very far), since Gamma grows without bound with tau.
  double max_length = 60.0;
  static constexpr double kLongest = 600.0;      // [s], bound on length
  static constexpr double kLongestCap = 3600.0;  // [s], bound on max_length
  // Adaptive: tau = max(length, kSettleMargin x the latest settling time of a sign): the
  // response has then recovered its initial wrong-way excursion (1.13 x at trim, 0.5-1.8 m/s).
  static constexpr double kSettleMargin = 1.125;
  static constexpr double kWidestGrid = 1099511627776.0;  // 2^40: bound on max_length / length (adaptive)
};
Horizon::Policy horizon_policy(const std::string& name);
const char* horizon_policy_name(Horizon::Policy policy);

// Phi(h 2^j) and rows e W(h 2^j), W(tau) = int_0^tau e^{A s} ds, j = 0..levels, for a set of
// row vectors e: the Taylor series at h with ||A h||_1 <= 1/8, then doubling,
// Phi(2t) = Phi(t)^2 and e W(2t) = e W(t) (I + Phi(t)). e W(k h) for any 1 <= k <= 2^levels
// follows from the binary digits of k, W(a + b) = W(a) + W(b) Phi(a), with row products
// only. Gamma = W B. All storage is sized at construction; build() allocates nothing.
// A build with the same A, rows, step and levels as the last one (bit for bit) returns at
// once: the ladder it would make is the one it holds. In the closed loop A is unchanged after
// an event of a state that nothing reads (the AUVs' x, y, z): 187 of the paper run's 1842
// calculations.
class GammaLadder {
 public:
  static constexpr int kMaxLevels = 62;
  GammaLadder() = default;
  GammaLadder(int n, int rows);
  // The number of halvings of tau that brings ||A tau||_1 down to the Taylor range.
  static int halvings(const double* a_rows, int n, double tau);
  // A row-major n x n, e_rows row-major rows x n.
  void build(const double* a_rows, const double* e_rows, double h, int levels);
  double step() const { return h_; }
  int levels() const { return levels_; }
  std::int64_t builds() const { return builds_; }  // calls of build(), reused or not
  std::int64_t reuses() const { return reuses_; }
  const double* row(int level, int r) const { return &rows_[(static_cast<std::size_t>(level) * rows_n_ + r) * n_]; }
  // e_r W(k h) into out (n values); 1 <= k <= 2^levels.
  void row_at(int r, std::uint64_t k, double* out) const;

 private:
  int n_ = 0, rows_n_ = 0, levels_ = 0;
  double h_ = 0.0;
  std::vector<double> phi_, rows_, scratch_;  // phi_: kMaxLevels n x n, rows_: (kMaxLevels + 1) rows x n
  mutable std::vector<double> held_;
  // The inputs of the last build, for reuse.
  bool built_ = false;
  std::vector<double> last_a_, last_e_;
  std::int64_t builds_ = 0, reuses_ = 0;
};

// E W(tau) by the paper's series truncated at `terms` (eq. 13 without B), rows x n into out:
// the kernel of the series_terms > 0 path, for the benchmark.
void series_gamma_rows(const double* a_rows, int n, const double* e_rows, int rows, double tau, int terms,
                       double* out);

struct ControllerConfig {
  std::vector<std::shared_ptr<Objective>> objectives;
  std::vector<std::vector<int>> actuator_sets;  // one per objective, disjoint (eq. 19)
  Vector rate_limit;  // |u_dot_i| <= rate_limit_i, > 0
  Vector lower, upper;  // saturation limits the controller keeps the inputs within
  Matrix P;  // symmetric positive definite, m x m
  Vector u_f;  // preset input levels
  // 0: Gamma exact (scaling and squaring). N > 0: the paper's series (eq. 13) truncated at N
  // terms, kept for comparison; it is far off beyond a few seconds.
  int series_terms = 0;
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
  // reaches after the horizon, x(t) + W(tau) x_dot(t), W(tau) = integral_0^tau e^{A s} ds (the
  // rows of the same ladder as Gamma = W B), from the QSS2 state trajectory x(t) (not its
  // quantised copy); with the adaptive horizon, after each input's own tau.
  enum class Gradient { Current, Predicted };
  Gradient gradient = Gradient::Current;
  // The plant's safe envelope as a constraint on the slopes: an input whose held effect on a
  // guarded state is the largest (at least half the largest of any input) turns at its rate
  // bound back toward the envelope when the free response after its tau leaves it.
  bool envelope_guard = false;
};
ControllerConfig::Gradient gradient_point(const std::string& name);
const char* gradient_point_name(ControllerConfig::Gradient point);

// The slope of one input: the minimiser of c u_dot + (curvature / 2) u_dot^2 over
// down <= u_dot <= up, that is -c / curvature clipped to the bounds; with curvature = 0 it is
// eq. (17): down when c > 0, up when c < 0 (0 when c = 0). The result always lies in
// [down, up] (given down <= up): the bounds of eq. (16) hold as in the paper.
double objective_directed_slope(double c, double down, double up, double curvature);

// Objective directed control as a ClosedLoopController: event-driven (period 0), it computes
// after every integrator event. It reads the state through a StateSource and the linear model
// (the held Jacobian) from the integrator, and applies its slopes through the Actuators, whose
// limits it respects in its bounds.
class OdcController final : public ClosedLoopController {
 public:
  using RowMajorMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  // A component of a closed loop assembled elsewhere (closed_loop.hpp): the caller owns the
  // actuators and the state source and runs the controller with a ControllerDriver. The
  // config's rate_limit, lower and upper are not used (the actuators' are).
  OdcController(Integrator& integrator, Actuators& actuators, const StateSource& source, ControllerConfig config);
  // Stand-alone: its own actuators (the config's limits), the true state and a driver, so that
  // it runs as soon as the executor does.
  OdcController(Integrator& integrator, ControllerConfig config);
  ~OdcController() override;

  std::string name() const override { return "odc"; }
  void start(double time) override;
  // One control calculation at `time`: solves eq. (17) per objective and applies the slopes.
  void update(double time) override { solve(time); }
  void solve(double time);

  bool has_reference(int state) const override;
  // The first objective with a term in `state` (as the waypoint guidance needs: one term each
  // in the surge speed, the heading and the depth).
  void set_reference(int state, double value) override;
  double reference(int state) const override;
  // The term in `state` of objective k (a scenario's reference change names its objective).
  void set_reference(int objective, int state, double value);

  // Changes the allocation (e.g. an actuator failed); takes effect at the next calculation.
  void set_actuator_sets(std::vector<std::vector<int>> sets);
  // An input that failed: held at `value` with zero slope (by the actuators), in no actuator set.
  void fail_input(double time, int input, double value);
  void input_failed(int input) override;

  // The preset level u_f of one input (e.g. the trim rpm for a new speed reference).
  void set_preset(int input, double value) override;
  std::int64_t calculations() const override { return calculations_; }
  Actuators& actuators() { return actuators_; }

  double horizon(double time) const;
  // c_k for objective k at the current operating point, over its actuator set (in order).
  const std::vector<Vector>& last_c() const { return last_c_; }
  const ControllerConfig& config() const { return config_; }
  std::int64_t control_calculations() const { return calculations_; }
  double last_horizon() const { return last_horizon_; }
  // Gamma(tau) = sum_{k<N} A^k tau^(k+1)/(k+1)! B, formed explicitly (for tests and plots).
  static Matrix gamma(const Matrix& A, const Matrix& B, double tau, int terms);
  // Gamma(tau) = int_0^tau e^{A s} ds B by the controller's own ladder (E = I), or E Gamma.
  static Matrix gamma_exact(const Matrix& A, const Matrix& B, double tau, const Matrix* E = nullptr);
  // The adaptive policy's tau per objective for the linear model (A, B), objectives given by
  // their term states and actuator sets (the controller's rule, for tests and plots).
  static std::vector<double> adaptive_horizons(const Matrix& A, const Matrix& B,
                                               const std::vector<std::vector<int>>& term_states,
                                               const std::vector<std::vector<int>>& actuator_sets,
                                               const Horizon& horizon);
  // The ladder of the last calculation (and how often a calculation reused it).
  const GammaLadder& ladder() const { return ladder_; }
  // tau of each objective at the last calculation.
  const std::vector<double>& last_horizons() const { return last_horizons_; }

 private:
  struct Owned;  // what the stand-alone form owns: actuators, true state, driver
  OdcController(Integrator& integrator, std::unique_ptr<Owned> owned, ControllerConfig config);
  // Everything the controller checks (objectives, allocation, u_f, P, horizon); actuators may
  // be null (before they exist: nothing has failed).
  static void validate(const Integrator& integrator, const ControllerConfig& config, const Actuators* actuators);
  static void check_sets(const Integrator& integrator, const ControllerConfig& config,
                         const std::vector<std::vector<int>>& sets, const Actuators* actuators);
  QuadraticObjective* term_objective(int state) const;

  std::unique_ptr<Owned> owned_;
  Integrator& qss_;
  Actuators& actuators_;
  const StateSource& source_;
  ControllerConfig config_;
  int n_ = 0, m_ = 0;
  std::int64_t calculations_ = 0;
  double last_horizon_ = 0.0;
  std::vector<double> last_horizons_;
  std::vector<Vector> last_c_;
  GammaLadder ladder_;
  // The ladder's rows: one unit row per state that is a term of some objective (every state if
  // an objective declares no terms), then the gradient of each objective that declares no
  // terms. term_rows_[k]: objective k's rows for the adaptive sign rule (its terms', or its
  // own); own_row_[k] >= 0 when it is its own gradient's row.
  std::vector<int> unit_states_;
  std::vector<std::vector<int>> term_rows_;
  std::vector<std::vector<int>> effect_rows_;  // objective k's unit rows: its terms', or every state's
  std::vector<int> own_row_;
  struct Guard {
    int row;  // the ladder's unit row of the state
    double lower, upper;
  };
  std::vector<Guard> guards_;
  std::vector<int> guard_direction_;  // per input: +1 / -1 the slope the envelope demands, 0 none
  std::vector<double> guard_effect_, guard_predicted_;  // per input, for one rule
  RowMajorMatrix ladder_rows_;
  std::vector<std::uint64_t> multiples_;  // adaptive: tau_i / step, per input
  std::vector<double> input_tau_, input_effect_;  // adaptive: tau_i and e_k W(tau_i) b_i, per input
  Vector row_scratch_;
  // Scratch, sized once. One row per objective, so that all objectives share each product
  // with A; row-major so that a row is the contiguous gradient an objective writes.
  RowMajorMatrix gradients_, sums_, a_rows_;
  Vector x_bar_, new_slope_, values_, term_, next_term_;
  Vector gradient_point_, state_rate_, x_now_;
  RowMajorMatrix rows_at_;  // e_t W(tau_i) of the ladder's rows at one input's horizon
  std::vector<int> changed_;
  std::vector<double> changed_values_, changed_slopes_;
};

// The name the code before the controller interface used.
using Controller = OdcController;

}  // namespace qsscontrol
