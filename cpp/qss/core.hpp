// What every QSS method shares, whatever its order: the plant and its dependency lists, the
// quanta, the input trajectories, the held Jacobian and its operating points, the scratch
// operating point z and f, the event log, observers, the profile and the counters.
//
// A method (qss2.hpp, qss1.hpp) derives from QssCore, final, and adds its own trajectories,
// its quantiser advance and its next-event time. The core has no virtual call of its own in
// the per-event path: a method's on_event and refresh are its own code, calling the core's
// inline helpers, so the executor's one virtual on_event per event is all the dispatch there
// is. What differs between methods is chosen once, at construction (methods.hpp).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "executor.hpp"
#include "integrator.hpp"
#include "plant.hpp"
#include "record_budget.hpp"

namespace qsscontrol {

enum class JacobianMode {
  Plant,      // the plant's exact columns when it has them, otherwise Numerical
  Numerical,  // forward differences of f, as eq. (6) of the paper
};

// Where the second derivative of the state trajectories comes from (QSS2 and higher orders;
// a first-order method has none and ignores it).
enum class SecondDerivative {
  // d/dt f(z(t)) = (df/dz)(z(t)) zdot at the current operating point, in one pass (the
  // plant's directional derivative, or a forward difference along zdot). As accurate as
  // qss-solver's QSS2.
  Directional,
  // The held Jacobian times the slopes, literally eq. (6): columns are only as fresh as
  // their variable's last event, which costs about 1.5x in global error.
  HeldJacobian,
};

// One set of options for every method.
struct QssOptions {
  Vector dq_rel;  // per state; the quantum is max(dq_min, dq_rel |x|) at each requantisation
  Vector dq_min;  // per state, > 0
  JacobianMode jacobian = JacobianMode::Plant;
  SecondDerivative second_derivative = SecondDerivative::Directional;
  bool log_events = false;
  // Charged sizeof(EventRecord) per logged event when given (owned by the caller).
  RecordBudget* log_budget = nullptr;
};

class QssCore : public Component, public Integrator {
 public:
  const char* method() const override { return method_; }
  const Plant& plant() const override { return *plant_; }
  int n_states() const override { return n_; }
  int n_inputs() const override { return m_; }
  int component_id() const { return id_; }
  Executor& executor() override { return executor_; }

  double input(int k, double t) const override { return u0_[k] + u1_[k] * (t - tu_[k]); }
  double input_slope(int k) const override { return u1_[k]; }
  double quantum(int i) const { return dq_[i]; }
  double next_integrator_time() const override { return executor_.next_time(id_); }

  const Matrix& jacobian() const override { return jacobian_; }
  const Matrix& jacobian_points() const override { return jacobian_points_; }
  const DependencyPattern& pattern() const { return pattern_; }

  void add_observer(IntegratorObserver* observer) override { observers_.push_back(observer); }
  void set_profile(Profile* profile) override { profile_ = profile; }
  Profile* profile() const override { return profile_; }

  const std::vector<std::int64_t>& events_per_state() const override { return events_per_state_; }
  std::int64_t input_events() const override { return input_events_; }
  std::int64_t f_evaluations() const override { return f_evaluations_; }
  const std::vector<EventRecord>& event_log() const override { return event_log_; }

 protected:
  // Checks the sizes and the quanta (messages start with `label`, e.g. "Qss2"), attaches n
  // integrator slots to the executor, builds the dependency lists, starts the inputs at u0
  // and the quanta at x0, and sizes the Jacobian and the scratch space. The method then sets
  // its trajectories and runs its first evaluation.
  QssCore(const char* method, const char* label, std::shared_ptr<const Plant> plant, Executor& executor,
          const Vector& x0, const Vector& u0, const QssOptions& options);

  // The quantum of state i for a requantisation at value x.
  double quantum_at(int i, double x) const { return std::max(dq_min_[i], dq_rel_[i] * magnitude(i, x)); }
  // Angles take their relative quantum from the wrapped value, so that it does not grow with
  // the number of turns.
  double magnitude(int i, double x) const { return std::abs(angle_[i] ? wrap_angle(x) : x); }

  template <class Visit>
  void for_each_dependent(int k, Visit&& visit) const {
    const int* it = dependent_index_.data() + dependent_start_[k];
    const int* end = dependent_index_.data() + dependent_start_[k + 1];
    for (; it != end; ++it) visit(*it);
  }
  // Every variable changed and every state affected: the first evaluation and a reset. Not
  // only the dependents of some variable: a state whose f depends on nothing (an empty row of
  // the pattern, e.g. xdot = -9.81) is reached by no change, so this is where it gets its slope.
  void mark_everything();
  // The states whose f changed after the variables in changed_ moved: one changed variable's
  // dependents as they are (the usual integrator event, a list without repeats), else their
  // union with what the caller marked in affected_. The method's visit sets is_affected_[j]
  // back to 0 for each of them, then calls end_refresh().
  void affected_states(const int*& begin, const int*& end) {
    if (changed_.size() == 1 && affected_.empty()) {
      begin = dependent_index_.data() + dependent_start_[changed_.front()];
      end = dependent_index_.data() + dependent_start_[changed_.front() + 1];
      return;
    }
    for (int k : changed_) {
      for_each_dependent(k, [&](int j) {
        if (!is_affected_[j]) {
          is_affected_[j] = 1;
          affected_.push_back(j);
        }
      });
    }
    begin = affected_.data();
    end = begin + affected_.size();
  }
  void end_refresh() {
    changed_.clear();
    affected_.clear();
  }

