#include "qss2.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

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

void RecordBudget::exceeded(double time) const {
  std::ostringstream msg;
  msg.precision(6);
  msg << "the run's record outgrew its memory budget of " << format_bytes(static_cast<double>(limit_))
      << " at t = " << time << " s (" << format_bytes(static_cast<double>(used_)) << " recorded)";
  if (!advice_.empty()) msg << ": " << advice_;
  throw MemoryBudgetError(msg.str());
}

std::string format_bytes(double bytes) {
  const char* units[] = {"bytes", "kB", "MB", "GB", "TB", "PB", "EB"};
  int unit = 0;
  while (std::abs(bytes) >= 1000.0 && unit < 6) {
    bytes /= 1000.0;
    ++unit;
  }
  std::ostringstream out;
  out.precision(unit == 0 ? 0 : 3);
  out << std::fixed << bytes;
  std::string text = out.str();
  if (unit > 0) {  // 5.930 -> 5.93, 12.000 -> 12
    while (text.back() == '0') text.pop_back();
    if (text.back() == '.') text.pop_back();
  }
  return text + " " + units[unit];
}

double Profile::now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

double time_to_band(double a, double b, double c, double dq) {
  if (std::abs(a) >= dq * kBandTolerance) return 0.0;
  return std::min(min_positive_root(c, b, a - dq), min_positive_root(c, b, a + dq));
}

Qss2::Qss2(std::shared_ptr<const Plant> plant, Executor& executor, const Vector& x0,
           const Vector& u0, const Qss2Options& options)
    : plant_(std::move(plant)), executor_(executor) {
  if (!plant_) throw std::invalid_argument("Qss2: plant is null");
  n_ = plant_->n_states();
  m_ = plant_->n_inputs();
  plant_->check_sizes(x0, u0);
  if (options.dq_rel.size() != n_ || options.dq_min.size() != n_)
    throw std::invalid_argument("Qss2: dq_rel and dq_min need one value per state (" +
                                std::to_string(n_) + ")");
  for (int i = 0; i < n_; ++i) {
    if (!(options.dq_min[i] > 0.0) || !std::isfinite(options.dq_min[i]))
      throw std::invalid_argument("Qss2: dq_min[" + std::to_string(i) + "] (" +
                                  plant_->state_names()[i] + ") must be a finite value > 0");
    if (!(options.dq_rel[i] >= 0.0) || !std::isfinite(options.dq_rel[i]))
      throw std::invalid_argument("Qss2: dq_rel[" + std::to_string(i) + "] (" +
                                  plant_->state_names()[i] + ") must be a finite value >= 0");
  }
  exact_jacobian_ = options.jacobian == JacobianMode::Plant && plant_->has_jacobian();
  second_derivative_ = options.second_derivative;
  log_events_ = options.log_events;
  log_budget_ = options.log_budget;
  id_ = executor_.attach(*this, EventKind::Integrator, n_);

  pattern_ = plant_->dependency_pattern();
  if (pattern_.size() == 0) pattern_ = probe_dependency_pattern(*plant_, x0, u0);
  if (pattern_.rows() != n_ || pattern_.cols() != n_ + m_)
    throw std::invalid_argument(plant_->name() + ": dependency pattern has the wrong shape");
  dependent_start_.assign(1, 0);
  for (int k = 0; k < n_ + m_; ++k) {
    for (int j = 0; j < n_; ++j)
      if (pattern_(j, k)) dependent_index_.push_back(j);
    dependent_start_.push_back(static_cast<int>(dependent_index_.size()));
  }
  dependency_start_.assign(1, 0);
  for (int j = 0; j < n_; ++j) {
    for (int k = 0; k < n_ + m_; ++k)
      if (pattern_(j, k)) dependency_index_.push_back(k);
    dependency_start_.push_back(static_cast<int>(dependency_index_.size()));
  }
  self_dependent_.resize(n_);
  for (int i = 0; i < n_; ++i) self_dependent_[i] = pattern_(i, i);

  const double t0 = executor_.now();
  tx_.assign(n_, t0);
  tq_.assign(n_, t0);
  tu_.assign(m_, t0);
  x0_.assign(x0.data(), x0.data() + n_);
  x1_.assign(n_, 0.0);
  x2_.assign(n_, 0.0);
  q0_ = x0_;
  q1_.assign(n_, 0.0);  // the quantised trajectories start flat, as in qss-solver
  u0_.assign(u0.data(), u0.data() + m_);
  u1_.assign(m_, 0.0);
  dq_rel_.assign(options.dq_rel.data(), options.dq_rel.data() + n_);
  dq_min_.assign(options.dq_min.data(), options.dq_min.data() + n_);
  dq_.resize(n_);
  angle_.resize(n_);
  for (int i = 0; i < n_; ++i) angle_[i] = plant_->is_angle(i);
  for (int i = 0; i < n_; ++i) dq_[i] = std::max(dq_min_[i], dq_rel_[i] * magnitude(i, x0_[i]));

  jacobian_ = Matrix::Zero(n_, n_ + m_);
  jacobian_points_ = Matrix::Zero(n_ + m_, n_ + m_);
  z_.resize(n_ + m_);
  z_shifted_.resize(n_ + m_);
  zdot_.resize(n_ + m_);
  f_.resize(n_);
  f_step_.resize(n_);
  second_.resize(n_);
  seeds_.resize(n_ + m_, n_ + m_ + 1);
  pair_seeds_ = Matrix::Zero(n_ + m_, 2 * (n_ + m_));
  for (int k = 0; k < n_ + m_; ++k) pair_seeds_(k, 2 * k) = 1.0;
  slope_change_ = Vector::Zero(m_);
  prefetched_ = Matrix::Zero(n_, m_);
  input_columns_pass_ = exact_jacobian_ && plant_->input_columns_pass_seeds() >= 2;
  tangents_.resize(n_, n_ + m_ + 1);
  changed_.reserve(n_ + m_);
  columns_.reserve(n_ + m_);
  affected_.reserve(n_);
  is_affected_.assign(n_, 0);
  events_per_state_.assign(n_, 0);

  // The first evaluation fills every column and sets the slope of, and schedules, every
  // integrator. All of them count as affected, not only the dependents of some variable: a
  // state whose f depends on nothing (an empty row of the pattern, e.g. xdot = -9.81) is
  // reached by no change of a variable, so this is the only time it gets its slope.
  for (int k = 0; k < n_ + m_; ++k) changed_.push_back(k);
  for (int j = 0; j < n_; ++j) {
    is_affected_[j] = 1;
    affected_.push_back(j);
  }
  refresh(t0);
}

