// What a controller reads as the state. The default is the true state of the integrator; a
// sensor model or an estimator is another source with the same three views, and the controller
// does not change.
#pragma once

#include "integrator.hpp"

namespace qsscontrol {

class StateSource {
 public:
  virtual ~StateSource() = default;
  virtual int n_states() const = 0;
  // n_states values each, at `time` (the executor's now or later).
  virtual void state(double time, double* x) const = 0;      // the state trajectory x(t)
  virtual void rate(double time, double* xdot) const = 0;    // its time derivative
  virtual void quantised(double time, double* x) const = 0;  // the held (quantised) state x_bar
};

// The integrator's own trajectories: the controller of the paper.
class TrueState final : public StateSource {
 public:
  explicit TrueState(const Integrator& integrator) : integrator_(integrator) {}
  int n_states() const override { return integrator_.n_states(); }
  void state(double time, double* x) const override { integrator_.states(time, x); }
  void rate(double time, double* xdot) const override { integrator_.state_derivatives(time, xdot); }
  void quantised(double time, double* x) const override { integrator_.quantised_states(time, x); }

 private:
  const Integrator& integrator_;
};

}  // namespace qsscontrol
