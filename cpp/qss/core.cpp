#include "qss/core.hpp"

#include <algorithm>
#include <chrono>
#include <sstream>
#include <stdexcept>

namespace qsscontrol {

double Profile::now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

QssCore::QssCore(const char* method, const char* label, std::shared_ptr<const Plant> plant, Executor& executor,
                 const Vector& x0, const Vector& u0, const QssOptions& options)
    : plant_(std::move(plant)), executor_(executor), method_(method), label_(label) {
  const std::string prefix = std::string(label) + ": ";
  if (!plant_) throw std::invalid_argument(prefix + "plant is null");
  n_ = plant_->n_states();
  m_ = plant_->n_inputs();
  plant_->check_sizes(x0, u0);
  if (options.dq_rel.size() != n_ || options.dq_min.size() != n_)
    throw std::invalid_argument(prefix + "dq_rel and dq_min need one value per state (" + std::to_string(n_) + ")");
  for (int i = 0; i < n_; ++i) {
    if (!(options.dq_min[i] > 0.0) || !std::isfinite(options.dq_min[i]))
      throw std::invalid_argument(prefix + "dq_min[" + std::to_string(i) + "] (" + plant_->state_names()[i] +
                                  ") must be a finite value > 0");
    if (!(options.dq_rel[i] >= 0.0) || !std::isfinite(options.dq_rel[i]))
      throw std::invalid_argument(prefix + "dq_rel[" + std::to_string(i) + "] (" + plant_->state_names()[i] +
                                  ") must be a finite value >= 0");
  }
  exact_jacobian_ = options.jacobian == JacobianMode::Plant && plant_->has_jacobian();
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
  tu_.assign(m_, t0);
  u0_.assign(u0.data(), u0.data() + m_);
  u1_.assign(m_, 0.0);
  dq_rel_.assign(options.dq_rel.data(), options.dq_rel.data() + n_);
  dq_min_.assign(options.dq_min.data(), options.dq_min.data() + n_);
  dq_.resize(n_);
  angle_.resize(n_);
  for (int i = 0; i < n_; ++i) angle_[i] = plant_->is_angle(i);
  for (int i = 0; i < n_; ++i) dq_[i] = quantum_at(i, x0[i]);

  jacobian_ = Matrix::Zero(n_, n_ + m_);
  jacobian_points_ = Matrix::Zero(n_ + m_, n_ + m_);
  z_.resize(n_ + m_);
  f_.resize(n_);
  f_step_.resize(n_);
  changed_.reserve(n_ + m_);
  affected_.reserve(n_);
  is_affected_.assign(n_, 0);
  events_per_state_.assign(n_, 0);
}

void QssCore::check_finite_states(const char* operation, const double* x) const {
  for (int i = 0; i < n_; ++i)
    if (!std::isfinite(x[i]))
      throw std::invalid_argument(std::string(label_) + "::" + operation + ": x[" + std::to_string(i) + "] (" +
                                  plant_->state_names()[i] + ") is not finite");
}

void QssCore::mark_everything() {
  changed_.clear();
  affected_.clear();
  for (int k = 0; k < n_ + m_; ++k) changed_.push_back(k);
  for (int j = 0; j < n_; ++j) {
    is_affected_[j] = 1;
    affected_.push_back(j);
  }
}

void QssCore::no_input(int k) const {
  throw std::out_of_range(std::string(label_) + "::set_inputs: no input " + std::to_string(k));
}

void QssCore::non_finite_input(int k, double time) const {
  fail("input " + plant_->input_names()[k] + " set to a non-finite value or slope", time);
}

void QssCore::update_numerical_column(int k) {
  jacobian_points_.col(k) = z_;
  const double saved = z_[k];
  const double h = difference_step(saved);
  z_[k] = saved + h;
  const double step = z_[k] - saved;  // the step actually taken, after rounding
  evaluate_f(z_.data(), f_step_.data());
  z_[k] = saved;
  for_each_dependent(k, [&](int j) { jacobian_(j, k) = (f_step_[j] - f_[j]) / step; });
}

void QssCore::log_event(double time, EventKind kind, int index) {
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

void QssCore::name_non_finite_f(double time) const {
  for (int j = 0; j < n_; ++j)
    if (!std::isfinite(f_[j])) fail("f[" + std::to_string(j) + "] (d" + plant_->state_names()[j] + "/dt) is not finite", time);
  fail("f is not finite", time);
}

void QssCore::rethrow_with_state(const ModelDomainError& error, const double* z) const {
  std::ostringstream msg;
  msg << "at t = " << executor_.now() << " s: " << error.what() << "; state:";
  for (int i = 0; i < n_; ++i) msg << ' ' << plant_->state_names()[i] << '=' << z[i];
  throw ModelDomainError(msg.str());
}

void QssCore::fail(const std::string& what, double time) const {
  std::ostringstream msg;
  msg.precision(10);
  msg << plant_->name() << ": simulation stopped at t = " << time << " s: " << what << "; state:";
  for (int i = 0; i < n_; ++i) msg << ' ' << plant_->state_names()[i] << '=' << state(i, time);
  throw SimulationError(msg.str());
}

}  // namespace qsscontrol
