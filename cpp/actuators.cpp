#include "actuators.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace qsscontrol {

Actuators::Actuators(Integrator& integrator, ActuatorLimits limits)
    : integrator_(integrator), limits_(std::move(limits)), m_(integrator.n_inputs()) {
  const auto input_names = integrator.plant().input_names();
  auto fail = [](const std::string& what) { throw std::invalid_argument("controller: " + what); };
  auto check_vector = [&](const Vector& v, const char* what) {
    if (v.size() != m_) fail(std::string(what) + " needs " + std::to_string(m_) + " values, got " + std::to_string(v.size()));
    if (!v.allFinite()) fail(std::string(what) + " has non-finite values");
  };
  check_vector(limits_.rate_limit, "rate_limit");
  check_vector(limits_.lower, "lower");
  check_vector(limits_.upper, "upper");
  const double now = integrator.executor().now();
  for (int i = 0; i < m_; ++i) {
    if (!(limits_.rate_limit[i] > 0.0)) fail("rate limit of " + input_names[i] + " must be > 0");
    if (!(limits_.lower[i] < limits_.upper[i])) fail("lower limit of " + input_names[i] + " must lie below its upper limit");
    const double u = integrator.input(i, now);
    if (u < limits_.lower[i] || u > limits_.upper[i]) {
      std::ostringstream msg;
      msg << "initial " << input_names[i] << " = " << u << " lies outside its limits [" << limits_.lower[i] << ", "
          << limits_.upper[i] << "]";
      fail(msg.str());
    }
  }
  failed_.assign(m_, 0);
  one_.assign(1, 0);
  // Stops are controller events: an input that reaches its limit is the controller's doing, and
  // counts with the controller's events by kind.
  id_ = integrator.executor().attach(*this, EventKind::Controller, m_);
}

void Actuators::check_input(int input, const char* who) const {
  if (input < 0 || input >= m_) throw std::invalid_argument(std::string(who) + ": no input " + std::to_string(input));
}

void Actuators::apply_slopes(double time, const std::vector<int>& inputs, const double* values, const double* slopes) {
  if (inputs.empty()) return;
  for (int i : inputs)
    if (failed_[i])
      throw std::logic_error("actuators: " + integrator_.plant().input_names()[i] + " has failed; its slope is fixed");
  integrator_.set_inputs(time, inputs, values, slopes);
  for (int i : inputs) schedule_stop(i, time);
}

void Actuators::hold(double time, int input, double value) {
  check_input(input, "actuators");
  if (failed_[input]) return;  // a failed input keeps its value: the hold has no effect on it
  if (!std::isfinite(value)) throw std::invalid_argument("actuators: held value is not finite");
  const double held = std::min(limits_.upper[input], std::max(limits_.lower[input], value));
  const double slope = 0.0;
  one_[0] = input;
  integrator_.executor().cancel(id_, input);
  integrator_.set_inputs(time, one_, &held, &slope);
}

void Actuators::fail(double time, int input, double value) {
  check_input(input, "controller");
  failed_[input] = 1;
  integrator_.executor().cancel(id_, input);
  const double slope = 0.0;
  one_[0] = input;
  integrator_.set_inputs(time, one_, &value, &slope);
}

void Actuators::on_event(int slot, double time) {
  // The ramp reached its limit: stop exactly there.
  const int input = slot;
  const double limit = integrator_.input_slope(input) > 0.0 ? limits_.upper[input] : limits_.lower[input];
  const double slope = 0.0;
  integrator_.executor().cancel(id_, input);
  one_[0] = input;
  integrator_.set_inputs(time, one_, &limit, &slope);
}

void Actuators::schedule_stop(int input, double time) {
  const double slope = integrator_.input_slope(input);
  double when = kNever;
  if (slope > 0.0) when = time + (limits_.upper[input] - integrator_.input(input, time)) / slope;
  if (slope < 0.0) when = time + (limits_.lower[input] - integrator_.input(input, time)) / slope;
  integrator_.executor().schedule(id_, input, std::max(when, time));
}

}  // namespace qsscontrol
