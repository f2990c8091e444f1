// A plant wrapper for the tests of the integrator event's input-column pass: it forwards to a
// plant P, offers or hides P's input-column pass, and counts the plant passes of either kind,
// so that one run with the capability and one without can be compared bit for bit.
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "plant.hpp"
#include "simulation.hpp"

namespace qsscontrol::testing {

template <class P>
class CountingPlant : public Plant {
 public:
  CountingPlant(bool offer, const P& plant) : offer_(offer), plant_(plant) {}
  int n_states() const override { return plant_.n_states(); }
  int n_inputs() const override { return plant_.n_inputs(); }
  std::string name() const override { return "Counting" + plant_.name(); }
  bool is_angle(int state) const override { return plant_.is_angle(state); }
  void derivatives(const double* x, const double* u, double* xdot) const override { plant_.derivatives(x, u, xdot); }
  bool has_jacobian() const override { return true; }
  void jacobian_column(const double* x, const double* u, int k, double* column) const override {
    plant_.jacobian_column(x, u, k, column);
  }
  void directional_derivative(const double* x, const double* u, const double* dx, const double* du,
                              double* out) const override {
    plant_.directional_derivative(x, u, dx, du, out);
  }
  void derivatives_and_tangents(const double* x, const double* u, int count, const double* seeds, double* xdot,
                                double* tangents) const override {
    ++wide_passes;
    plant_.derivatives_and_tangents(x, u, count, seeds, xdot, tangents);
  }
  int input_columns_pass_seeds() const override { return offer_ ? plant_.input_columns_pass_seeds() : 0; }
  void derivatives_tangents_and_input_columns(const double* x, const double* u, int count, const double* seeds,
                                              double* xdot, double* tangents, double* input_columns) const override {
    ++input_column_passes;
    plant_.derivatives_tangents_and_input_columns(x, u, count, seeds, xdot, tangents, input_columns);
  }
  DependencyPattern dependency_pattern() const override { return plant_.dependency_pattern(); }

  mutable long wide_passes = 0, input_column_passes = 0;

 private:
  bool offer_;
  P plant_;
};

inline bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// What a run with the pass offered or hidden is compared by.
struct PassRun {
  std::vector<double> times, values;
  std::int64_t f_evaluations = 0;
  long wide_passes = 0, input_column_passes = 0;
};

template <class P>
PassRun collect(Simulation& sim, const CountingPlant<P>& plant) {
  PassRun run;
  run.times = sim.sampler().times();
  run.values = sim.sampler().values();
  run.f_evaluations = sim.qss().f_evaluations();
  run.wide_passes = plant.wide_passes;
  run.input_column_passes = plant.input_column_passes;
  return run;
}

// The run with the pass (after) against the one without (before): the same samples bit for bit,
// one plant pass and one evaluation either way, and the integrator events on the new pass.
inline void expect_same_pass_run(const PassRun& before, const PassRun& after) {
  EXPECT_EQ(before.input_column_passes, 0);
  EXPECT_GT(after.input_column_passes, 1000);
  EXPECT_EQ(after.f_evaluations, before.f_evaluations);
  EXPECT_EQ(after.wide_passes + after.input_column_passes, before.wide_passes);
  ASSERT_EQ(after.times.size(), before.times.size());
  ASSERT_EQ(after.values.size(), before.values.size());
  EXPECT_EQ(std::memcmp(after.times.data(), before.times.data(), sizeof(double) * before.times.size()), 0);
  for (std::size_t i = 0; i < before.values.size(); ++i)
    ASSERT_TRUE(same_bits(after.values[i], before.values[i])) << "sample value " << i;
}

}  // namespace qsscontrol::testing
