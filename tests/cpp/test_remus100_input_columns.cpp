// Remus100::derivatives_tangents_and_input_columns, the integrator event's lane-compressed pass,
// against the passes QSS2 made before it existed: derivatives_and_tangents with the seeds
// [e_k, the three input unit vectors (in any order), zdot] in one pass (width 8 with both
// seeds, width 4 with one); then a prefetching QSS2 run with the capability offered and hidden.
// Equality is bitwise (memcmp, so signed zeros count): the simulation's results must not change
// by a single bit.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <functional>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "plants/remus100.hpp"
#include "counting_plant.hpp"
#include "simulation.hpp"

namespace {

using qsscontrol::Remus100;

constexpr int kN = Remus100::kStates;
constexpr int kM = Remus100::kInputs;
constexpr int kZ = kN + kM;

using qsscontrol::testing::same_bits;

struct Point {
  double x[kN];
  double u[kM];
};

// Across the envelope and beyond the fins' and the shaft's limits: fins inside, exactly at and
// over +-20 deg, the propeller forward, at 0, reversed and over 1525 rpm; low speeds (down to
// 0.02 m/s, where the surge fade and the cross-flow table's ends matter), and points with
// v = w = 0 (the cross-flow coefficient's constant end) or w = 0.
Point random_point(std::mt19937_64& rng, int index) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const double lim = Remus100::kPlaneLimit;
  Point pt{};
  double* x = pt.x;
  x[Remus100::kU] = index % 6 == 5 ? 0.02 + 0.2 * std::abs(unit(rng)) : 1.4 + 1.1 * unit(rng);
  x[Remus100::kV] = 0.3 * unit(rng);
  x[Remus100::kW] = 0.3 * unit(rng);
  x[Remus100::kP] = 0.2 * unit(rng);
  x[Remus100::kQ] = 0.2 * unit(rng);
  x[Remus100::kR] = 0.2 * unit(rng);
  x[Remus100::kX] = 100.0 * unit(rng);
  x[Remus100::kY] = 100.0 * unit(rng);
  x[Remus100::kZ] = 50.0 + 50.0 * unit(rng);
  x[Remus100::kPhi] = Remus100::kSafeRoll * unit(rng);
  x[Remus100::kTheta] = Remus100::kSafePitch * unit(rng);
  x[Remus100::kPsi] = 3.14 * unit(rng);
  if (index % 7 == 3) x[Remus100::kV] = x[Remus100::kW] = 0.0;
  if (index % 11 == 4) x[Remus100::kW] = 0.0;
  for (int i = 0; i < 2; ++i) {
    switch ((index + i) % 5) {
      case 0: pt.u[i] = lim; break;  // at the limit: still authority
      case 1: pt.u[i] = -1.4 * lim * std::abs(unit(rng)) - 0.01; break;  // possibly clipped
      case 2: pt.u[i] = 1.6 * lim * unit(rng); break;
      case 3: pt.u[i] = -lim; break;
      default: pt.u[i] = 0.5 * lim * unit(rng); break;
    }
  }
  switch (index % 5) {
    case 0: pt.u[Remus100::kShaftSpeed] = 760.0 + 760.0 * unit(rng); break;
    case 1: pt.u[Remus100::kShaftSpeed] = -1500.0 * std::abs(unit(rng)); break;  // reversed
    case 2: pt.u[Remus100::kShaftSpeed] = 2000.0; break;                         // clipped
    case 3: pt.u[Remus100::kShaftSpeed] = 0.0; break;
    default: pt.u[Remus100::kShaftSpeed] = -1800.0; break;  // clipped, reversed
  }
  return pt;
}

void expect_input_columns_pass_is_the_wide_pass(const Remus100& auv, const std::string& label) {
  std::mt19937_64 rng(20261217);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  int compared = 0;
  for (int index = 0; index < 600; ++index) {
    const Point pt = random_point(rng, index);
    const int k = index % kN;
    // zdot: a general direction; every fifth one leaves v, w, q, r still.
    double zdot[kZ];
    for (double& s : zdot) s = unit(rng);
    if (index % 5 == 4) zdot[Remus100::kV] = zdot[Remus100::kW] = zdot[Remus100::kQ] = zdot[Remus100::kR] = 0.0;
    for (int count = 0; count <= Remus100::kInputColumnsPassSeeds; ++count) {
      // The new pass's seeds: e_k, then zdot.
      double seeds[2 * kZ] = {};
      // With one seed: the state column or zdot (an input event).
      const bool zdot_only = count == 1 && index % 2 == 1;
      if (count == 1 && zdot_only) {
        std::memcpy(seeds, zdot, sizeof zdot);
      } else if (count >= 1) {
        seeds[k] = 1.0;
        if (count == 2) std::memcpy(seeds + kZ, zdot, sizeof zdot);
      }
      // The wide pass as QSS2 built it: the changed column, the three inputs (the changed ones
      // first, so in any order: rotated here), zdot last.
      const int wide = count + kM;
      double wide_seeds[8 * kZ] = {};
      int lane = 0;
      if (count >= 1 && !zdot_only) wide_seeds[lane++ * kZ + k] = 1.0;
      int input_lane[kM];
      for (int r = 0; r < kM; ++r) {
        const int c = (r + index) % kM;
        input_lane[c] = lane;
        wide_seeds[lane++ * kZ + kN + c] = 1.0;
      }
      if (count == 2 || zdot_only) std::memcpy(wide_seeds + lane++ * kZ, zdot, sizeof zdot);
      const int seed_lane[2] = {zdot_only ? kM : 0, kM + 1};
      ASSERT_EQ(lane, wide);

      double f_wide[kN], t_wide[8 * kN];
      auv.derivatives_and_tangents(pt.x, pt.u, wide, wide_seeds, f_wide, t_wide);
      double f[kN], t[2 * kN], b[kN * kM];
      auv.derivatives_tangents_and_input_columns(pt.x, pt.u, count, seeds, f, t, b);

      const std::string where = label + " point " + std::to_string(index) + " count " + std::to_string(count);
      for (int i = 0; i < kN; ++i) {
        ASSERT_TRUE(same_bits(f[i], f_wide[i])) << where << " f[" << i << "] " << f[i] << " vs " << f_wide[i];
        for (int c = 0; c < kM; ++c) {
          const double expected = t_wide[input_lane[c] * kN + i];
          ASSERT_TRUE(same_bits(b[c * kN + i], expected))
              << where << " input column " << c << " row " << i << ": " << b[c * kN + i] << " vs " << expected;
        }
        if (count >= 1) {
          const double expected = t_wide[seed_lane[0] * kN + i];
          ASSERT_TRUE(same_bits(t[i], expected)) << where << " first seed, row " << i << ": " << t[i] << " vs "
                                                 << expected;
        }
        if (count == 2) {
          ASSERT_TRUE(same_bits(t[kN + i], t_wide[seed_lane[1] * kN + i]))
              << where << " zdot tangent row " << i << ": " << t[kN + i] << " vs " << t_wide[seed_lane[1] * kN + i];
        }
      }
      ++compared;
    }
  }
  EXPECT_EQ(compared, 600 * (Remus100::kInputColumnsPassSeeds + 1));
}

