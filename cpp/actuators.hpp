// The actuators between a controller and the integrator's input trajectories: rate and
// saturation limits, the events that stop a ramp exactly at its limit, faults, and a
// zero-order hold for sampled-data controllers. A controller decides slopes or held values;
// this component applies them, so every controller gets the same limits and faults.
#pragma once

#include <vector>

#include "executor.hpp"
#include "integrator.hpp"

namespace qsscontrol {

struct ActuatorLimits {
  Vector rate_limit;    // |u_dot_i| <= rate_limit_i, > 0
  Vector lower, upper;  // saturation limits the inputs are kept within
};

class Actuators : public Component {
 public:
  // Checks the limits against the plant's inputs and the integrator's initial inputs
  // (std::invalid_argument naming the input). Registers m event slots: slot i stops input i
  // at its limit.
  Actuators(Integrator& integrator, ActuatorLimits limits);

  int n_inputs() const { return m_; }
  const Vector& rate_limit() const { return limits_.rate_limit; }
  const Vector& lower() const { return limits_.lower; }
  const Vector& upper() const { return limits_.upper; }
  bool failed(int input) const { return failed_[input] != 0; }
  double value(int input, double time) const { return integrator_.input(input, time); }
  double slope(int input) const { return integrator_.input_slope(input); }

  // Ramps: inputs[i] continues from values[i] with slopes[i] (the caller keeps them within the
  // rate limit) in one input event; each stops exactly where it reaches its limit. A failed
  // input in the list is an error.
  void apply_slopes(double time, const std::vector<int>& inputs, const double* values, const double* slopes);
  // Zero-order hold: the input steps to `value` clipped to its limits and stays there.
  void hold(double time, int input, double value);
  // The input sticks at `value` with zero slope from `time` on; later slopes and holds of it
  // are refused.
  void fail(double time, int input, double value);

  // Slot i: input i reached its limit.
  void on_event(int slot, double time) override;

 private:
  void check_input(int input, const char* who) const;
  void schedule_stop(int input, double time);

  Integrator& integrator_;
  ActuatorLimits limits_;
  int m_ = 0;
  int id_ = -1;
  std::vector<char> failed_;
  std::vector<int> one_;  // a one-element input list, so that a stop allocates nothing
};

}  // namespace qsscontrol
