#include "simulation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cctype>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

#include <unistd.h>

namespace qsscontrol {

std::size_t physical_memory() {
  const long pages = sysconf(_SC_PHYS_PAGES);
  const long page_size = sysconf(_SC_PAGE_SIZE);
  if (pages <= 0 || page_size <= 0) return 0;
  return static_cast<std::size_t>(pages) * static_cast<std::size_t>(page_size);
}

namespace {

constexpr const char* kBudgetVariable = "QSSCONTROL_MEMORY_BUDGET";

// "2000000", "2e9", "512M", "4G", "1.5Gi", "8GiB": bytes.
std::size_t parse_bytes(const std::string& text) {
  const char* begin = text.c_str();
  char* end = nullptr;
  const double number = std::strtod(begin, &end);
  std::string suffix(end);
  while (!suffix.empty() && suffix.front() == ' ') suffix.erase(suffix.begin());
  if (!suffix.empty() && suffix.back() == 'B') suffix.pop_back();  // "4GB", "4GiB", "100B"
  double scale = suffix.empty() ? 1.0 : 0.0;
  const std::string prefixes = "KMGT";
  if (suffix.size() == 1 || (suffix.size() == 2 && suffix[1] == 'i')) {
    const std::size_t at = prefixes.find(static_cast<char>(std::toupper(static_cast<unsigned char>(suffix[0]))));
    if (at != std::string::npos) scale = std::pow(suffix.size() == 2 ? 1024.0 : 1000.0, 1.0 + static_cast<double>(at));
  }
  const double bytes = number * scale;
  if (end == begin || !(bytes >= 1.0) || !(bytes < 1.8e19))
    throw std::invalid_argument(std::string(kBudgetVariable) + " = '" + text +
                                "': expected a number of bytes >= 1, e.g. 2000000000, 2e9, 512M, 4G or 4Gi");
  return static_cast<std::size_t>(bytes);
}

}  // namespace

std::size_t default_memory_budget() {
  if (const char* value = std::getenv(kBudgetVariable); value != nullptr && *value != '\0') return parse_bytes(value);
  const std::size_t physical = physical_memory();
  return physical ? physical / 4 : std::size_t{4} << 30;
}

std::string memory_budget_origin() {
  if (const char* value = std::getenv(kBudgetVariable); value != nullptr && *value != '\0')
    return std::string("set by ") + kBudgetVariable;
  return "a quarter of the physical memory";
}

std::size_t resolve_memory_budget(std::size_t budget) { return budget ? budget : default_memory_budget(); }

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

Sampler::Sampler(Integrator& qss, Executor& executor, std::vector<double> times, double t_end, RecordBudget* budget)
    : qss_(qss), executor_(executor), requested_(std::move(times)), budget_(budget) {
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
  if (budget_) {
    // Charged before it grows; requested samples were charged in full at the start.
    if (every_event_) budget_->charge(bytes_per_sample(), time);
    if (t_.size() == t_.capacity()) {
      // Doubling, but never past what the budget leaves room for.
      const std::size_t room = t_.size() + 1 + (budget_->limit() - budget_->used()) / bytes_per_sample();
      const std::size_t capacity = std::min(std::max<std::size_t>(2 * t_.capacity(), 256), room);
      t_.reserve(capacity);
      x_.reserve(capacity * qss_.n_states());
    }
  }
  t_.push_back(time);
  // One call for the whole row (resize within the reserved capacity allocates nothing when the
  // budget reserved it; otherwise the vector grows as push_back would).
  const std::size_t row = x_.size();
  x_.resize(row + static_cast<std::size_t>(qss_.n_states()));
  qss_.states(time, x_.data() + row);
}

void Sampler::on_event(int, double time) {
  // Several requested times can coincide; each gets its row.
  while (next_ < requested_.size() && requested_[next_] <= time) {
    record(requested_[next_]);
    ++next_;
  }
  executor_.schedule(id_, 0, next_ < requested_.size() ? requested_[next_] : kNever);
}

void Sampler::after_event(Integrator&, EventKind kind, int, double time) {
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
  if (!plant) throw std::invalid_argument("Simulation: plant is null");
  const std::size_t limit = resolve_memory_budget(options_.memory_budget);
  budget_ = std::make_unique<RecordBudget>(limit);
  const std::size_t row = sizeof(double) * (1 + plant->n_states());
  const std::size_t requested = options_.sample_times.size();
  if (requested > 0) {
    // Known before the run: refuse it rather than start what cannot finish.
    const double need = static_cast<double>(requested) * static_cast<double>(row);
    if (need > static_cast<double>(limit)) {
      std::ostringstream msg;
      msg << "sample_times: " << requested << " samples of " << row << " bytes need " << format_bytes(need)
          << ", more than the memory budget of " << format_bytes(static_cast<double>(limit)) << " ("
          << (options_.memory_budget ? std::string("memory_budget") : memory_budget_origin())
          << "); ask for fewer samples or raise memory_budget";
      throw MemoryBudgetError(msg.str());
    }
    budget_->charge(requested * row, 0.0);
  }
  std::ostringstream advice;
  if (requested == 0) advice << "a sample of " << row << " bytes at every requantisation";
  if (options_.qss.log_events) advice << (requested == 0 ? " and " : "") << sizeof(EventRecord) << " bytes per logged event";
  advice << "; give sample_times" << (options_.qss.log_events ? " or log_events=False" : "")
         << ", larger quanta (dq_rel, dq_min) or a shorter t_end, or raise memory_budget (or "
         << kBudgetVariable << ")";
  budget_->set_advice(advice.str());
  options_.qss.log_budget = budget_.get();
  qss_ = make_integrator(options_.method, std::move(plant), executor_, x0, u0, options_.qss);
  time_events_.attach(executor_);
  sampler_ = std::make_unique<Sampler>(*qss_, executor_, options_.sample_times, options_.t_end, budget_.get());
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