  // Fails unless every component of f_ is finite. One test for all of f: f - f is 0 for a
  // finite value and NaN otherwise, so the sum is 0 exactly when every component is finite (no
  // branch per component); the loop that names the first bad component runs only then.
  void check_f_finite(double time) const {
    double finite_test = 0.0;
    for (int j = 0; j < n_; ++j) finite_test += f_[j] - f_[j];
    if (finite_test != 0.0) name_non_finite_f(time);
  }
  // Checks an input event's entry r (a known input, finite value and slope), logs it and marks
  // the input changed; the method then stores the new trajectory. Inline: ODC sets slopes
  // after every integrator event.
  void accept_input(double time, int k, double value, double slope) {
    if (k < 0 || k >= m_) no_input(k);
    if (!std::isfinite(value) || !std::isfinite(slope)) non_finite_input(k, time);
    changed_.push_back(n_ + k);
    if (log_events_) log_event(time, EventKind::Input, k);
  }

  // Fails (std::invalid_argument, naming `operation`, e.g. "reset_states", the index and the
  // state) unless every x[i] is finite: a reset or a correction given NaN.
  void check_finite_states(const char* operation, const double* x) const;

  // Runs a plant call, adding the time and the state to a ModelDomainError.
  template <class Call>
  void call_plant(const double* z, Call&& call) {
    try {
      call();
    } catch (const ModelDomainError& error) {
      rethrow_with_state(error, z);
    }
  }
  void evaluate_f(const double* z, double* out) {
    ++f_evaluations_;
    call_plant(z, [&] { plant_->derivatives(z, z + n_, out); });
  }
  // Column k of the Jacobian by a forward difference at z_ (f_ holds f(z_)).
  void update_numerical_column(int k);
  void log_event(double time, EventKind kind, int index);
  // Stops the run: the plant, the time, `what` and the state (through state(), so the method's
  // own trajectories).
  [[noreturn]] void fail(const std::string& what, double time) const;

  std::shared_ptr<const Plant> plant_;
  Executor& executor_;
  const char* method_;
  const char* label_;
  int id_ = -1;
  int n_ = 0, m_ = 0;
  bool exact_jacobian_ = false;
  bool log_events_ = false;
  RecordBudget* log_budget_ = nullptr;

  // Flat per-variable arrays, qss-solver style: u(t) = u0 + u1 (t - tu).
  std::vector<double> tu_, u0_, u1_;
  std::vector<double> dq_, dq_rel_, dq_min_;
  std::vector<char> angle_;

  DependencyPattern pattern_;
  // The pattern as flat index lists (compressed columns and rows, as qss-solver keeps its
  // incidence): the f_j that depend on z_k are dependent_index_[dependent_start_[k] ..
  // dependent_start_[k + 1]), the z_k that f_j depends on dependency_index_[dependency_start_[j] ..].
  std::vector<int> dependent_start_, dependent_index_;
  std::vector<int> dependency_start_, dependency_index_;
  std::vector<char> self_dependent_;  // per state: f_i depends on x_i
  Matrix jacobian_;
  Matrix jacobian_points_;

  // The operating point z = [quantised states; inputs] of the last evaluation and f there;
  // scratch space sized once, so that the hot loop never allocates.
  Vector z_, f_, f_step_;
  std::vector<int> changed_, affected_;
  std::vector<char> is_affected_;

  std::vector<IntegratorObserver*> observers_;
  Profile* profile_ = nullptr;
  std::vector<std::int64_t> events_per_state_;
  std::int64_t input_events_ = 0;
  std::int64_t f_evaluations_ = 0;
  std::vector<EventRecord> event_log_;

 private:
  [[noreturn]] void name_non_finite_f(double time) const;
  [[noreturn]] void no_input(int k) const;
  [[noreturn]] void non_finite_input(int k, double time) const;
  [[noreturn]] void rethrow_with_state(const ModelDomainError& error, const double* z) const;
};

// The loops over every state that each method's Integrator overrides are the same over the
// method's own inline state(), state_derivative() and quantised(): written once, here. The
// method derives from QssStateLoops<itself> and is final, so the calls bind statically.
template <class Method>
class QssStateLoops : public QssCore {
 public:
  void states(double t, double* out) const override {
    for (int i = 0; i < n_; ++i) out[i] = self().state(i, t);
  }
  void state_derivatives(double t, double* out) const override {
    for (int i = 0; i < n_; ++i) out[i] = self().state_derivative(i, t);
  }
  void quantised_states(double t, double* out) const override {
    for (int i = 0; i < n_; ++i) out[i] = self().quantised(i, t);
  }

 protected:
  using QssCore::QssCore;

 private:
  const Method& self() const { return static_cast<const Method&>(*this); }
};

}  // namespace qsscontrol
