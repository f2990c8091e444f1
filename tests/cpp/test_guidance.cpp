// The guidance geometry against hand-computed values: the path-tangential frame of a leg,
// the switching rule, and the ALOS law (Fossen 2023) with its crab-angle estimate.
#include <gtest/gtest.h>

#include <cmath>
#include <utility>

#include "guidance.hpp"

using namespace qsscontrol;

TEST(LegFrame, NorthboundLegGivesEastAsCrossTrack) {
  // Leg (0, 0) -> (100, 0): pi_h = 0, along-track is north, cross-track is east.
  const LegFrame leg = leg_frame(0, 0, 100, 0, 30, 4);
  EXPECT_DOUBLE_EQ(leg.path_angle, 0.0);
  EXPECT_DOUBLE_EQ(leg.length, 100.0);
  EXPECT_DOUBLE_EQ(leg.along_track, 30.0);
  EXPECT_DOUBLE_EQ(leg.cross_track, 4.0);  // starboard of a northbound leg is east
}

TEST(LegFrame, DiagonalLegByHand) {
  // Leg (10, 20) -> (40, 60): a 3-4-5 triangle, length 50, cos pi_h = 0.6, sin pi_h = 0.8.
  // Point (30, 20): relative (20, 0); along = 20 * 0.6 = 12, cross = -20 * 0.8 = -16.
  const LegFrame leg = leg_frame(10, 20, 40, 60, 30, 20);
  EXPECT_NEAR(leg.path_angle, std::atan2(4.0, 3.0), 1e-15);
  EXPECT_NEAR(leg.length, 50.0, 1e-13);
  EXPECT_NEAR(leg.along_track, 12.0, 1e-13);
  EXPECT_NEAR(leg.cross_track, -16.0, 1e-13);
  // The leg's end: along = length, cross = 0.
  const LegFrame end = leg_frame(10, 20, 40, 60, 40, 60);
  EXPECT_NEAR(end.along_track, 50.0, 1e-13);
  EXPECT_NEAR(end.cross_track, 0.0, 1e-13);
}

TEST(LegFrame, WestboundLegOfTheBox) {
  // The box's third leg (150, 150) -> (0, 150) points south (pi_h = pi); a vehicle at
  // (100, 147) is 50 m along it and 3 m east of it, which is port when heading south.
  const LegFrame leg = leg_frame(150, 150, 0, 150, 100, 147);
  EXPECT_NEAR(std::abs(leg.path_angle), M_PI, 1e-15);
  EXPECT_NEAR(leg.along_track, 50.0, 1e-12);
  EXPECT_NEAR(leg.cross_track, 3.0, 1e-12);
}

TEST(Switching, InsideTheCircleOrPastTheWaypoint) {
  const LegFrame leg = leg_frame(0, 0, 100, 0, 90, 3);  // 10 m to go, 3 m off
  const double distance = std::hypot(10.0, 3.0);         // 10.44 m (level)
  EXPECT_FALSE(waypoint_reached(leg, distance, 10.0));
  EXPECT_TRUE(waypoint_reached(leg, distance, 10.5));
  // Past the waypoint along the leg, however far off to the side: switch.
  const LegFrame past = leg_frame(0, 0, 100, 0, 100.5, 40);
  EXPECT_TRUE(waypoint_reached(past, std::hypot(0.5, 40.0), 10.0));
  const LegFrame short_of = leg_frame(0, 0, 100, 0, 99.5, 40);
  EXPECT_FALSE(waypoint_reached(short_of, std::hypot(0.5, 40.0), 10.0));
}

TEST(Alos, HeadingIsPathAngleMinusCrabMinusArctan) {
  AlosLaw law(20.0, 0.0);
  // On the leg: the path angle itself.
  EXPECT_DOUBLE_EQ(law.heading(0.3, 0.0), 0.3);
  // y_e = Delta: 45 deg towards the leg (to port for a vehicle to starboard).
  EXPECT_NEAR(law.heading(0.0, 20.0), -M_PI / 4, 1e-15);
  EXPECT_NEAR(law.heading(M_PI / 2, -20.0), 3 * M_PI / 4, 1e-15);
  law.set_crab_estimate(0.1);
  EXPECT_NEAR(law.heading(1.0, 0.0), 0.9, 1e-15);
  // Without adaptation gain the estimate stays put.
  law.update(5.0, 1.0);
  EXPECT_DOUBLE_EQ(law.crab_estimate(), 0.1);
}

TEST(Alos, OneUpdateByHand) {
  // gamma = 0.01, Delta = 3, y_e = 4, dt = 0.5: beta_hat += 0.5 * 0.01 * 3 * 4 / 5 = 0.012.
  AlosLaw law(3.0, 0.01);
  law.update(4.0, 0.5);
  EXPECT_NEAR(law.crab_estimate(), 0.012, 1e-17);
  law.update(-4.0, 0.5);
  EXPECT_NEAR(law.crab_estimate(), 0.0, 1e-17);
}

TEST(Alos, EstimatesAConstantCrabAngleOnAStraightLeg) {
  // A point that holds the commanded heading exactly and is set off it by a constant crab
  // angle beta (a current across the leg): the course is psi + beta. On the leg's fixed
  // point y_e = 0 the heading must be pi_h - beta, so ALOS's estimate converges to beta and
  // the cross-track error to zero, while plain LOS keeps a standing offset of
  // y_e = Delta tan(beta) (course along the leg needs atan(y_e / Delta) = beta).
  const double U = 1.5, beta = 0.05, Delta = 20.0, dt = 0.5, pi_h = 0.4;
  const auto fly = [&](double gain, double seconds) {
    AlosLaw law(Delta, gain);
    double x = 0.0, y = 0.0;
    for (int k = 0; k < static_cast<int>(seconds / dt); ++k) {
      const LegFrame leg = leg_frame(0, 0, 1e6 * std::cos(pi_h), 1e6 * std::sin(pi_h), x, y);
      const double psi = law.heading(leg.path_angle, leg.cross_track);
      law.update(leg.cross_track, dt);
      x += dt * U * std::cos(psi + beta);
      y += dt * U * std::sin(psi + beta);
    }
    return std::make_pair(law.crab_estimate(), leg_frame(0, 0, std::cos(pi_h), std::sin(pi_h), x, y).cross_track);
  };
  const auto [crab, cross_track] = fly(0.002, 4000.0);
  EXPECT_NEAR(crab, beta, 1e-6);
  EXPECT_NEAR(cross_track, 0.0, 1e-4);
  const auto [no_crab, offset] = fly(0.0, 4000.0);
  EXPECT_DOUBLE_EQ(no_crab, 0.0);
  EXPECT_NEAR(offset, Delta * std::tan(beta), 1e-6);
}
