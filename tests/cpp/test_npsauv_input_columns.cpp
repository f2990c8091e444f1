// NpsAuv::derivatives_tangents_and_input_columns, the integrator event's lane-compressed pass,
// against the pass QSS2 made before it existed: derivatives_and_tangents with the seeds
// [e_k, e_u0 .. e_u5, zdot] in one eight-lane pass; then a prefetching QSS2 run with the
// capability offered and hidden. Equality is bitwise (memcmp, so signed zeros count): the
// simulation's results must not change by a single bit.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <functional>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "plants/npsauv.hpp"
#include "counting_plant.hpp"
#include "simulation.hpp"

namespace {

using qsscontrol::NpsAuv;

constexpr int kN = NpsAuv::kStates;
constexpr int kM = NpsAuv::kInputs;
constexpr int kZ = kN + kM;

using qsscontrol::testing::same_bits;

struct Point {
  double x[kN];
  double u[kM];
};

// Across the envelope and beyond the planes' and the shaft's limits: planes inside, exactly at
// and over +-20 deg, shaft speed forward, reversed (with u large enough for a real thrust
// factor) and over 1500 rpm; some points with v = w = 0 (no cross-flow drag).
Point random_point(std::mt19937_64& rng, int index) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const double lim = NpsAuv::kPlaneLimit;
  Point pt{};
  double* x = pt.x;
  x[NpsAuv::kU] = 1.2 + 0.8 * unit(rng);
  x[NpsAuv::kV] = 0.3 * unit(rng);
  x[NpsAuv::kW] = 0.3 * unit(rng);
  x[NpsAuv::kP] = 0.2 * unit(rng);
  x[NpsAuv::kQ] = 0.2 * unit(rng);
  x[NpsAuv::kR] = 0.2 * unit(rng);
  x[NpsAuv::kX] = 100.0 * unit(rng);
  x[NpsAuv::kY] = 100.0 * unit(rng);
  x[NpsAuv::kZ] = 50.0 + 50.0 * unit(rng);
  x[NpsAuv::kPhi] = NpsAuv::kSafeRoll * unit(rng);
  x[NpsAuv::kTheta] = NpsAuv::kSafePitch * unit(rng);
  x[NpsAuv::kPsi] = 3.14 * unit(rng);
  if (index % 7 == 3) x[NpsAuv::kV] = x[NpsAuv::kW] = 0.0;
  for (int i = 0; i < 5; ++i) {
    switch ((index + i) % 5) {
      case 0: pt.u[i] = lim; break;                       // at the limit: still authority
      case 1: pt.u[i] = -1.4 * lim * std::abs(unit(rng)) - 0.01; break;  // possibly clipped
      case 2: pt.u[i] = 1.6 * lim * unit(rng); break;
      case 3: pt.u[i] = -lim; break;
      default: pt.u[i] = 0.5 * lim * unit(rng); break;
    }
  }
  switch (index % 4) {
    case 0: pt.u[NpsAuv::kShaftSpeed] = 750.0 + 700.0 * unit(rng); break;
    case 1: pt.u[NpsAuv::kShaftSpeed] = -1500.0 + 1300.0 * std::abs(unit(rng)); break;  // reverse
    case 2: pt.u[NpsAuv::kShaftSpeed] = 2000.0; break;                                  // clipped
    default: pt.u[NpsAuv::kShaftSpeed] = -1800.0; break;                                // clipped, reverse
  }
  // Reversed at up to 1500 rpm, the thrust factor is real for eta >= -2.98, u >= 0.64 m/s
  // (relative to the water, in the tests' currents up to 0.2 m/s).
  if (pt.u[NpsAuv::kShaftSpeed] < 0.0) x[NpsAuv::kU] = 1.5 + 0.4 * unit(rng);
  return pt;
}

