#include "qss/qss1.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace qsscontrol {

namespace {
// Requantise when the band is reached up to rounding in the band test itself (as QSS2).
constexpr double kBandTolerance = 1.0 - 1e-9;
}  // namespace

double time_to_quantum(double a, double b, double dq) {
  if (std::abs(a) >= dq * kBandTolerance) return 0.0;
  if (b == 0.0) return kNever;
  return (std::copysign(dq, b) - a) / b;
}

Qss1::Qss1(std::shared_ptr<const Plant> plant, Executor& executor, const Vector& x0, const Vector& u0,
           const QssOptions& options)
    : QssStateLoops("qss1", "Qss1", std::move(plant), executor, x0, u0, options) {
  const double t0 = executor_.now();
  tx_.assign(n_, t0);
  x0_.assign(x0.data(), x0.data() + n_);
  x1_.assign(n_, 0.0);
  q_ = x0_;
  seeds_ = Matrix::Zero(n_ + m_, n_ + m_);
  tangents_.resize(n_, n_ + m_);
  mark_everything();
  refresh(t0);
}

int Qss1::correct_states(double time, const double* x) {
  check_finite_states("correct_states", x);
  int requantised = 0;
  for (int i = 0; i < n_; ++i) {
    advance_state(i, time);
    x0_[i] = x[i];
    if (std::abs(x[i] - q_[i]) >= dq_[i] * kBandTolerance) {
      dq_[i] = quantum_at(i, x[i]);
      q_[i] = x[i];
      changed_.push_back(i);
      ++requantised;
    }
  }
  if (requantised > 0) refresh(time);
  for (int i = 0; i < n_; ++i) reschedule(i, time);
  return requantised;
}

void Qss1::advance_state(int i, double time) {
  const double tau = time - tx_[i];
  if (tau != 0.0) {
    x0_[i] += x1_[i] * tau;
    tx_[i] = time;
  }
}

void Qss1::on_event(int i, double time) {
  const double started = profile_ ? Profile::now() : 0.0;
  advance_state(i, time);
  dq_[i] = quantum_at(i, x0_[i]);
  q_[i] = x0_[i];  // hysteresis: the new quantised value is the state itself
  ++events_per_state_[i];
  if (log_events_) log_event(time, EventKind::Integrator, i);
  changed_.push_back(i);
  refresh(time);
  if (profile_) profile_->qss2 += Profile::now() - started;
  for (auto* observer : observers_) observer->after_event(*this, EventKind::Integrator, i, time);
}

void Qss1::set_inputs(double time, const std::vector<int>& inputs, const double* values, const double* slopes) {
  const double started = profile_ ? Profile::now() : 0.0;
  for (std::size_t r = 0; r < inputs.size(); ++r) {
    const int k = inputs[r];
    if (k >= 0 && k < m_ && slopes[r] != 0.0 && std::isfinite(slopes[r]))
      throw std::invalid_argument("Qss1: input " + plant_->input_names()[k] + " given the slope " +
                                  std::to_string(slopes[r]) +
                                  ": QSS1 holds inputs piecewise constant; input ramps need the method qss2");
    accept_input(time, k, values[r], slopes[r]);
    u0_[k] = values[r];
    tu_[k] = time;
  }
  if (changed_.empty()) return;
  ++input_events_;
  refresh(time);
  if (profile_) profile_->qss2 += Profile::now() - started;
  for (auto* observer : observers_)
    observer->after_event(*this, EventKind::Input, inputs.empty() ? -1 : inputs.front(), time);
}

void Qss1::reset_states(double time, const double* x) {
  check_finite_states("reset_states", x);
  for (int i = 0; i < n_; ++i) {
    tx_[i] = time;
    x0_[i] = q_[i] = x[i];
    x1_[i] = 0.0;
    dq_[i] = quantum_at(i, x[i]);
  }
  mark_everything();
  refresh(time);
}

void Qss1::refresh(double time) {
  for (int i = 0; i < n_; ++i) z_[i] = q_[i];
  for (int k = 0; k < m_; ++k) z_[n_ + k] = u0_[k];
  if (exact_jacobian_) {
    // f and the changed variables' columns in one plant pass.
    const int count = static_cast<int>(changed_.size());
    for (int r = 0; r < count; ++r) {
      seeds_.col(r).setZero();
      seeds_(changed_[static_cast<std::size_t>(r)], r) = 1.0;
    }
    ++f_evaluations_;
    call_plant(z_.data(), [&] {
      plant_->derivatives_and_tangents(z_.data(), z_.data() + n_, count, seeds_.data(), f_.data(), tangents_.data());
    });
    for (int r = 0; r < count; ++r) {
      const int k = changed_[static_cast<std::size_t>(r)];
      jacobian_points_.col(k) = z_;
      for_each_dependent(k, [&](int j) { jacobian_(j, k) = tangents_(j, r); });
    }
  } else {
    evaluate_f(z_.data(), f_.data());
    for (int k : changed_) update_numerical_column(k);
  }
  check_f_finite(time);

  const int* begin;
  const int* end;
  affected_states(begin, end);
  for (const int* next = begin; next != end; ++next) {
    const int j = *next;
    advance_state(j, time);
    x1_[j] = f_[j];
    reschedule(j, time);
    is_affected_[j] = 0;
  }
  // A requantised state that f does not feed back to still needs its own next event.
  for (int k : changed_)
    if (k < n_ && !self_dependent_[k]) reschedule(k, time);
  end_refresh();
}

void Qss1::reschedule(int i, double time) {
  if (!std::isfinite(x0_[i]) || !std::isfinite(dq_[i]))
    fail("the state " + plant_->state_names()[i] + " is no longer finite (the solution diverges)", time);
  const double tau = time_to_quantum(x0_[i] - q_[i], x1_[i], dq_[i]);
  double next = time + tau;
  if (tau > 0.0 && !(next > time)) next = std::nextafter(time, kNever);
  executor_.schedule(id_, i, next);
}

}  // namespace qsscontrol
