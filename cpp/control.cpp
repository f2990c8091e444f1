#include "control.hpp"

#include <cmath>
#include <stdexcept>

namespace qsscontrol {

ControllerDriver::ControllerDriver(Integrator& integrator, ClosedLoopController& controller)
    : integrator_(integrator), controller_(controller), period_(controller.period()) {
  if (!(period_ >= 0.0) || !std::isfinite(period_))
    throw std::invalid_argument("controller '" + controller.name() + "': period must be finite and >= 0");
  Executor& executor = integrator.executor();
  start_ = executor.now();
  id_ = executor.attach(*this, EventKind::Controller, 2);
  if (period_ == 0.0) integrator.add_observer(this);
  executor.schedule(id_, 0, start_);
}

void ControllerDriver::on_event(int slot, double time) {
  Executor& executor = integrator_.executor();
  if (slot == 0) {
    executor.cancel(id_, 0);
    controller_.start(time);
    controller_.update(time);
    if (period_ > 0.0) executor.schedule(id_, 1, start_ + period_);
    return;
  }
  controller_.update(time);
  // From the start time, not from the last tick, so that the ticks do not drift.
  ++ticks_;
  executor.schedule(id_, 1, start_ + static_cast<double>(ticks_ + 1) * period_);
}

void ControllerDriver::after_event(Integrator&, EventKind kind, int, double time) {
  if (kind == EventKind::Integrator) controller_.update(time);
}

}  // namespace qsscontrol
