// The EKF's estimate as the state a controller reads (state_source.hpp): between two refreshes
// the state is the estimate extrapolated along its rate, x_hat_k + f(x_hat_k, u_k) (t - t_k),
// the rate is f(x_hat_k, u_k) and the quantised state is the estimate itself. refresh() is
// called by whoever owns the filter after each update (or predict) it wants the controller to
// see; the controller then recomputes from the new estimate.
#pragma once

#include <Eigen/Core>
#include <functional>

#include "estimation/ekf.hpp"
#include "state_source.hpp"

namespace qsscontrol::estimation {

class EstimatedState final : public StateSource {
 public:
  // inputs(t, u) fills the plant's inputs at t (the actuators' or the integrator's).
  using InputSource = std::function<void(double time, double* u)>;
  EstimatedState(const Ekf& ekf, InputSource inputs);

  int n_states() const override { return static_cast<int>(x_.size()); }
  void state(double time, double* x) const override;
  void rate(double time, double* xdot) const override;
  void quantised(double time, double* x) const override;

  // Takes the filter's current estimate and time and evaluates f there once.
  void refresh();
  double time() const { return time_; }

 private:
  const Ekf& ekf_;
  InputSource inputs_;
  Eigen::VectorXd x_, xdot_, u_;
  double time_ = 0.0;
};

}  // namespace qsscontrol::estimation
