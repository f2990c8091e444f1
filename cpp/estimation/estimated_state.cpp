#include "estimation/estimated_state.hpp"

#include <stdexcept>

namespace qsscontrol::estimation {

EstimatedState::EstimatedState(const Ekf& ekf, InputSource inputs)
    : ekf_(ekf), inputs_(std::move(inputs)) {
  if (!inputs_) throw std::invalid_argument("EstimatedState: no input source");
  x_.resize(ekf_.plant().n_states());
  xdot_.resize(ekf_.plant().n_states());
  u_.resize(ekf_.plant().n_inputs());
  refresh();
}

void EstimatedState::refresh() {
  time_ = ekf_.time();
  x_ = ekf_.state();
  inputs_(time_, u_.data());
  ekf_.plant().derivatives(x_.data(), u_.data(), xdot_.data());
}

void EstimatedState::state(double time, double* x) const {
  const double dt = time - time_;
  for (int i = 0; i < x_.size(); ++i) x[i] = x_[i] + xdot_[i] * dt;
}

void EstimatedState::rate(double, double* xdot) const {
  for (int i = 0; i < xdot_.size(); ++i) xdot[i] = xdot_[i];
}

void EstimatedState::quantised(double, double* x) const {
  for (int i = 0; i < x_.size(); ++i) x[i] = x_[i];
}

}  // namespace qsscontrol::estimation
