#include "qss/qss2.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace qsscontrol {

namespace {

double min_positive_root(double c, double b, double a);

// b^2 or 4ca overflowed (a state growing without bound): the roots do not change when all
// three coefficients are divided by the largest of them. Out of line, so that the common path
// below has no recursion and inlines into its caller.
__attribute__((noinline)) double min_positive_root_scaled(double c, double b, double a) {
  const double scale = std::max({std::abs(a), std::abs(b), std::abs(c)});
  return min_positive_root(c / scale, b / scale, a / scale);
}

// Smallest positive root of c tau^2 + b tau + a = 0, or kNever.
inline double min_positive_root(double c, double b, double a) {
  if (c == 0.0) {
    if (b == 0.0) return kNever;
    const double tau = -a / b;
    return tau > 0.0 ? tau : kNever;
  }
  const double discriminant = b * b - 4.0 * c * a;
  if (!std::isfinite(discriminant)) return min_positive_root_scaled(c, b, a);
  if (discriminant < 0.0) return kNever;
  // The roots' product is a / c and their sum -b / c: with a and c of one sign and b not of
  // the other, no root is positive (real or not), and the lines below would find none either
  // (q then has the sign opposite to c and a). One of a state's two bands often ends here,
  // without the square root.
  const bool c_positive = c > 0.0;
  if (a != 0.0 && (a > 0.0) == c_positive && (b == 0.0 || (b > 0.0) == c_positive)) return kNever;
  // q has the sign of b, so b + sign(b) sqrt(...) never cancels.
  const double q = -0.5 * (b + std::copysign(std::sqrt(discriminant), b));
  // The roots are q / c and a / q; only one of the signs of q and a allows a positive one, so
  // the other division is skipped (it could only give a value <= 0).
  double best = kNever;
  if ((q > 0.0) == c_positive) {
    const double r1 = q / c;
    if (r1 > 0.0) best = r1;
  }
  if (q != 0.0 && (a > 0.0) == (q > 0.0)) {
    const double r2 = a / q;
    if (r2 > 0.0 && r2 < best) best = r2;
  }
  return best;
}

// z_i = the quantised trajectory i at t (Qss2::quantised), zdot_i its slope. The arrays are
// distinct: restrict (on parameters, where GCC honours it) spares the loop its run-time overlap
// checks, which cost more than the loop itself at a few states. Scalar, not vectorised: the
// event has just stored q0, q1 and tq of one state, and a 16-byte load over an 8-byte store
// still in flight cannot be forwarded from it; it waits until the store has retired.
__attribute__((optimize("no-tree-vectorize"))) inline void quantised_point(int n, double t, const double* __restrict q0, const double* __restrict q1,
                            const double* __restrict tq, double* __restrict z, double* __restrict zdot) {
  for (int i = 0; i < n; ++i) {
    z[i] = q0[i] + q1[i] * (t - tq[i]);
    zdot[i] = q1[i];
  }
}

// Requantise when the band is reached up to rounding in the band test itself.
constexpr double kBandTolerance = 1.0 - 1e-9;

}  // namespace

double time_to_band(double a, double b, double c, double dq) {
  if (std::abs(a) >= dq * kBandTolerance) return 0.0;
  return std::min(min_positive_root(c, b, a - dq), min_positive_root(c, b, a + dq));
}

Qss2::Qss2(std::shared_ptr<const Plant> plant, Executor& executor, const Vector& x0,
           const Vector& u0, const QssOptions& options)
    : QssStateLoops("qss2", "Qss2", std::move(plant), executor, x0, u0, options) {
  second_derivative_ = options.second_derivative;
  const double t0 = executor_.now();
  tx_.assign(n_, t0);
  tq_.assign(n_, t0);
  x0_.assign(x0.data(), x0.data() + n_);
  x1_.assign(n_, 0.0);
  x2_.assign(n_, 0.0);
  q0_ = x0_;
  q1_.assign(n_, 0.0);  // the quantised trajectories start flat, as in qss-solver
  z_shifted_.resize(n_ + m_);
  zdot_.resize(n_ + m_);
  second_.resize(n_);
  seeds_.resize(n_ + m_, n_ + m_ + 1);
  pair_seeds_ = Matrix::Zero(n_ + m_, 2 * (n_ + m_));
  for (int k = 0; k < n_ + m_; ++k) pair_seeds_(k, 2 * k) = 1.0;
  slope_change_ = Vector::Zero(m_);
  prefetched_ = Matrix::Zero(n_, m_);
  input_columns_pass_ = exact_jacobian_ && plant_->input_columns_pass_seeds() >= 2;
  tangents_.resize(n_, n_ + m_ + 1);
  columns_.reserve(n_ + m_);

  // The first evaluation fills every column and sets the slope of, and schedules, every
  // integrator.
  mark_everything();
  refresh(t0);
}

