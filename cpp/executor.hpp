// A discrete-event executor in the spirit of DEVS: components own event slots, schedule the
// next internal event of each slot, and the executor runs the earliest one.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <vector>

namespace qsscontrol {

inline constexpr double kNever = std::numeric_limits<double>::infinity();

enum class EventKind : int { Integrator = 0, Input, Time, Controller, Sample };
inline constexpr int kEventKinds = 5;
const char* event_kind_name(EventKind kind);

// A fixed set of slots with their next event times; the earliest is found in O(1) and a
// reschedule costs O(log n). Equal times resolve to the lowest slot index, so the event
// order depends only on the times, never on the order of updates.
class MinTree {
 public:
  explicit MinTree(int size = 0);
  void resize(int size);
  int size() const { return size_; }
  // Inline: the integrator calls it for every affected state of every event.
  void set(int slot, double time) {
    times_[slot] = time;
    for (int node = (leaves_ + slot) / 2; node >= 1; node /= 2) {
      const int left = winner_[2 * node], right = winner_[2 * node + 1];
      // '<=' keeps the left (lower) slot on ties.
      winner_[node] = times_[left] <= times_[right] ? left : right;
    }
  }
  double time(int slot) const { return times_[slot]; }
  int top() const { return winner_[1]; }
  double top_time() const { return times_[winner_[1]]; }

 private:
  int size_ = 0;
  int leaves_ = 1;              // a power of two >= size_
  std::vector<double> times_;   // per slot, padded with kNever
  std::vector<int> winner_;     // winner_[node]: slot of the earliest time below node
};

class Executor;

// Something that has events: it is told when one of its slots is due.
class Component {
 public:
  virtual ~Component() = default;
  virtual void on_event(int slot, double time) = 0;
};

class Executor {
 public:
  struct Counters {
    std::array<std::int64_t, kEventKinds> per_kind{};
    std::int64_t total() const;
  };

  // Registers a component with n_slots slots, all unscheduled; returns its id. Components
  // registered earlier win ties at equal times, then the lower slot.
  int attach(Component& component, EventKind kind, int n_slots);
  void schedule(int component, int slot, double time) {
    MinTree& tree = entries_[component].tree;
    tree.set(slot, time);
    tops_[component] = tree.top_time();
  }
  void cancel(int component, int slot) { schedule(component, slot, kNever); }

  double now() const { return now_; }
  void set_now(double time) { now_ = time; }
  double next_time() const;
  double next_time(int component) const { return entries_[component].tree.top_time(); }
  double scheduled_time(int component, int slot) const { return entries_[component].tree.time(slot); }

  // Runs the earliest event if it is due at or before t_end; returns false when none is.
  // Inline, so that a run's event loop has no call of its own per event.
  bool step(double t_end) {
    // Strict '<': the component attached first wins a tie.
    int due = -1;
    double earliest = kNever;
    const int count = static_cast<int>(tops_.size());
    for (int c = 0; c < count; ++c)
      if (tops_[c] < earliest) {
        earliest = tops_[c];
        due = c;
      }
    if (due < 0 || earliest > t_end) return false;
    Entry& entry = entries_[static_cast<std::size_t>(due)];
    now_ = earliest;
    ++counters_.per_kind[static_cast<int>(entry.kind)];
    entry.component->on_event(entry.tree.top(), earliest);
    return true;
  }
  const Counters& counters() const { return counters_; }

 private:
  struct Entry {
    Component* component;
    EventKind kind;
    MinTree tree;
  };
  std::vector<Entry> entries_;
  // Per component, its tree's top time: step() scans this short contiguous array instead of
  // following every entry's tree (kept equal to entries_[c].tree.top_time() by schedule()).
  std::vector<double> tops_;
  Counters counters_;
  double now_ = 0.0;
};

}  // namespace qsscontrol
