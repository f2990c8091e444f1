// The baseline laws (PID, sliding mode) as controllers of the closed loop: sampled every
// config.period as a time event of the ControllerDriver, reading the state from the
// StateSource at each sample and holding their commands through the Actuators' zero-order
// hold. The Actuators clip to the saturation limits; the rate limit is applied here, as the
// largest change of a held value over one period (rate_limit * period), so that a sampled law
// sees the same limits as objective directed control.
//
// References arrive per state (set_reference) and are mapped through the plant's roles:
// depth, heading and surge. A failed input is left alone: the law's output for it is ignored
// and nothing else takes over its work (no baseline reallocates; objective directed control
// moves an objective to its remaining actuators only when a reallocation says so).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "actuators.hpp"
#include "control.hpp"
#include "controllers/odc/odc_controller.hpp"
#include "controllers/pid_autopilot.hpp"
#include "controllers/smc_autopilot.hpp"
#include "plant_descriptor.hpp"
#include "state_source.hpp"

namespace qsscontrol::baselines {

// Wall time of each control calculation, in a buffer sized at construction (no allocation per
// update). Beyond its capacity the calculations are still counted and summed, not stored.
class UpdateTimes {
 public:
  explicit UpdateTimes(std::size_t capacity = std::size_t{1} << 18);
  void add(double seconds);
  const std::vector<double>& samples() const { return samples_; }
  std::int64_t count() const { return count_; }
  double total() const { return total_; }
  void clear();

 private:
  std::vector<double> samples_;
  std::size_t capacity_;
  std::int64_t count_ = 0;
  double total_ = 0.0;
};

// Wraps any controller and times its update() (and nothing else); used for objective directed
// control, whose own calculations are not timed one by one. Two clock reads per update. As in
// the profile's control share, the integrator's model updates that the calculation's input
// events cause (Profile::qss2, when the run is profiled) are not the controller's time.
class TimedController final : public ClosedLoopController {
 public:
  TimedController(std::unique_ptr<ClosedLoopController> inner, std::shared_ptr<UpdateTimes> times,
                  const Integrator* integrator = nullptr);
  std::string name() const override { return inner_->name(); }
  double period() const override { return inner_->period(); }
  void start(double time) override { inner_->start(time); }
  void update(double time) override;
  bool has_reference(int state) const override { return inner_->has_reference(state); }
  void set_reference(int state, double value) override { inner_->set_reference(state, value); }
  double reference(int state) const override { return inner_->reference(state); }
  void set_preset(int input, double value) override { inner_->set_preset(input, value); }
  void input_failed(int input) override { inner_->input_failed(input); }
  std::int64_t calculations() const override { return inner_->calculations(); }

 private:
  std::unique_ptr<ClosedLoopController> inner_;
  std::shared_ptr<UpdateTimes> times_;
  const Integrator* integrator_;
};

// The common part of the two adapters. Law has set_references(depth, heading, speed),
// set_speed_feedforward(rpm), reset(x), step(t, x, u) and config().period.
template <class Law>
class SampledBaseline final : public ClosedLoopController {
 public:
  // `driven`: the inputs the law writes. `references`: initial depth, heading, speed.
  SampledBaseline(std::string name, Law law, Integrator& integrator, Actuators& actuators,
                  const StateSource& source, const PlantRoles& roles, std::vector<int> driven, double depth,
                  double heading, double speed, std::shared_ptr<UpdateTimes> times);

  std::string name() const override { return name_; }
  double period() const override { return period_; }
  void start(double time) override;
  // A calculation on the law's own clock: an update between samples (a reference change
  // calls one right away) only records the new reference, which the next sample uses.
  void update(double time) override;
  bool has_reference(int state) const override;
  void set_reference(int state, double value) override;
  double reference(int state) const override;
  void set_preset(int input, double value) override;
  void input_failed(int input) override;
  std::int64_t calculations() const override { return calculations_; }

  // The scenario's objectives, whose references in depth, heading and surge are then kept
  // equal to the law's (set_reference writes both): the loop records its references from the
  // objectives, so a guided or changed reference shows in the results as the law follows it.
  void mirror_references(std::vector<std::shared_ptr<Objective>> objectives) { mirrored_ = std::move(objectives); }

  const Law& law() const { return law_; }

 private:
  std::string name_;
  Law law_;
  Integrator& integrator_;
  Actuators& actuators_;
  const StateSource& source_;
  PlantRoles roles_;
  std::vector<int> driven_;
  std::vector<char> failed_;
  std::vector<double> x_, u_;
  double period_;
  double depth_, heading_, speed_;
  double start_ = 0.0;
  std::int64_t ticks_ = 0, calculations_ = 0;
  std::shared_ptr<UpdateTimes> times_;
  std::vector<std::shared_ptr<Objective>> mirrored_;
};

using PidController = SampledBaseline<PidAutopilot>;
using SmcController = SampledBaseline<SmcAutopilot>;

extern template class SampledBaseline<PidAutopilot>;
extern template class SampledBaseline<SmcAutopilot>;

}  // namespace qsscontrol::baselines
