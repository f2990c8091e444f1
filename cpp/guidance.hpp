// Waypoint guidance (section 4.1 of the paper): supplies u_r, psi_r and z_r to the objectives,
// switching to the next waypoint inside an acceptance radius, with line-of-sight heading.
// A periodic executor component, so it runs inside the simulation, not around it.
#pragma once

#include <vector>

#include "controller.hpp"

namespace qsscontrol {

struct Waypoint {
  double x, y, z;  // north, east, down [m]
  double speed;    // surge speed reference on the leg towards this waypoint [m/s]
};

struct GuidanceConfig {
  std::vector<Waypoint> waypoints;
  double acceptance_radius = 5.0;  // [m], 3-D distance to the waypoint
  double lookahead = 20.0;         // line-of-sight look-ahead distance [m]
  double period = 0.5;             // reference update period [s]
};

// Where the references go: the objective term that holds each one.
struct GuidanceTargets {
  QuadraticObjective* speed = nullptr;    // term in u
  QuadraticObjective* heading = nullptr;  // term in psi
  QuadraticObjective* depth = nullptr;    // term in z
};

class Guidance : public Component {
 public:
  Guidance(Qss2& qss, Controller& controller, GuidanceTargets targets, GuidanceConfig config);
  void on_event(int slot, double time) override;

  int active_waypoint() const { return active_; }  // == waypoints.size() when all are reached
  const std::vector<double>& reached_times() const { return reached_times_; }
  const std::vector<double>& reached_distances() const { return reached_distances_; }

 private:
  void update(double time);
  Qss2& qss_;
  Controller& controller_;
  GuidanceTargets targets_;
  GuidanceConfig config_;
  int id_ = -1;
  int active_ = 0;
  double leg_start_x_ = 0.0, leg_start_y_ = 0.0;
  std::vector<double> reached_times_, reached_distances_;
};

}  // namespace qsscontrol
