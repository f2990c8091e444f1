// The controller interface of the closed loop, and the component that runs a controller. An
// event-driven controller (objective directed control) computes after every integrator event;
// a sampled-data controller computes every period() as a time event and holds its outputs
// through the actuators' zero-order hold. Guidance and scenario events talk to either through
// references (per state) and presets (per input).
#pragma once

#include <cstdint>
#include <string>

#include "executor.hpp"
#include "integrator.hpp"

namespace qsscontrol {

class ClosedLoopController {
 public:
  virtual ~ClosedLoopController() = default;
  virtual std::string name() const = 0;
  // 0: event-driven (update after every integrator event); > 0: sampled with this period [s].
  virtual double period() const { return 0.0; }
  // Called once at the start time before the first update.
  virtual void start(double /*time*/) {}
  // One control calculation at `time`. Also called by guidance and scenario events right
  // after they changed a reference, a preset or an allocation.
  virtual void update(double time) = 0;

  // Whether some term of the controller follows a reference in `state`.
  virtual bool has_reference(int state) const = 0;
  virtual void set_reference(int state, double value) = 0;
  virtual double reference(int state) const = 0;
  // The preset (feed-forward) level of an input, e.g. the trim rpm for a new speed.
  virtual void set_preset(int input, double value) = 0;
  // The actuators have stuck this input: the controller stops using it.
  virtual void input_failed(int input) = 0;
  virtual std::int64_t calculations() const = 0;
};

// Runs a controller in the executor: start and a first update at the construction time, then
// an update after every integrator event (period() == 0) or every period() (time events,
// slot 0 start, slot 1 the period).
class ControllerDriver : public Component, public IntegratorObserver {
 public:
  ControllerDriver(Integrator& integrator, ClosedLoopController& controller);
  void on_event(int slot, double time) override;
  void after_event(Integrator& integrator, EventKind kind, int index, double time) override;

 private:
  Integrator& integrator_;
  ClosedLoopController& controller_;
  int id_ = -1;
  double period_ = 0.0;
  std::int64_t ticks_ = 0;
  double start_ = 0.0;
};

}  // namespace qsscontrol