void Qss2::reset_states(double time, const double* x) {
  check_finite_states("reset_states", x);
  // As the constructor: flat trajectories at x, quanta from x, every column and every
  // integrator refreshed.
  for (int i = 0; i < n_; ++i) {
    tx_[i] = tq_[i] = time;
    x0_[i] = q0_[i] = x[i];
    x1_[i] = x2_[i] = q1_[i] = 0.0;
    dq_[i] = quantum_at(i, x0_[i]);
  }
  mark_everything();
  refresh(time);
}

int Qss2::correct_states(double time, const double* x) {
  check_finite_states("correct_states", x);
  int requantised = 0;
  for (int i = 0; i < n_; ++i) {
    advance_state(i, time);
    x0_[i] = x[i];
    const double q = quantised(i, time);
    if (std::abs(x[i] - q) >= dq_[i] * kBandTolerance) {
      // Out of its band: what an integrator event at this value would do.
      dq_[i] = quantum_at(i, x[i]);
      q0_[i] = x[i];
      q1_[i] = x1_[i];
      changed_.push_back(i);
      ++requantised;
    } else {
      q0_[i] = q;  // the same quantised trajectory, anchored at `time` as reschedule expects
    }
    tq_[i] = time;
  }
  if (requantised > 0) refresh(time);
  // Every state's distance to its band moved with its correction.
  for (int i = 0; i < n_; ++i) reschedule(i, time);
  return requantised;
}

void Qss2::advance_state(int i, double time) {
  const double tau = time - tx_[i];
  if (tau != 0.0) {
    x0_[i] += (x1_[i] + x2_[i] * tau) * tau;
    x1_[i] += 2.0 * x2_[i] * tau;
    tx_[i] = time;
  }
}

void Qss2::on_event(int i, double time) {
  const double started = profile_ ? Profile::now() : 0.0;
  advance_state(i, time);
  dq_[i] = quantum_at(i, x0_[i]);
  q0_[i] = x0_[i];
  q1_[i] = x1_[i];
  tq_[i] = time;
  ++events_per_state_[i];
  if (log_events_) log_event(time, EventKind::Integrator, i);
  changed_.push_back(i);
  refresh(time);
  if (profile_) profile_->qss2 += Profile::now() - started;
  for (auto* observer : observers_) observer->after_event(*this, EventKind::Integrator, i, time);
}

void Qss2::set_inputs(double time, const std::vector<int>& inputs, const double* values,
                      const double* slopes) {
  const double started = profile_ ? Profile::now() : 0.0;
  for (std::size_t r = 0; r < inputs.size(); ++r) {
    const int k = inputs[r];
    accept_input(time, k, values[r], slopes[r]);
    if (values[r] != input(k, time)) input_value_jumped_ = true;
    slope_change_[k] += slopes[r] - u1_[k];
    u0_[k] = values[r];
    u1_[k] = slopes[r];
    tu_[k] = time;
  }
  if (changed_.empty()) return;
  ++input_events_;
  refresh(time);
  if (profile_) profile_->qss2 += Profile::now() - started;
  for (auto* observer : observers_)
    observer->after_event(*this, EventKind::Input, inputs.empty() ? -1 : inputs.front(), time);
}

void Qss2::set_input_slope(double time, int input, double slope) {
  const double value = this->input(input, time);
  set_inputs(time, {input}, &value, &slope);
}

bool Qss2::can_reuse_pass(double time) const {
  if (!inputs_fresh_ || time != fresh_time_ || input_value_jumped_) return false;
  for (int k : changed_)
    if (k < n_) return false;
  return true;
}

