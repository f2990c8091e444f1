// What everything above the integration method needs from it: the state and input
// trajectories, the held Jacobian, the next event time, observers and counters. The QSS methods
// (qss/methods.hpp: QSS2, QSS1) implement it on a shared core (qss/core.hpp); the controllers,
// guidance, samplers and monitors run on any of them unchanged.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <vector>

#include "executor.hpp"
#include "plant.hpp"

namespace qsscontrol {

class Integrator;

// One entry of an integrator's event log.
struct EventRecord {
  double time;
  EventKind kind;
  int index;  // the state for integrator events, the input for input events
};

// Wall time spent in model updates and in control calculations; the executor's share is
// what remains of a run's wall time.
struct Profile {
  double qss2 = 0.0;  // the integrator's model updates (named after QSS2, the first one)
  double control = 0.0;
  static double now();
};

// Told after every integrator or input event, once the model has been updated. An
// event-driven controller is one; output sampling at every requantisation is another.
class IntegratorObserver {
 public:
  virtual ~IntegratorObserver() = default;
  virtual void after_event(Integrator& integrator, EventKind kind, int index, double time) = 0;
};

class Integrator {
 public:
  virtual ~Integrator() = default;

  // The registered name of the method ("qss2", "qss1"; qss/methods.hpp).
  virtual const char* method() const = 0;
  virtual const Plant& plant() const = 0;
  virtual int n_states() const = 0;
  virtual int n_inputs() const = 0;
  virtual Executor& executor() = 0;

  // The state trajectory at t >= the state's last update, its time derivative and the
  // quantised trajectory the function block sees. The array forms fill n_states values in one
  // call: per-event readers (a controller's calculation) use those, one virtual call per array.
  virtual double state(int i, double t) const = 0;
  virtual void states(double t, double* out) const = 0;
  virtual double state_derivative(int i, double t) const = 0;
  virtual void state_derivatives(double t, double* out) const = 0;
  virtual double quantised(int i, double t) const = 0;
  virtual void quantised_states(double t, double* out) const = 0;

  // Input trajectories: a value and a slope per input, changed by input events.
  virtual double input(int k, double t) const = 0;
  virtual double input_slope(int k) const = 0;
  // Input event at `time` (the executor's now): inputs[i] takes values[i] and ramps with
  // slopes[i] from there.
  virtual void set_inputs(double time, const std::vector<int>& inputs, const double* values,
                          const double* slopes) = 0;

  // Sets every state to x[i] at `time` (the executor's now) and requantises all of them there,
  // as a fresh integrator started at (time, x) with the present inputs would (a restart at an
  // estimate: `[estimator] injection = "reset"`). Observers are not told. Default: not
  // supported (std::logic_error).
  virtual void reset_states(double time, const double* x);
  // Moves every state to x[i] at `time` (the executor's now) without restarting the
  // integrator: a state whose new value leaves the band of its quantum around its quantised
  // trajectory is requantised there, as an integrator event would (its Jacobian column and its
  // dependents' slopes are refreshed); every other state keeps its quantised trajectory, so the
  // held Jacobian's other columns stay what the events made them, f changes only where it reads
  // a requantised state, and the state's next event time moves.
  // Returns how many states were requantised. Observers are not told. An estimator's
  // correction enters a controller's model this way by default. Default: reset_states (every
  // state requantised).
  virtual int correct_states(double time, const double* x);

  // df/dz, z = [x; u], as the integrator holds it: A = leftCols(n), B = rightCols(m).
  virtual const Matrix& jacobian() const = 0;
  // Column k: the operating point z at which Jacobian column k was last evaluated.
  virtual const Matrix& jacobian_points() const = 0;
  // The time of the next scheduled integrator event (for a controller's horizon).
  virtual double next_integrator_time() const = 0;
  // A hint from a controller that changes input slopes right after every integrator event
  // (QSS2 then evaluates the input columns in the same plant pass). Default: ignored.
  virtual void prefetch_input_columns(bool) {}

  virtual void add_observer(IntegratorObserver* observer) = 0;
  virtual void set_profile(Profile* profile) = 0;
  virtual Profile* profile() const = 0;

  virtual const std::vector<std::int64_t>& events_per_state() const = 0;
  virtual std::int64_t input_events() const = 0;
  virtual std::int64_t f_evaluations() const = 0;
  // Every event in order, when the integrator was asked to log them (else empty).
  virtual const std::vector<EventRecord>& event_log() const = 0;
};

inline void Integrator::reset_states(double, const double*) {
  throw std::logic_error("this integrator cannot reset its states");
}

inline int Integrator::correct_states(double time, const double* x) {
  reset_states(time, x);
  return n_states();
}

}  // namespace qsscontrol