TEST(Remus100InputColumns, BitForBitTheWidePassWithoutCurrent) {
  expect_input_columns_pass_is_the_wide_pass(Remus100(), "no current");
}

TEST(Remus100InputColumns, BitForBitTheWidePassInACurrent) {
  expect_input_columns_pass_is_the_wide_pass(Remus100(0.5, 0.5236, 0.0), "current");
  expect_input_columns_pass_is_the_wide_pass(Remus100(0.2, -2.0, 0.05), "current with w_c");
}

TEST(Remus100InputColumns, SaturatedInputsGiveZeroColumns) {
  // Over the limits the clip is constant: those columns are exactly zero, as in the wide pass.
  const Remus100 auv;
  double x[kN] = {1.1, 0.05, -0.04, 0.01, 0.02, -0.01, 0, 0, 30, 0.02, 0.1, 0.3};
  const double lim = Remus100::kPlaneLimit;
  const double u[kM] = {1.5 * lim, 0.1, 2000.0};
  double seeds[2 * kZ] = {}, f[kN], t[2 * kN], b[kN * kM];
  auv.derivatives_tangents_and_input_columns(x, u, 0, seeds, f, t, b);
  for (int c : {0, 2})
    for (int i = 0; i < kN; ++i) EXPECT_EQ(b[c * kN + i], 0.0) << "input " << c << " row " << i;
  double nonzero = 0.0;
  for (int i = 0; i < 6; ++i) nonzero += std::abs(b[1 * kN + i]);
  EXPECT_GT(nonzero, 0.0);  // delta_s inside its limits keeps its authority
}

TEST(Remus100InputColumns, CountOutsideTheOfferedSeedsIsRejected) {
  const Remus100 auv;
  EXPECT_EQ(auv.input_columns_pass_seeds(), 2);
  double x[kN] = {1.1}, u[kM] = {}, seeds[3 * kZ] = {}, f[kN], t[3 * kN], b[kN * kM];
  EXPECT_THROW(auv.derivatives_tangents_and_input_columns(x, u, 3, seeds, f, t, b), std::out_of_range);
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// In the integrator: the same run with and without the capability, bit for bit.

namespace {

using qsscontrol::Vector;

using qsscontrol::testing::PassRun;

// REMUS 100's prefetching run (counting_plant.hpp): the propeller stopped and reversed for a
// while, every other input changing at each event.
PassRun prefetching_run(bool offer, const Remus100& auv) {
  qsscontrol::testing::PrefetchingSetup setup;
  Vector scales(kN);
  scales << 1, 1, 1, 0.1, 0.1, 0.1, 10, 10, 10, 1, 1, 1;
  setup.x0 = Vector::Zero(kN);
  setup.u0 = Vector::Zero(kM);
  setup.x0[Remus100::kU] = 1.5;
  setup.x0[Remus100::kV] = 0.02;
  setup.x0[Remus100::kW] = -0.03;
  setup.x0[Remus100::kZ] = 20.0;
  setup.u0[Remus100::kShaftSpeed] = auv.trim_rpm(1.5);
  setup.dq_min = 1e-6 * scales;
  setup.change_every = 2;
  setup.shaft = Remus100::kShaftSpeed;
  setup.plane_limit = Remus100::kPlaneLimit;
  setup.shaft_value = [](int e, const std::function<double()>& draw) {
    return e > 100 && e < 110 ? -300.0 : (e >= 110 && e < 114 ? 0.0 : 900.0 + 500.0 * draw());
  };
  return qsscontrol::testing::prefetching_run(offer, auv, setup);
}

void expect_same_run(const Remus100& auv) {
  qsscontrol::testing::expect_same_pass_run(prefetching_run(false, auv), prefetching_run(true, auv));
}

TEST(Remus100InputColumns, PrefetchingIntegratorGivesTheSameRunBitForBit) {
  expect_same_run(Remus100());
  expect_same_run(Remus100(0.5, 0.5236, 0.0));
}

}  // namespace