void Qss2::evaluate_exact() {
  // One plant call gives f, the columns of the variables that changed and, for the
  // directional second derivative, (df/dz) zdot: dual numbers share the value part.
  const bool directional = second_derivative_ == SecondDerivative::Directional;
  // The seeds: the changed variables' unit vectors, then (prefetching) the other inputs', then
  // zdot. Without prefetching the list is changed_ itself, not a copy of it.
  const bool prefetch = prefetch_inputs_ && directional;
  if (!prefetch && directional && changed_.size() == 1) {
    // The same seeds and the same plant call as below, without building them: plain loops
    // over a few elements, where Eigen's dynamic-size assignments spend more on alignment
    // peeling than on the copy.
    const int k = changed_.front();
    const int rows = n_ + m_;
    double* pair = pair_seeds_.data() + static_cast<Eigen::Index>(2 * k) * rows;
    const double* zdot = zdot_.data();
    for (int i = 0; i < rows; ++i) pair[rows + i] = zdot[i];
    ++f_evaluations_;
    call_plant(z_.data(), [&] {
      plant_->derivatives_and_tangents(z_.data(), z_.data() + n_, 2, pair, f_.data(), tangents_.data());
    });
    const double* z = z_.data();
    double* point = jacobian_points_.data() + static_cast<Eigen::Index>(k) * rows;
    for (int i = 0; i < rows; ++i) point[i] = z[i];
    const double* column = tangents_.data();
    double* jacobian_column = jacobian_.data() + static_cast<Eigen::Index>(k) * n_;
    for_each_dependent(k, [&](int j) { jacobian_column[j] = column[j]; });
    if (k >= n_) {
      double* held = prefetched_.data() + static_cast<Eigen::Index>(k - n_) * n_;
      for (int j = 0; j < n_; ++j) held[j] = column[j];
    }
    const double* directional_column = tangents_.data() + n_;
    double* second = second_.data();
    for (int j = 0; j < n_; ++j) second[j] = directional_column[j];
    inputs_fresh_ = (k >= n_ ? 1 : 0) == m_;
    return;
  }
  if (prefetch && input_columns_pass_) {
    // The plant's own pass for the prefetching event: the columns of at most one changed state
    // and zdot as tangents, every input column written straight into prefetched_ (one plant
    // pass, counted as one evaluation like the general call below).
    int state = -1, states = 0;
    for (int k : changed_)
      if (k < n_) {
        state = k;
        ++states;
      }
    if (states <= 1) {
      const int rows = n_ + m_;
      const double* seeds = zdot_.data();
      int count = 1;
      if (state >= 0) {
        double* pair = pair_seeds_.data() + static_cast<Eigen::Index>(2 * state) * rows;
        const double* zdot = zdot_.data();
        for (int i = 0; i < rows; ++i) pair[rows + i] = zdot[i];
        seeds = pair;
        count = 2;
      }
      ++f_evaluations_;
      call_plant(z_.data(), [&] {
        plant_->derivatives_tangents_and_input_columns(z_.data(), z_.data() + n_, count, seeds, f_.data(),
                                                       tangents_.data(), prefetched_.data());
      });
      for (int k : changed_) {
        jacobian_points_.col(k) = z_;
        const double* column =
            k < n_ ? tangents_.data() : prefetched_.data() + static_cast<Eigen::Index>(k - n_) * n_;
        double* jacobian_column = jacobian_.data() + static_cast<Eigen::Index>(k) * n_;
        for_each_dependent(k, [&](int j) { jacobian_column[j] = column[j]; });
      }
      const double* directional_column = tangents_.data() + static_cast<Eigen::Index>(count - 1) * n_;
      double* second = second_.data();
      for (int j = 0; j < n_; ++j) second[j] = directional_column[j];
      inputs_fresh_ = true;
      return;
    }
  }
  if (prefetch) {
    columns_.assign(changed_.begin(), changed_.end());
    for (int k = n_; k < n_ + m_; ++k)
      if (std::find(columns_.begin(), columns_.end(), k) == columns_.end()) columns_.push_back(k);
  }
  const std::vector<int>& columns = prefetch ? columns_ : changed_;
  // Eigen's column assignments rather than std::copy/std::fill: for a few elements its inline
  // loops cost less than the memmove/memset calls those become.
  int count = 0;
  for (int k : columns) {
    seeds_.col(count).setZero();
    seeds_(k, count) = 1.0;
    ++count;
  }
  if (directional) seeds_.col(count++) = zdot_;
  ++f_evaluations_;
  call_plant(z_.data(), [&] {
    plant_->derivatives_and_tangents(z_.data(), z_.data() + n_, count, seeds_.data(), f_.data(), tangents_.data());
  });
  const std::size_t n_changed = changed_.size();
  int inputs_updated = 0;
  for (std::size_t r = 0; r < columns.size(); ++r) {
    const int k = columns[r];
    const double* column = tangents_.data() + static_cast<Eigen::Index>(r) * n_;
    if (r < n_changed) {
      jacobian_points_.col(k) = z_;
      double* jacobian_column = jacobian_.data() + static_cast<Eigen::Index>(k) * n_;
      for_each_dependent(k, [&](int j) { jacobian_column[j] = column[j]; });
    }
    // Held aside: an input's column enters the Jacobian only at that input's own event, as
    // eq. (6) has it, so prefetching changes the work, not what the controller sees.
    if (k >= n_) {
      prefetched_.col(k - n_) = tangents_.col(static_cast<Eigen::Index>(r));
      ++inputs_updated;
    }
  }
  if (directional) second_ = tangents_.col(count - 1);
  inputs_fresh_ = directional && inputs_updated == m_;
}

