// QSS2 (Kofman 2002) as section 2 of the paper describes it: per state a second-order state
// trajectory and a first-order quantised trajectory; a function block that evaluates f at the
// quantised trajectories and keeps df/dz up to date one column per event.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "qss/core.hpp"

namespace qsscontrol {

// The options of the first method keep their name.
using Qss2Options = QssOptions;
// The observer of the first integrator keeps its name.
using Qss2Observer = IntegratorObserver;

// Final, so that calls through a Qss2& (the engine's own tests) bind statically; the
// simulation and the closed loop hold it as an Integrator (methods.hpp).
class Qss2 final : public QssStateLoops<Qss2> {
 public:
  Qss2(std::shared_ptr<const Plant> plant, Executor& executor, const Vector& x0,
       const Vector& u0, const QssOptions& options);

  // Integrator i is due: requantise it and update everything that depends on it.
  void on_event(int state, double time) override;

  // Input event at `time` (the executor's now): inputs[i] takes `values[i]` and ramps with
  // `slopes[i]` from there. Re-evaluates the function block once for all of them.
  void set_inputs(double time, const std::vector<int>& inputs, const double* values,
                  const double* slopes) override;
  void set_input_slope(double time, int input, double slope);
  // Every state to x at `time` (the executor's now), requantised there: from then on the same
  // trajectories, bit for bit, as a Qss2 constructed at that time with x and the inputs'
  // values (when the input slopes are zero; otherwise the ramps continue).
  void reset_states(double time, const double* x) override;
  // Every state to x at `time`, requantising only the states it takes out of their band
  // (Integrator::correct_states). A state keeps its slope unless it depends on a requantised
  // one: f_j moves only with the quantised values it reads.
  int correct_states(double time, const double* x) override;

  // For a controller that changes input slopes right after every integrator event: the
  // integrator event's plant pass then also evaluates every input column at that operating
  // point, held aside, and a slope change at the same instant needs no plant pass of its own:
  // f is unchanged, the changed inputs' columns are the ones held aside, and (df/dz) zdot
  // follows by linearity.
  void prefetch_input_columns(bool on) override { prefetch_inputs_ = on; }

  // The second-order state trajectory at time t >= the state's last update (exact).
  double state(int i, double t) const override {
    const double tau = t - tx_[i];
    return x0_[i] + (x1_[i] + x2_[i] * tau) * tau;
  }
  // Its time derivative at t.
  double state_derivative(int i, double t) const override { return x1_[i] + 2.0 * x2_[i] * (t - tx_[i]); }
  double quantised(int i, double t) const override { return q0_[i] + q1_[i] * (t - tq_[i]); }
  double quantised_slope(int i) const { return q1_[i]; }

 private:
  // Re-evaluates the function block at `time` after the variables in changed_ (indices into
  // z) moved, updates their Jacobian columns and reschedules every affected integrator.
  void refresh(double time);
  // Fill f_, the Jacobian columns of changed_ and (if directional) second_.
  void evaluate_exact();
  bool can_reuse_pass(double time) const;
  void evaluate_numerical();
  void evaluate_numerical_second_derivative();
  void reschedule(int i, double time);
  void advance_state(int i, double time);

  bool prefetch_inputs_ = false;
  // The plant offers derivatives_tangents_and_input_columns for the integrator event's seeds.
  bool input_columns_pass_ = false;
  // The input columns were all evaluated at the current operating point (time fresh_time_).
  bool inputs_fresh_ = false;
  double fresh_time_ = 0.0;
  bool input_value_jumped_ = false;
  SecondDerivative second_derivative_ = SecondDerivative::Directional;

  // x(t) = x0 + x1 (t - tx) + x2 (t - tx)^2, so x2 holds half the second derivative;
  // q(t) = q0 + q1 (t - tq).
  std::vector<double> tx_, x0_, x1_, x2_;
  std::vector<double> tq_, q0_, q1_;

  // Scratch space, sized once: the hot loop never allocates.
  Vector z_shifted_, zdot_, second_;
  Vector slope_change_;  // per input, since the last refresh
  Matrix prefetched_;    // input columns at the operating point of time fresh_time_
  Matrix seeds_, tangents_;  // unit seeds for the changed columns, then zdot
  // For the common event that changes one variable k (no prefetching): columns 2k and 2k + 1
  // are e_k, written once, and zdot, written per event, side by side as the plant wants them;
  // the unit columns never need zeroing again.
  Matrix pair_seeds_;
  std::vector<int> columns_;
};

// The smallest tau > 0 at which |a + b tau + c tau^2| reaches dq, given |a| < dq; kNever if
// the band is never reached. Uses the cancellation-free form of the quadratic roots.
double time_to_band(double a, double b, double c, double dq);

}  // namespace qsscontrol
