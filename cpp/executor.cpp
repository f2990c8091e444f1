#include "executor.hpp"

namespace qsscontrol {

const char* event_kind_name(EventKind kind) {
  switch (kind) {
    case EventKind::Integrator: return "integrator";
    case EventKind::Input: return "input";
    case EventKind::Time: return "time";
    case EventKind::Controller: return "controller";
    case EventKind::Sample: return "sample";
  }
  return "unknown";
}

MinTree::MinTree(int size) { resize(size); }

void MinTree::resize(int size) {
  size_ = size;
  leaves_ = 1;
  while (leaves_ < size_) leaves_ *= 2;
  times_.assign(leaves_, kNever);
  winner_.assign(2 * leaves_, 0);
  for (int leaf = 0; leaf < leaves_; ++leaf) winner_[leaves_ + leaf] = leaf;
  for (int node = leaves_ - 1; node >= 1; --node) winner_[node] = winner_[2 * node];
}

std::int64_t Executor::Counters::total() const {
  std::int64_t sum = 0;
  for (auto count : per_kind) sum += count;
  return sum;
}

int Executor::attach(Component& component, EventKind kind, int n_slots) {
  entries_.push_back(Entry{&component, kind, MinTree(n_slots)});
  tops_.push_back(kNever);
  return static_cast<int>(entries_.size()) - 1;
}

double Executor::next_time() const {
  double earliest = kNever;
  for (const double t : tops_) earliest = std::min(earliest, t);
  return earliest;
}

}  // namespace qsscontrol