void expect_input_columns_pass_is_the_wide_pass(const NpsAuv& auv, const std::string& label) {
  std::mt19937_64 rng(20261217);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  int compared = 0;
  for (int index = 0; index < 400; ++index) {
    const Point pt = random_point(rng, index);
    const int k = index % kN;
    // zdot: a general direction; every fifth one leaves v, w, q, r still (the cross-flow is
    // then constant along every lane and takes its plain-double path).
    double zdot[kZ];
    for (double& s : zdot) s = unit(rng);
    if (index % 5 == 4) zdot[NpsAuv::kV] = zdot[NpsAuv::kW] = zdot[NpsAuv::kQ] = zdot[NpsAuv::kR] = 0.0;
    for (int count = 0; count <= NpsAuv::kInputColumnsPassSeeds; ++count) {
      // The new pass's seeds: e_k, then zdot.
      double seeds[2 * kZ] = {};
      double* first = seeds;
      // With one seed: the state column (an integrator event) or zdot (an input event).
      const bool zdot_only = count == 1 && index % 2 == 1;
      if (count == 1 && zdot_only) {
        std::memcpy(seeds, zdot, sizeof zdot);
      } else if (count == 1) {
        first[k] = 1.0;
      } else if (count == 2) {
        first[k] = 1.0;
        std::memcpy(seeds + kZ, zdot, sizeof zdot);
      }
      // The wide pass as QSS2 built it: the changed column, the six inputs, zdot last (QSS2
      // put the changed inputs first; the lanes do not see their order).
      const int wide = count + kM;
      double wide_seeds[8 * kZ] = {};
      int lane = 0;
      if (count >= 1 && !zdot_only) wide_seeds[lane++ * kZ + k] = 1.0;
      for (int c = 0; c < kM; ++c) wide_seeds[lane++ * kZ + kN + c] = 1.0;
      if (count == 2 || zdot_only) std::memcpy(wide_seeds + lane++ * kZ, zdot, sizeof zdot);
      // Where the wide pass has each of the new pass's tangents.
      const int input_lane = count >= 1 && !zdot_only ? 1 : 0;
      const int seed_lane[2] = {zdot_only ? kM : 0, 7};
      ASSERT_EQ(lane, wide);

      double f_wide[kN], t_wide[8 * kN];
      auv.derivatives_and_tangents(pt.x, pt.u, wide, wide_seeds, f_wide, t_wide);
      double f[kN], t[2 * kN], b[kN * kM];
      auv.derivatives_tangents_and_input_columns(pt.x, pt.u, count, seeds, f, t, b);

      const std::string where = label + " point " + std::to_string(index) + " count " + std::to_string(count);
      for (int i = 0; i < kN; ++i) {
        ASSERT_TRUE(same_bits(f[i], f_wide[i])) << where << " f[" << i << "] " << f[i] << " vs " << f_wide[i];
        for (int c = 0; c < kM; ++c) {
          const double expected = t_wide[(input_lane + c) * kN + i];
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
  EXPECT_EQ(compared, 400 * (NpsAuv::kInputColumnsPassSeeds + 1));
}

TEST(NpsAuvInputColumns, BitForBitTheEightLanePassWithoutCurrent) {
  expect_input_columns_pass_is_the_wide_pass(NpsAuv(NpsAuv::Variant::Toolbox), "toolbox");
  expect_input_columns_pass_is_the_wide_pass(NpsAuv(NpsAuv::Variant::CorrectedCrossFlow), "corrected");
}

TEST(NpsAuvInputColumns, BitForBitTheEightLanePassInACurrent) {
  expect_input_columns_pass_is_the_wide_pass(NpsAuv(NpsAuv::Variant::Toolbox, 0.2, 1.0, 0.05), "toolbox, current");
  expect_input_columns_pass_is_the_wide_pass(NpsAuv(NpsAuv::Variant::CorrectedCrossFlow, 0.15, -2.0, 0.0),
                                             "corrected, current");
}

TEST(NpsAuvInputColumns, SaturatedInputsGiveZeroColumns) {
  // Over the limits the clip is constant: those columns are exactly zero, as in the wide pass.
  const NpsAuv auv;
  double x[kN] = {1.1, 0.05, -0.04, 0.01, 0.02, -0.01, 0, 0, 30, 0.02, 0.1, 0.3};
  const double lim = NpsAuv::kPlaneLimit;
  const double u[kM] = {1.5 * lim, -1.5 * lim, 0.1, 1.2 * lim, -2 * lim, 2000.0};
  double seeds[2 * kZ] = {}, f[kN], t[2 * kN], b[kN * kM];
  auv.derivatives_tangents_and_input_columns(x, u, 0, seeds, f, t, b);
  for (int c : {0, 1, 3, 4, 5})
    for (int i = 0; i < kN; ++i) EXPECT_EQ(b[c * kN + i], 0.0) << "input " << c << " row " << i;
  double nonzero = 0.0;
  for (int i = 0; i < 6; ++i) nonzero += std::abs(b[2 * kN + i]);
  EXPECT_GT(nonzero, 0.0);  // delta_b inside its limits keeps its authority
}

TEST(NpsAuvInputColumns, CountOutsideTheOfferedSeedsIsRejected) {
  const NpsAuv auv;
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

// The NPS AUV's prefetching run (counting_plant.hpp): the shaft reversed for a while.
PassRun prefetching_run(bool offer, const NpsAuv& auv) {
  qsscontrol::testing::PrefetchingSetup setup;
  setup.x0 = Vector::Zero(kN);
  setup.u0 = Vector::Zero(kM);
  setup.x0[NpsAuv::kU] = 1.5;
  setup.x0[NpsAuv::kV] = 0.02;
  setup.x0[NpsAuv::kW] = -0.03;
  setup.x0[NpsAuv::kZ] = 20.0;
  setup.u0[NpsAuv::kShaftSpeed] = NpsAuv::trim_rpm(1.5);
  setup.dq_min = NpsAuv::default_dq_min(1e-3);
  setup.change_every = 3;
  setup.shaft = NpsAuv::kShaftSpeed;
  setup.plane_limit = NpsAuv::kPlaneLimit;
  setup.shaft_value = [](int e, const std::function<double()>& draw) {
    return e > 100 && e < 120 ? -300.0 : 600.0 + 600.0 * draw();
  };
  return qsscontrol::testing::prefetching_run(offer, auv, setup);
}

void expect_same_run(const NpsAuv& auv) {
  qsscontrol::testing::expect_same_pass_run(prefetching_run(false, auv), prefetching_run(true, auv));
}

TEST(NpsAuvInputColumns, PrefetchingIntegratorGivesTheSameRunBitForBit) {
  expect_same_run(NpsAuv());
  expect_same_run(NpsAuv(NpsAuv::Variant::Toolbox, 0.2, 0.7, 0.0));
}

}  // namespace
