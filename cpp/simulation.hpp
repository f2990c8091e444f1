// One QSS run: an executor, the integrator of the chosen method (QSS2 unless told otherwise),
// time events and output sampling, wired together.
#pragma once

#include <functional>
#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "executor.hpp"
#include "qss/methods.hpp"
#include "record_budget.hpp"

namespace qsscontrol {

// Physical memory of the machine in bytes (0 when the system does not say).
std::size_t physical_memory();
// The memory budget of a run when none is given: the environment variable
// QSSCONTROL_MEMORY_BUDGET (bytes, or with a suffix k, M, G, T: powers of 1000; Ki, Mi, Gi, Ti:
// of 1024), otherwise a quarter of the physical memory (4 GB if that is unknown).
std::size_t default_memory_budget();
// Where default_memory_budget() comes from, for messages: "QSSCONTROL_MEMORY_BUDGET" or
// "a quarter of the physical memory".
std::string memory_budget_origin();
// `budget` if not 0, else default_memory_budget().
std::size_t resolve_memory_budget(std::size_t budget);

struct SimulationOptions {
  double t_end = 1.0;
  // A registered method name (qss/methods.hpp).
  std::string method = kDefaultQssMethod;
  QssOptions qss;
  // Sample the state at these times (sorted, within [0, t_end]); when empty, sample at t = 0,
  // after every requantisation and at t_end.
  std::vector<double> sample_times;
  // Bytes the samples and the event log may take; 0: default_memory_budget(). Requested
  // sample_times beyond it are refused before the run starts; a record that outgrows it
  // (samples at every requantisation, the event log) stops the run with MemoryBudgetError.
  std::size_t memory_budget = 0;
};

// Actions at given times (reference switches, faults, input schedules), one executor slot.
class TimeEvents : public Component {
 public:
  using Action = std::function<void(double time)>;
  void attach(Executor& executor);
  // Ties run in the order they were added.
  void add(double time, Action action);
  void on_event(int slot, double time) override;

 private:
  void schedule_next();
  struct Entry {
    double time;
    std::size_t order;
    Action action;
  };
  std::vector<Entry> pending_;  // a heap ordered by (time, order)
  Executor* executor_ = nullptr;
  int id_ = -1;
  std::size_t added_ = 0;
};

// Records the integrator's exact state trajectory at the requested times.
class Sampler : public Component, public IntegratorObserver {
 public:
  Sampler(Integrator& qss, Executor& executor, std::vector<double> times, double t_end,
          RecordBudget* budget = nullptr);
  void on_event(int slot, double time) override;
  void after_event(Integrator& qss, EventKind kind, int index, double time) override;
  void finish(double t_end);
  const std::vector<double>& times() const { return t_; }
  const std::vector<double>& values() const { return x_; }  // row-major (len(t), n)
  // Move the samples out (no copy); the sampler is empty afterwards.
  std::vector<double> take_times() { return std::move(t_); }
  std::vector<double> take_values() { return std::move(x_); }
  std::size_t bytes_per_sample() const { return sizeof(double) * (1 + qss_.n_states()); }

 private:
  void record(double time);
  Integrator& qss_;
  Executor& executor_;
  int id_ = -1;
  std::vector<double> requested_;
  std::size_t next_ = 0;
  bool every_event_ = false;
  RecordBudget* budget_ = nullptr;
  std::vector<double> t_, x_;
};

class Simulation {
 public:
  Simulation(std::shared_ptr<const Plant> plant, const Vector& x0, const Vector& u0,
             SimulationOptions options);
  Simulation(const Simulation&) = delete;
  Simulation& operator=(const Simulation&) = delete;

  Integrator& qss() { return *qss_; }
  Executor& executor() { return executor_; }
  TimeEvents& time_events() { return time_events_; }
  // Runs to t_end. `poll`, when given, is called every kPollEvents events (the Python
  // bindings check for Ctrl-C there) and may throw to stop the run.
  void run(const std::function<void()>& poll = {});
  static constexpr std::int64_t kPollEvents = 1 << 16;

  const Sampler& sampler() const { return *sampler_; }
  Sampler& sampler() { return *sampler_; }
  const RecordBudget& record_budget() const { return *budget_; }
  double wall_time() const { return wall_time_; }
  double t_end() const { return options_.t_end; }

 private:
  SimulationOptions options_;
  std::unique_ptr<RecordBudget> budget_;  // before qss_ and sampler_, which hold a pointer to it
  Executor executor_;
  std::unique_ptr<Integrator> qss_;
  TimeEvents time_events_;
  std::unique_ptr<Sampler> sampler_;
  double wall_time_ = 0.0;
};

}  // namespace qsscontrol