void Qss2::reset_states(double time, const double* x) {
  for (int i = 0; i < n_; ++i)
    if (!std::isfinite(x[i]))
      throw std::invalid_argument("Qss2::reset_states: x[" + std::to_string(i) + "] (" +
                                  plant_->state_names()[i] + ") is not finite");
  // As the constructor: flat trajectories at x, quanta from x, every column and every
  // integrator refreshed.
  for (int i = 0; i < n_; ++i) {
    tx_[i] = tq_[i] = time;
    x0_[i] = q0_[i] = x[i];
    x1_[i] = x2_[i] = q1_[i] = 0.0;
    dq_[i] = std::max(dq_min_[i], dq_rel_[i] * magnitude(i, x0_[i]));
  }
  changed_.clear();
  affected_.clear();
  for (int k = 0; k < n_ + m_; ++k) changed_.push_back(k);
  for (int j = 0; j < n_; ++j) {
    is_affected_[j] = 1;
    affected_.push_back(j);
  }
  refresh(time);
}

void Qss2::states(double t, double* out) const {
  for (int i = 0; i < n_; ++i) out[i] = state(i, t);
}

void Qss2::state_derivatives(double t, double* out) const {
  for (int i = 0; i < n_; ++i) out[i] = state_derivative(i, t);
}

