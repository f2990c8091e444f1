// QSS2 (Kofman 2002) as section 2 of the paper describes it: per state a second-order state
// trajectory and a first-order quantised trajectory; a function block that evaluates f at the
// quantised trajectories and keeps df/dz up to date one column per event.
#pragma once

#include <cstddef>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "executor.hpp"
#include "integrator.hpp"
#include "plant.hpp"

namespace qsscontrol {

enum class JacobianMode {
  Plant,      // the plant's exact columns when it has them, otherwise Numerical
  Numerical,  // forward differences of f, as eq. (6) of the paper
};

// Where the second derivative of the state trajectories comes from.
enum class SecondDerivative {
  // d/dt f(z(t)) = (df/dz)(z(t)) zdot at the current operating point, in one pass (the
  // plant's directional derivative, or a forward difference along zdot). As accurate as
  // qss-solver's QSS2.
  Directional,
  // The held Jacobian times the slopes, literally eq. (6): columns are only as fresh as
  // their variable's last event, which costs about 1.5x in global error.
  HeldJacobian,
};

// A run that would need, or has come to need, more memory than its budget allows. The message
// names the key to change and the estimate.
class MemoryBudgetError : public SimulationError {
 public:
  using SimulationError::SimulationError;
};

// The bytes a run may spend on what it records (samples, the event log). Every record is
// charged before it is stored; a charge past the limit throws MemoryBudgetError, so a run
// whose record grows without bound (t_end = 1e12, a vanishing quantum) stops with a message
// instead of taking the machine's memory. A few instructions per record, no allocation.
class RecordBudget {
 public:
  explicit RecordBudget(std::size_t limit = std::numeric_limits<std::size_t>::max()) : limit_(limit) {}
  void charge(std::size_t bytes, double time) {
    if (bytes > limit_ - used_) exceeded(time);
    used_ += bytes;
  }
  std::size_t limit() const { return limit_; }
  std::size_t used() const { return used_; }
  // What the error adds after the figures: what is recorded and which keys to change.
  void set_advice(std::string advice) { advice_ = std::move(advice); }

 private:
  [[noreturn]] void exceeded(double time) const;
  std::size_t limit_;
  std::size_t used_ = 0;
  std::string advice_;
};

// "5.93 GB": bytes for a message.
std::string format_bytes(double bytes);

struct Qss2Options {
  Vector dq_rel;  // per state; the quantum is max(dq_min, dq_rel |x|) at each requantisation
  Vector dq_min;  // per state, > 0
  JacobianMode jacobian = JacobianMode::Plant;
  SecondDerivative second_derivative = SecondDerivative::Directional;
  bool log_events = false;
  // Charged sizeof(EventRecord) per logged event when given (owned by the caller).
  RecordBudget* log_budget = nullptr;
};

struct EventRecord {
  double time;
  EventKind kind;
  int index;  // the state for integrator events, the input for input events
};

// The observer of the first integrator keeps its name.
using Qss2Observer = IntegratorObserver;

// Final, so that calls through a Qss2& (the engine's own tests, the plain simulation) bind
// statically; the closed loop holds it as an Integrator&.
class Qss2 final : public Component, public Integrator {
 public:
  Qss2(std::shared_ptr<const Plant> plant, Executor& executor, const Vector& x0,
       const Vector& u0, const Qss2Options& options);

  // Integrator i is due: requantise it and update everything that depends on it.
  void on_event(int state, double time) override;

  // Input event at `time` (the executor's now): inputs[i] takes `values[i]` and ramps with
  // `slopes[i]` from there. Re-evaluates the function block once for all of them.
  void set_inputs(double time, const std::vector<int>& inputs, const double* values,
                  const double* slopes) override;
  void set_input_slope(double time, int input, double slope);
  // Every state to x at `time` (the executor's now), requantised there: from then on the same
  // trajectories, bit for bit, as a Qss2 constructed at that time with x and the inputs'
  // values (when the input slopes are zero; otherwise the ramps continue).
  void reset_states(double time, const double* x) override;

  // For a controller that changes input slopes right after every integrator event: the
  // integrator event's plant pass then also evaluates every input column at that operating
  // point, held aside, and a slope change at the same instant needs no plant pass of its own:
  // f is unchanged, the changed inputs' columns are the ones held aside, and (df/dz) zdot
  // follows by linearity.
  void prefetch_input_columns(bool on) override { prefetch_inputs_ = on; }

  void add_observer(IntegratorObserver* observer) override { observers_.push_back(observer); }
  void set_profile(Profile* profile) override { profile_ = profile; }
  Profile* profile() const override { return profile_; }

  const Plant& plant() const override { return *plant_; }
  int n_states() const override { return n_; }
  int n_inputs() const override { return m_; }
  int component_id() const { return id_; }
  Executor& executor() override { return executor_; }

  // The second-order state trajectory at time t >= the state's last update (exact).
  double state(int i, double t) const override {
    const double tau = t - tx_[i];
    return x0_[i] + (x1_[i] + x2_[i] * tau) * tau;
  }
  void states(double t, double* out) const override;
  // Its time derivative at t.
  double state_derivative(int i, double t) const override { return x1_[i] + 2.0 * x2_[i] * (t - tx_[i]); }
  void state_derivatives(double t, double* out) const override;
  double quantised(int i, double t) const override { return q0_[i] + q1_[i] * (t - tq_[i]); }
  void quantised_states(double t, double* out) const override;
  double quantised_slope(int i) const { return q1_[i]; }
  double input(int k, double t) const override { return u0_[k] + u1_[k] * (t - tu_[k]); }
  double input_slope(int k) const override { return u1_[k]; }
  double quantum(int i) const { return dq_[i]; }
  // The time of the next scheduled integrator event (for the controller's horizon).
  double next_integrator_time() const override { return executor_.next_time(id_); }

