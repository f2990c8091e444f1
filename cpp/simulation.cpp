#include "simulation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

namespace qsscontrol {

namespace {
bool later(const double ta, std::size_t oa, const double tb, std::size_t ob) {
  return ta > tb || (ta == tb && oa > ob);
}
}  // namespace

void TimeEvents::attach(Executor& executor) {
  executor_ = &executor;
  id_ = executor.attach(*this, EventKind::Time, 1);
}

void TimeEvents::add(double time, Action action) {
  if (!std::isfinite(time)) throw std::invalid_argument("time event at a non-finite time");
  if (executor_ && time < executor_->now())
    throw std::invalid_argument("time event at t = " + std::to_string(time) + " lies in the past");
  pending_.push_back({time, added_++, std::move(action)});
  std::push_heap(pending_.begin(), pending_.end(), [](const Entry& a, const Entry& b) {
    return later(a.time, a.order, b.time, b.order);
  });
  schedule_next();
}

void TimeEvents::schedule_next() {
  if (executor_) executor_->schedule(id_, 0, pending_.empty() ? kNever : pending_.front().time);
}

void TimeEvents::on_event(int, double time) {
  std::pop_heap(pending_.begin(), pending_.end(), [](const Entry& a, const Entry& b) {
    return later(a.time, a.order, b.time, b.order);
  });
  Action action = std::move(pending_.back().action);
  pending_.pop_back();
  schedule_next();
  action(time);
}

Sampler::Sampler(Qss2& qss, Executor& executor, std::vector<double> times, double t_end)
    : qss_(qss), executor_(executor), requested_(std::move(times)) {
  for (std::size_t i = 0; i < requested_.size(); ++i) {
    if (!std::isfinite(requested_[i]) || requested_[i] < executor.now() || requested_[i] > t_end)
      throw std::invalid_argument("sample_times[" + std::to_string(i) + "] = " +
                                  std::to_string(requested_[i]) + " is outside [t0, t_end]");
    if (i > 0 && requested_[i] < requested_[i - 1])
      throw std::invalid_argument("sample_times must be sorted (index " + std::to_string(i) + ")");
  }
  every_event_ = requested_.empty();
  id_ = executor.attach(*this, EventKind::Sample, 1);
  if (every_event_) {
    qss.add_observer(this);
    record(executor.now());
  } else {
    t_.reserve(requested_.size());
    x_.reserve(requested_.size() * qss.n_states());
    executor.schedule(id_, 0, requested_.front());
  }
}

void Sampler::record(double time) {
  t_.push_back(time);
  for (int i = 0; i < qss_.n_states(); ++i) x_.push_back(qss_.state(i, time));
}

void Sampler::on_event(int, double time) {
  // Several requested times can coincide; each gets its row.
  while (next_ < requested_.size() && requested_[next_] <= time) {
    record(requested_[next_]);
    ++next_;
  }
  executor_.schedule(id_, 0, next_ < requested_.size() ? requested_[next_] : kNever);
}

void Sampler::after_event(Qss2&, EventKind kind, int, double time) {
  if (kind == EventKind::Integrator) record(time);
}

void Sampler::finish(double t_end) {
  if (every_event_ && (t_.empty() || t_.back() < t_end)) record(t_end);
}

Simulation::Simulation(std::shared_ptr<const Plant> plant, const Vector& x0, const Vector& u0,
                       SimulationOptions options)
    : options_(std::move(options)) {
  if (!(options_.t_end > 0.0) || !std::isfinite(options_.t_end))
    throw std::invalid_argument("t_end must be a finite time > 0, got " + std::to_string(options_.t_end));
  qss_ = std::make_unique<Qss2>(std::move(plant), executor_, x0, u0, options_.qss);
  time_events_.attach(executor_);
  sampler_ = std::make_unique<Sampler>(*qss_, executor_, options_.sample_times, options_.t_end);
}

void Simulation::run(const std::function<void()>& poll) {
  const auto start = std::chrono::steady_clock::now();
  std::int64_t events = 0;
  while (executor_.step(options_.t_end))
    if (poll && ++events % kPollEvents == 0) poll();
  executor_.set_now(options_.t_end);
  sampler_->finish(options_.t_end);
  wall_time_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace qsscontrol