void Qss2::quantised_states(double t, double* out) const {
  for (int i = 0; i < n_; ++i) out[i] = quantised(i, t);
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
  dq_[i] = std::max(dq_min_[i], dq_rel_[i] * magnitude(i, x0_[i]));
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

void Qss2::log_event(double time, EventKind kind, int index) {
  if (log_budget_) {
    log_budget_->charge(sizeof(EventRecord), time);
    if (event_log_.size() == event_log_.capacity()) {
      // Grow by doubling, but never past what the budget leaves room for.
      const std::size_t room = event_log_.size() + (log_budget_->limit() - log_budget_->used()) / sizeof(EventRecord) + 1;
      event_log_.reserve(std::min(std::max<std::size_t>(2 * event_log_.capacity(), 256), room));
    }
  }
  event_log_.push_back({time, kind, index});
}

void Qss2::set_inputs(double time, const std::vector<int>& inputs, const double* values,
                      const double* slopes) {
  const double started = profile_ ? Profile::now() : 0.0;
  for (std::size_t r = 0; r < inputs.size(); ++r) {
    const int k = inputs[r];
    if (k < 0 || k >= m_) throw std::out_of_range("Qss2::set_inputs: no input " + std::to_string(k));
    if (!std::isfinite(values[r]) || !std::isfinite(slopes[r]))
      fail("input " + plant_->input_names()[k] + " set to a non-finite value or slope", time);
    if (values[r] != input(k, time)) input_value_jumped_ = true;
    slope_change_[k] += slopes[r] - u1_[k];
    u0_[k] = values[r];
    u1_[k] = slopes[r];
    tu_[k] = time;
    changed_.push_back(n_ + k);
    if (log_events_) log_event(time, EventKind::Input, k);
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

template <class Call>
void Qss2::call_plant(const double* z, Call&& call) {
  try {
    call();
  } catch (const ModelDomainError& error) {
    std::ostringstream msg;
    msg << "at t = " << executor_.now() << " s: " << error.what() << "; state:";
    for (int i = 0; i < n_; ++i) msg << ' ' << plant_->state_names()[i] << '=' << z[i];
    throw ModelDomainError(msg.str());
  }
}

void Qss2::evaluate_f(const double* z, double* out) {
  ++f_evaluations_;
  call_plant(z, [&] { plant_->derivatives(z, z + n_, out); });
}

void Qss2::update_numerical_column(int k) {
  jacobian_points_.col(k) = z_;
  const double saved = z_[k];
  const double h = difference_step(saved);
  z_[k] = saved + h;
  const double step = z_[k] - saved;  // the step actually taken, after rounding
  evaluate_f(z_.data(), f_step_.data());
  z_[k] = saved;
  for_each_dependent(k, [&](int j) { jacobian_(j, k) = (f_step_[j] - f_[j]) / step; });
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
  // One test for all of f: f - f is 0 for a finite value and NaN otherwise, so the sum is 0
  // exactly when every component is finite (no branch per component); the loop that names
  // the first bad component runs only then.
  double finite_test = 0.0;
  for (int j = 0; j < n_; ++j) finite_test += f_[j] - f_[j];
  if (finite_test != 0.0)
    for (int j = 0; j < n_; ++j)
      if (!std::isfinite(f_[j])) fail("f[" + std::to_string(j) + "] (d" + plant_->state_names()[j] + "/dt) is not finite", time);

  // The states whose f changed: one changed variable's dependents as they are (the usual
  // integrator event, a list without repeats), else their union with what the caller marked
  // (the first evaluation and a reset mark every state, for those whose f depends on nothing).
  const int* affected_begin;
  const int* affected_end;
  if (changed_.size() == 1 && affected_.empty()) {
    affected_begin = dependent_index_.data() + dependent_start_[changed_.front()];
    affected_end = dependent_index_.data() + dependent_start_[changed_.front() + 1];
  } else {
    for (int k : changed_) {
      for_each_dependent(k, [&](int j) {
        if (!is_affected_[j]) {
          is_affected_[j] = 1;
          affected_.push_back(j);
        }
      });
    }
    affected_begin = affected_.data();
    affected_end = affected_begin + affected_.size();
  }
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
  changed_.clear();
  affected_.clear();
}

void Qss2::reschedule(int i, double time) {
  if (!std::isfinite(x0_[i]) || !std::isfinite(dq_[i]))
    fail("the state " + plant_->state_names()[i] + " is no longer finite (the solution diverges)", time);
  const double tau = time_to_band(x0_[i] - q0_[i], x1_[i] - q1_[i], x2_[i], dq_[i]);
  double next = time + tau;
  if (tau > 0.0 && !(next > time)) next = std::nextafter(time, kNever);
  executor_.schedule(id_, i, next);
}

void Qss2::fail(const std::string& what, double time) const {
  std::ostringstream msg;
  msg.precision(10);
  msg << plant_->name() << ": simulation stopped at t = " << time << " s: " << what << "; state:";
  for (int i = 0; i < n_; ++i) msg << ' ' << plant_->state_names()[i] << '=' << state(i, time);
  throw SimulationError(msg.str());
}

}  // namespace qsscontrol
