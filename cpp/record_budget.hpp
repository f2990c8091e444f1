// What a run may spend on its record (samples, the event log), apart from any integration
// method: the samplers, the event log and the scenario's validation all charge one budget.
#pragma once

#include <cstddef>
#include <limits>
#include <string>

#include "plant.hpp"  // SimulationError

namespace qsscontrol {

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

}  // namespace qsscontrol
