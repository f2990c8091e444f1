// Objective directed control (section 3 of the paper): at every QSS2 event, for each
// objective k with actuator set a_k, c = E_k Gamma(tau)[:, a_k] + tau (u - u_f)[a_k]^T P[a_k, a_k],
// and each input slope minimises c u_dot within its bounds: bang-bang as in the paper (eq. 17),
// or, by default, in proportion to c inside a boundary layer (see objective_directed_slope),
// with E taken where the state is predicted to be after the horizon.
//
// Its parts live beside this file: the objectives (objective.hpp), the horizon and its
// policies (horizon.hpp), Gamma's ladder (gamma_ladder.hpp) and the paper's series
// (series.hpp). The controller itself: its life cycle and checks in odc_controller.cpp, its
// control calculation in odc_solve.cpp.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "actuators.hpp"
#include "control.hpp"
#include "controllers/odc/gamma_ladder.hpp"
#include "controllers/odc/horizon.hpp"
#include "controllers/odc/objective.hpp"
#include "executor.hpp"
#include "integrator.hpp"
#include "qss2.hpp"  // the integrator most users build the controller on
#include "state_source.hpp"

namespace qsscontrol {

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
  // How far ahead the guard predicts, in multiples of each input's horizon (>= 1; with the
  // adaptive horizon, up to the top of its grid, the longest doubling of length within
  // max_length; the other policies' ladders end at their common tau, which caps it there).
  double guard_lookahead = kDefaultGuardLookahead;
  // Chosen over climbs to 1 m below the surface from 6-40 m at 1.2-1.88 m/s (NPS AUV II) and
  // 1.0-2.0 m/s (REMUS 100): none breaks the surface from 6 on, with margin at 8
  // (docs/controllers.md, "The safe envelope").
  static constexpr double kDefaultGuardLookahead = 8.0;
  // The rule of guard_lookahead, for the controller's and the scenario's checks.
  static bool valid_guard_lookahead(double value) { return value >= 1.0 && value <= 1e6; }
};
ControllerConfig::Gradient gradient_point(const std::string& name);
const char* gradient_point_name(ControllerConfig::Gradient point);

// Objective directed control as a ClosedLoopController: event-driven (period 0), it computes
// after every integrator event. It reads the state through a StateSource and the linear model
// (the held Jacobian) from the integrator, and applies its slopes through the Actuators, whose
// limits it respects in its bounds.
class OdcController final : public ClosedLoopController {
 public:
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
  double last_horizon() const { return last_horizon_; }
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

  // The stages of solve() (odc_solve.cpp), in this order; each reads what the ones before wrote.
  // x_bar and the inputs' values at `time`.
  void read_operating_point(double time);
  // The ladder of rows e_t W(tau) for this calculation, on the adaptive grid (and each input's
  // multiple of its step from the adaptive rule) or ending at the common tau; returns the step.
  double build_ladder(double common_tau);
  // Per objective and input: tau_i, the gradient E (at x_bar, or at the free response after
  // tau_i) and the input's effect e_k Gamma(tau_i) b_i; the objectives' horizons.
  void compute_input_effects(double time, double common_tau, double step);
  // Per input, the slope the safe envelope demands (guard_direction_), from the free response
  // of each guarded state after the input's tau.
  void compute_envelope_directions();
  // c (eq. 15) and the slope (eq. 17, or inside the boundary layer) of every allocated input.
  void choose_slopes(double time);
  // Hands the slopes that changed to the actuators.
  void apply_changed_slopes(double time);

  std::unique_ptr<Owned> owned_;
  Integrator& qss_;
  Actuators& actuators_;
  const StateSource& source_;
  ControllerConfig config_;
  int n_ = 0, m_ = 0;
  // From the config, fixed for the controller's life: the adaptive horizon, the exact Gamma,
  // the predicted gradient.
  bool adaptive_ = false, exact_ = false, predicted_ = false;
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

}  // namespace qsscontrol
