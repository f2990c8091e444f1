// Waypoint guidance (section 4.1 of the paper): supplies u_r, psi_r and z_r to the objectives.
// Horizontal path following by adaptive line of sight (ALOS, Fossen 2023; Handbook of Marine
// Craft Hydrodynamics and Motion Control, 2nd ed., ch. 12): the heading aims `lookahead`
// ahead along the leg, corrected by an estimate of the crab angle, and the next leg begins
// inside a switching circle around the waypoint, so the turn starts before the corner.
// A periodic executor component, so it runs inside the simulation, not around it.
#pragma once

#include <functional>
#include <vector>

#include "control.hpp"
#include "integrator.hpp"
#include "plant_descriptor.hpp"

namespace qsscontrol {

struct Waypoint {
  double x, y, z;  // north, east, down [m]
  double speed;    // surge speed reference on the leg towards this waypoint [m/s]
};

struct GuidanceConfig {
  std::vector<Waypoint> waypoints;
  // The switching circle: the next leg begins once the vehicle is this close (3-D) to the
  // waypoint, or once it has passed the waypoint along the leg, whichever comes first [m].
  double acceptance_radius = 5.0;
  double lookahead = 20.0;  // ALOS look-ahead distance Delta [m]
  double period = 0.5;      // reference update period [s]
  // ALOS adaptation gain gamma [1/(m s)]: d(beta_hat)/dt = gamma Delta y_e / sqrt(Delta^2 + y_e^2).
  // 0 gives plain proportional line of sight.
  double crab_gain = 0.0;
};

// The vehicle's position in the path-tangential frame of the leg from (x0, y0) to (x1, y1):
// path_angle = atan2(y1 - y0, x1 - x0), along_track from the leg's start, cross_track positive
// to starboard of the leg (to the right when looking along it), length of the leg.
struct LegFrame {
  double path_angle, length, along_track, cross_track;
};
LegFrame leg_frame(double x0, double y0, double x1, double y1, double x, double y);

// Whether the waypoint at the leg's end counts as reached: inside the switching circle
// (distance is the 3-D distance to it), or past it along the leg.
bool waypoint_reached(const LegFrame& leg, double distance, double acceptance_radius);

// Fossen's ALOS law: psi_d = pi_h - beta_hat - atan(y_e / Delta), with the crab-angle estimate
// beta_hat integrated by forward Euler over each guidance period.
class AlosLaw {
 public:
  AlosLaw(double lookahead, double gain) : lookahead_(lookahead), gain_(gain) {}
  double heading(double path_angle, double cross_track) const;
  // beta_hat += dt gamma Delta y_e / sqrt(Delta^2 + y_e^2)
  void update(double cross_track, double dt);
  double crab_estimate() const { return crab_; }
  void set_crab_estimate(double crab) { crab_ = crab; }

 private:
  double lookahead_, gain_;
  double crab_ = 0.0;
};

// A reference source: every period it sets the controller's references in the plant's surge,
// heading and depth states (PlantRoles) and the thrust input's preset to the trim of the leg's
// speed, then asks the controller for a calculation.
class Guidance : public Component {
 public:
  Guidance(Integrator& integrator, ClosedLoopController& controller, const PlantDescriptor& plant,
           GuidanceConfig config);
  void on_event(int slot, double time) override;

  int active_waypoint() const { return active_; }  // == waypoints.size() when all are reached
  const std::vector<double>& reached_times() const { return reached_times_; }
  const std::vector<double>& reached_distances() const { return reached_distances_; }
  double crab_estimate() const { return alos_.crab_estimate(); }

 private:
  void update(double time);
  Integrator& qss_;
  ClosedLoopController& controller_;
  PlantRoles roles_;
  std::function<Vector(const Vector&)> trim_;
  Vector trim_state_;  // the state trim is asked about (its surge the leg's speed)
  // The thrust preset of the active leg, taken from the trim when the leg begins (so that an
  // update allocates nothing: trim returns a new vector).
  int preset_leg_ = -1;
  double preset_ = 0.0;
  GuidanceConfig config_;
  AlosLaw alos_;
  int id_ = -1;
  int active_ = 0;
  double leg_start_x_ = 0.0, leg_start_y_ = 0.0;
  double last_update_ = 0.0;
  std::vector<double> reached_times_, reached_distances_;
};

}  // namespace qsscontrol