  // df/dz, z = [x; u], as the function block holds it: A = leftCols(n), B = rightCols(m).
  const Matrix& jacobian() const override { return jacobian_; }
  // Column k: the operating point z at which Jacobian column k was last evaluated.
  const Matrix& jacobian_points() const { return jacobian_points_; }
  const std::vector<std::int64_t>& events_per_state() const override { return events_per_state_; }
  std::int64_t input_events() const override { return input_events_; }
  std::int64_t f_evaluations() const override { return f_evaluations_; }
  const std::vector<EventRecord>& event_log() const { return event_log_; }
  const DependencyPattern& pattern() const { return pattern_; }

 private:
  // Re-evaluates the function block at `time` after the variables in changed_ (indices into
  // z) moved, updates their Jacobian columns and reschedules every affected integrator.
  void refresh(double time);
  void evaluate_f(const double* z, double* out);
  // Runs a plant call, adding the time and the state to a ModelDomainError.
  template <class Call>
  void call_plant(const double* z, Call&& call);
  // Fill f_, the Jacobian columns of changed_ and (if directional) second_.
  void evaluate_exact();
  bool can_reuse_pass(double time) const;
  void evaluate_numerical();
  void update_numerical_column(int k);
  void evaluate_numerical_second_derivative();
  void reschedule(int i, double time);
  void advance_state(int i, double time);
  [[noreturn]] void fail(const std::string& what, double time) const;
  void log_event(double time, EventKind kind, int index);

  std::shared_ptr<const Plant> plant_;
  Executor& executor_;
  int id_ = -1;
  int n_ = 0, m_ = 0;
  bool exact_jacobian_ = false;
  bool prefetch_inputs_ = false;
  // The plant offers derivatives_tangents_and_input_columns for the integrator event's seeds.
  bool input_columns_pass_ = false;
  // The input columns were all evaluated at the current operating point (time fresh_time_).
  bool inputs_fresh_ = false;
  double fresh_time_ = 0.0;
  bool input_value_jumped_ = false;
  SecondDerivative second_derivative_ = SecondDerivative::Directional;
  bool log_events_ = false;
  RecordBudget* log_budget_ = nullptr;

  // Flat per-variable arrays, qss-solver style. x(t) = x0 + x1 (t - tx) + x2 (t - tx)^2,
  // so x2 holds half the second derivative.
  std::vector<double> tx_, x0_, x1_, x2_;
  std::vector<double> tq_, q0_, q1_;
  std::vector<double> tu_, u0_, u1_;
  std::vector<double> dq_, dq_rel_, dq_min_;
  // Angles take their relative quantum from the wrapped value, so that it does not grow with
  // the number of turns.
  std::vector<char> angle_;
  double magnitude(int i, double x) const { return std::abs(angle_[i] ? wrap_angle(x) : x); }

  DependencyPattern pattern_;
  // The pattern as flat index lists (compressed columns and rows, as qss-solver keeps its
  // incidence): the f_j that depend on z_k are dependent_index_[dependent_start_[k] ..
  // dependent_start_[k + 1]), the z_k that f_j depends on dependency_index_[dependency_start_[j] ..].
  std::vector<int> dependent_start_, dependent_index_;
  std::vector<int> dependency_start_, dependency_index_;
  std::vector<char> self_dependent_;  // per state: f_i depends on x_i
  template <class Visit>
  void for_each_dependent(int k, Visit&& visit) const {
    const int* it = dependent_index_.data() + dependent_start_[k];
    const int* end = dependent_index_.data() + dependent_start_[k + 1];
    for (; it != end; ++it) visit(*it);
  }
  Matrix jacobian_;
  Matrix jacobian_points_;

  // Scratch space, sized once: the hot loop never allocates.
  Vector z_, z_shifted_, zdot_, f_, f_step_, second_;
  Vector slope_change_;  // per input, since the last refresh
  Matrix prefetched_;    // input columns at the operating point of time fresh_time_
  Matrix seeds_, tangents_;  // unit seeds for the changed columns, then zdot
  // For the common event that changes one variable k (no prefetching): columns 2k and 2k + 1
  // are e_k, written once, and zdot, written per event, side by side as the plant wants them;
  // the unit columns never need zeroing again.
  Matrix pair_seeds_;
  std::vector<int> changed_, affected_, columns_;
  std::vector<char> is_affected_;

  std::vector<IntegratorObserver*> observers_;
  Profile* profile_ = nullptr;
  std::vector<std::int64_t> events_per_state_;
  std::int64_t input_events_ = 0;
  std::int64_t f_evaluations_ = 0;
  std::vector<EventRecord> event_log_;
};

// The smallest tau > 0 at which |a + b tau + c tau^2| reaches dq, given |a| < dq; kNever if
// the band is never reached. Uses the cancellation-free form of the quadratic roots.
double time_to_band(double a, double b, double c, double dq);

}  // namespace qsscontrol
