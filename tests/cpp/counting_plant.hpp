// A plant wrapper for the tests of the integrator event's input-column pass: it forwards to a
// plant P, offers or hides P's input-column pass, and counts the plant passes of either kind,
// so that one run with the capability and one without can be compared bit for bit.
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <functional>
#include <memory>
#include <random>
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

// The vehicle's part of prefetching_run: its start, its quanta and how its inputs move.
struct PrefetchingSetup {
  Vector x0, u0, dq_min;
  int change_every = 3;      // input c changes at the events e with (e + c) % change_every == 0
  int shaft = -1;            // the propeller input
  double plane_limit = 0.0;  // the planes are set within +-1.3 plane_limit (some past the clip)
  // The propeller's value at event e; draw() gives the next uniform number in [-1, 1).
  std::function<double(int e, const std::function<double()>& draw)> shaft_value;
};

// 60 s of a turning, diving run with the input columns prefetched, as the controller does:
// input events every 0.25 s set values and ramps on a few inputs (some past the planes' limits,
// the propeller as the setup moves it), a few of them at the same instant.
template <class P>
PassRun prefetching_run(bool offer, const P& vehicle, const PrefetchingSetup& setup) {
  auto plant = std::make_shared<CountingPlant<P>>(offer, vehicle);
  const int n = plant->n_states(), m = plant->n_inputs();
  SimulationOptions options;
  options.t_end = 60.0;
  options.qss.dq_rel = Vector::Constant(n, 1e-3);
  options.qss.dq_min = setup.dq_min;
  for (int s = 1; s <= 120; ++s) options.sample_times.push_back(0.5 * s);
  Simulation sim(plant, setup.x0, setup.u0, options);
  sim.qss().prefetch_input_columns(true);
  std::mt19937_64 rng(15);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const std::function<double()> draw = [&] { return unit(rng); };
  for (int e = 1; e < 240; ++e) {
    std::vector<int> inputs;
    std::vector<double> values, slopes;
    for (int c = 0; c < m; ++c) {
      if ((e + c) % setup.change_every != 0) continue;
      inputs.push_back(c);
      if (c == setup.shaft) {
        values.push_back(setup.shaft_value(e, draw));
        slopes.push_back(50.0 * unit(rng));
      } else {
        values.push_back(1.3 * setup.plane_limit * unit(rng));
        slopes.push_back(0.3 * unit(rng));
      }
    }
    sim.time_events().add(0.25 * e, [&sim, inputs, values, slopes](double t) {
      sim.qss().set_inputs(t, inputs, values.data(), slopes.data());
    });
  }
  sim.run();
  return collect(sim, *plant);
}

}  // namespace qsscontrol::testing
