#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "executor.hpp"

using namespace qsscontrol;

TEST(MinTree, FindsTheEarliestAfterRandomReschedules) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> time(0.0, 10.0);
  for (int size : {1, 2, 3, 5, 12, 17, 64}) {
    MinTree tree(size);
    std::vector<double> times(size, kNever);
    for (int round = 0; round < 500; ++round) {
      const int slot = static_cast<int>(rng() % size);
      times[slot] = rng() % 7 == 0 ? kNever : time(rng);
      tree.set(slot, times[slot]);
      int best = 0;
      for (int i = 1; i < size; ++i)
        if (times[i] < times[best]) best = i;
      ASSERT_EQ(tree.top_time(), times[best]);
      ASSERT_EQ(tree.top(), best);  // ties go to the lowest slot, like this linear scan
    }
  }
}

TEST(MinTree, TiesResolveToTheLowestSlotWhateverTheUpdateOrder) {
  MinTree a(6), b(6);
  for (int s : {5, 2, 4}) a.set(s, 1.0);
  for (int s : {4, 2, 5}) b.set(s, 1.0);
  EXPECT_EQ(a.top(), 2);
  EXPECT_EQ(b.top(), 2);
}

namespace {
struct Recorder : Component {
  std::vector<std::pair<int, double>> seen;
  Executor* executor = nullptr;
  int id = -1;
  double period = 0.0;
  void on_event(int slot, double time) override {
    seen.emplace_back(slot, time);
    executor->schedule(id, slot, period > 0 ? time + period : kNever);
  }
};
}  // namespace

TEST(Executor, RunsEventsInTimeOrderWithDeterministicTiesAndCountsPerKind) {
  Executor executor;
  Recorder first, second;
  first.executor = second.executor = &executor;
  first.id = executor.attach(first, EventKind::Integrator, 3);
  second.id = executor.attach(second, EventKind::Time, 1);
  first.period = 1.0;
  executor.schedule(first.id, 2, 0.5);
  executor.schedule(first.id, 0, 0.5);
  executor.schedule(second.id, 0, 0.5);
  ASSERT_TRUE(executor.step(10.0));
  ASSERT_TRUE(executor.step(10.0));
  ASSERT_TRUE(executor.step(10.0));
  // Same time: the earlier-attached component first, lower slot first.
  ASSERT_EQ(first.seen.size(), 2u);
  EXPECT_EQ(first.seen[0].first, 0);
  EXPECT_EQ(first.seen[1].first, 2);
  ASSERT_EQ(second.seen.size(), 1u);
  EXPECT_EQ(executor.next_time(), 1.5);
  EXPECT_EQ(executor.next_time(first.id), 1.5);
  while (executor.step(3.0)) {
  }
  EXPECT_EQ(executor.counters().per_kind[static_cast<int>(EventKind::Integrator)], 6);
  EXPECT_EQ(executor.counters().per_kind[static_cast<int>(EventKind::Time)], 1);
  EXPECT_EQ(executor.counters().total(), 7);
  EXPECT_FALSE(executor.step(3.0));  // next events at 3.5 lie beyond t_end
  EXPECT_EQ(executor.now(), 2.5);
}
