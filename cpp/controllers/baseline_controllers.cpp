#include "controllers/baseline_controllers.hpp"

#include "controllers/callback_controller.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

namespace qsscontrol::baselines {

UpdateTimes::UpdateTimes(std::size_t capacity) : capacity_(capacity) { samples_.reserve(capacity); }

void UpdateTimes::add(double seconds) {
  if (samples_.size() < capacity_) samples_.push_back(seconds);  // within the reserve: no allocation
  ++count_;
  total_ += seconds;
}

void UpdateTimes::clear() {
  samples_.clear();
  count_ = 0;
  total_ = 0.0;
}

TimedController::TimedController(std::unique_ptr<ClosedLoopController> inner, std::shared_ptr<UpdateTimes> times,
                                 const Integrator* integrator)
    : inner_(std::move(inner)), times_(std::move(times)), integrator_(integrator) {
  if (!inner_) throw std::invalid_argument("TimedController: no controller");
}

void TimedController::update(double time) {
  if (!times_) return inner_->update(time);
  const Profile* profile = integrator_ ? integrator_->profile() : nullptr;
  const std::int64_t before = inner_->calculations();
  const double qss2_before = profile ? profile->qss2 : 0.0;
  const double t0 = Profile::now();
  inner_->update(time);
  const double elapsed = (Profile::now() - t0) - (profile ? profile->qss2 - qss2_before : 0.0);
  // Only updates that calculated something are a control update's cost.
  if (inner_->calculations() != before) times_->add(elapsed);
}

template <class Law>
SampledBaseline<Law>::SampledBaseline(std::string name, Law law, Integrator& integrator, Actuators& actuators,
                                      const StateSource& source, const PlantRoles& roles, std::vector<int> driven,
                                      double depth, double heading, double speed,
                                      std::shared_ptr<UpdateTimes> times)
    : name_(std::move(name)),
      law_(std::move(law)),
      integrator_(integrator),
      actuators_(actuators),
      source_(source),
      roles_(roles),
      driven_(std::move(driven)),
      failed_(static_cast<std::size_t>(actuators.n_inputs()), 0),
      x_(static_cast<std::size_t>(source.n_states()), 0.0),
      u_(static_cast<std::size_t>(actuators.n_inputs()), 0.0),
      period_(law_.config().period),
      depth_(depth),
      heading_(heading),
      speed_(speed),
      times_(std::move(times)) {
  for (int i : driven_)
    if (i < 0 || i >= actuators.n_inputs()) throw std::invalid_argument(name_ + ": driven input out of range");
  law_.set_references(depth_, heading_, speed_);
}

template <class Law>
void SampledBaseline<Law>::start(double time) {
  start_ = time;
  ticks_ = 0;
  source_.state(time, x_.data());
  law_.reset(x_.data());
}

template <class Law>
void SampledBaseline<Law>::update(double time) {
  // The driver's ticks are at start + k period; anything else is an extra call.
  const double next = start_ + static_cast<double>(ticks_) * period_;
  if (time < next - 1e-9 * period_) return;
  ++ticks_;
  Profile* profile = integrator_.profile();
  const double qss2_before = profile ? profile->qss2 : 0.0;
  const double t0 = Profile::now();
  source_.state(time, x_.data());
  for (int i = 0; i < actuators_.n_inputs(); ++i) u_[static_cast<std::size_t>(i)] = actuators_.value(i, time);
  law_.step(time, x_.data(), u_.data());
  for (int i : driven_) {
    if (failed_[static_cast<std::size_t>(i)] || actuators_.failed(i)) continue;
    const double held = actuators_.value(i, time);
    const double step = actuators_.rate_limit()[i] * period_;
    const double target = std::min(held + step, std::max(held - step, u_[static_cast<std::size_t>(i)]));
    // An unchanged command needs no input event (QSS2 would re-evaluate for nothing).
    if (target != held) actuators_.hold(time, i, target);
  }
  ++calculations_;
  // As ODC's share: without the model updates its input events caused (counted as qss2).
  const double elapsed = (Profile::now() - t0) - (profile ? profile->qss2 - qss2_before : 0.0);
  if (profile) profile->control += elapsed;
  if (times_) times_->add(elapsed);
}

template <class Law>
bool SampledBaseline<Law>::has_reference(int state) const {
  return state >= 0 && (state == roles_.depth || state == roles_.heading || state == roles_.surge);
}

template <class Law>
void SampledBaseline<Law>::set_reference(int state, double value) {
  if (!has_reference(state))
    throw std::invalid_argument(name_ + ": follows references in depth, heading and surge only, not state " +
                                std::to_string(state));
  if (state == roles_.depth) depth_ = value;
  if (state == roles_.heading) heading_ = value;
  if (state == roles_.surge) speed_ = value;
  law_.set_references(depth_, heading_, speed_);
  for (const auto& objective : mirrored_) {
    auto* quadratic = dynamic_cast<QuadraticObjective*>(objective.get());
    if (!quadratic) continue;
    const auto& states = quadratic->states();
    if (std::find(states.begin(), states.end(), state) != states.end()) quadratic->set_reference(state, value);
  }
}

template <class Law>
double SampledBaseline<Law>::reference(int state) const {
  if (state == roles_.depth) return depth_;
  if (state == roles_.heading) return heading_;
  if (state == roles_.surge) return speed_;
  throw std::invalid_argument(name_ + ": no reference in state " + std::to_string(state));
}

template <class Law>
void SampledBaseline<Law>::set_preset(int input, double value) {
  // The trim rpm of a new speed: the speed loop's feed-forward. Other presets mean nothing to
  // these laws (their planes trim at 0).
  if (input == roles_.thrust) law_.set_speed_feedforward(value);
}

template <class Law>
void SampledBaseline<Law>::input_failed(int input) {
  if (input >= 0 && input < actuators_.n_inputs()) failed_[static_cast<std::size_t>(input)] = 1;
}

template class SampledBaseline<PidAutopilot>;
template class SampledBaseline<SmcAutopilot>;
template class SampledBaseline<CallbackLaw>;

}  // namespace qsscontrol::baselines
