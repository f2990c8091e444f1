// QSS1 (Kofman and Junco 2001): per state a piecewise-constant quantised value q and a linear
// state trajectory x; q jumps to x whenever |x - q| reaches the quantum (hysteresis: the new q
// is x itself), which happens dQ / |x'| after the last requantisation or change of x'. The
// function block evaluates f at the quantised states and holds the inputs piecewise constant,
// so each x' is constant between the events that reach it.
#pragma once

#include <memory>
#include <vector>

#include "qss/core.hpp"

namespace qsscontrol {

class Qss1 final : public QssStateLoops<Qss1> {
 public:
  Qss1(std::shared_ptr<const Plant> plant, Executor& executor, const Vector& x0, const Vector& u0,
       const QssOptions& options);

  void on_event(int state, double time) override;
  // Input event: inputs[i] takes values[i]. A ramp (a slope other than 0) would make x' vary
  // between events, which a first-order method cannot follow: refused (std::invalid_argument).
  void set_inputs(double time, const std::vector<int>& inputs, const double* values,
                  const double* slopes) override;
  void reset_states(double time, const double* x) override;
  int correct_states(double time, const double* x) override;

  double state(int i, double t) const override { return x0_[i] + x1_[i] * (t - tx_[i]); }
  double state_derivative(int i, double) const override { return x1_[i]; }
  double quantised(int i, double) const override { return q_[i]; }

 private:
  void refresh(double time);
  void reschedule(int i, double time);
  void advance_state(int i, double time);

  // x(t) = x0 + x1 (t - tx); q constant between requantisations.
  std::vector<double> tx_, x0_, x1_, q_;
  Matrix seeds_, tangents_;  // unit seeds of the changed variables and f's tangents along them
};

// The time after which |a + b tau| reaches dq, given |a| < dq: (sign(b) dq - a) / b, or kNever
// when b is 0.
double time_to_quantum(double a, double b, double dq);

}  // namespace qsscontrol