void Qss2::evaluate_numerical() {
  evaluate_f(z_.data(), f_.data());
  for (int k : changed_) update_numerical_column(k);
  if (second_derivative_ == SecondDerivative::Directional) evaluate_numerical_second_derivative();
}

void Qss2::evaluate_numerical_second_derivative() {
  // A forward difference along the slopes, in time units: z(t + delta) = z + zdot delta, with
  // delta sized so that the largest component moves by a square-root-epsilon step.
  const double speed = zdot_.lpNorm<Eigen::Infinity>();
  if (speed == 0.0) {
    second_.setZero();
    return;
  }
  const double delta = difference_step(z_.lpNorm<Eigen::Infinity>()) / speed;
  z_shifted_ = z_ + delta * zdot_;
  evaluate_f(z_shifted_.data(), second_.data());
  second_ = (second_ - f_) / delta;
}

void Qss2::refresh(double time) {
  quantised_point(n_, time, q0_.data(), q1_.data(), tq_.data(), z_.data(), zdot_.data());
  for (int k = 0; k < m_; ++k) {
    z_[n_ + k] = input(k, time);
    zdot_[n_ + k] = u1_[k];
  }
  if (exact_jacobian_ && second_derivative_ == SecondDerivative::Directional && can_reuse_pass(time)) {
    // Same operating point as the pass that just refreshed every input column: only the
    // slopes moved, and (df/dz) zdot is linear in them.
    for (int k : changed_) {
      jacobian_points_.col(k) = z_;
      for_each_dependent(k, [&](int j) { jacobian_(j, k) = prefetched_(j, k - n_); });
      second_ += prefetched_.col(k - n_) * slope_change_[k - n_];
    }
  } else if (exact_jacobian_) {
    evaluate_exact();
  } else {
    inputs_fresh_ = false;
    evaluate_numerical();
  }
  fresh_time_ = time;
  input_value_jumped_ = false;
  if (m_ > 0) slope_change_.setZero();
  check_f_finite(time);

  const int* affected_begin;
  const int* affected_end;
  affected_states(affected_begin, affected_end);
  for (const int* next_affected = affected_begin; next_affected != affected_end; ++next_affected) {
    const int j = *next_affected;
    advance_state(j, time);
    x1_[j] = f_[j];
    double second = 0.0;
    if (second_derivative_ == SecondDerivative::Directional) {
      second = second_[j];
    } else {
      for (int r = dependency_start_[j]; r < dependency_start_[j + 1]; ++r) {
        const int k = dependency_index_[r];
        second += jacobian_(j, k) * zdot_[k];
      }
    }
    if (!std::isfinite(second)) fail("the second derivative of " + plant_->state_names()[j] + " is not finite", time);
    x2_[j] = 0.5 * second;
    q0_[j] = z_[j];
    tq_[j] = time;
    reschedule(j, time);
    is_affected_[j] = 0;
  }
  // A requantised state that f does not feed back to still needs its own next event.
  for (int k : changed_)
    if (k < n_ && !self_dependent_[k]) reschedule(k, time);
  end_refresh();
}

void Qss2::reschedule(int i, double time) {
  if (!std::isfinite(x0_[i]) || !std::isfinite(dq_[i]))
    fail("the state " + plant_->state_names()[i] + " is no longer finite (the solution diverges)", time);
  const double tau = time_to_band(x0_[i] - q0_[i], x1_[i] - q1_[i], x2_[i], dq_[i]);
  double next = time + tau;
  if (tau > 0.0 && !(next > time)) next = std::nextafter(time, kNever);
  executor_.schedule(id_, i, next);
}

}  // namespace qsscontrol
