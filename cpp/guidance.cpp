#include "guidance.hpp"

#include <cmath>


namespace qsscontrol {

namespace {
double wrap_to_pi(double angle) { return std::remainder(angle, 2.0 * M_PI); }
bool positive_finite(double value) { return value > 0.0 && std::isfinite(value); }
// The crab-angle estimate adapts only while the heading follows the ALOS heading within this
// [rad]: ALOS assumes a heading loop that tracks psi_d, and in a turn, with the rudder at its
// limit, the cross-track error comes from the turn, not from a crab angle (a gain that adapts
// through the box's turns winds up: 9 m cross-track at gamma = 0.003 instead of 3.8 m).
constexpr double kSteadyHeadingError = 0.05;
}  // namespace

LegFrame leg_frame(double x0, double y0, double x1, double y1, double x, double y) {
  LegFrame leg;
  leg.path_angle = std::atan2(y1 - y0, x1 - x0);
  leg.length = std::hypot(x1 - x0, y1 - y0);
  const double c = std::cos(leg.path_angle), s = std::sin(leg.path_angle);
  // The transpose of the rotation by pi_h, applied to the position relative to the leg's start.
  leg.along_track = (x - x0) * c + (y - y0) * s;
  leg.cross_track = -(x - x0) * s + (y - y0) * c;
  return leg;
}

bool waypoint_reached(const LegFrame& leg, double distance, double acceptance_radius) {
  return distance <= acceptance_radius || leg.along_track >= leg.length;
}

double AlosLaw::heading(double path_angle, double cross_track) const {
  return path_angle - crab_ - std::atan(cross_track / lookahead_);
}

void AlosLaw::update(double cross_track, double dt) {
  crab_ += dt * gain_ * lookahead_ * cross_track / std::hypot(lookahead_, cross_track);
}

Guidance::Guidance(Integrator& qss, ClosedLoopController& controller, const PlantDescriptor& plant,
                   GuidanceConfig config)
    : qss_(qss), controller_(controller), roles_(plant.roles), trim_(plant.trim), config_(std::move(config)),
      alos_(config_.lookahead, config_.crab_gain) {
  const PlantRoles& r = roles_;
  if (r.surge < 0 || r.heading < 0 || r.north < 0 || r.east < 0 || r.depth < 0)
    throw std::invalid_argument("guidance: plant '" + plant.model +
                                "' names no surge, heading, north, east and depth states (PlantRoles)");
  if (config_.waypoints.empty()) throw std::invalid_argument("guidance: no waypoints");
  if (!positive_finite(config_.acceptance_radius))
    throw std::invalid_argument("guidance: acceptance_radius must be finite and > 0");
  if (!positive_finite(config_.lookahead)) throw std::invalid_argument("guidance: lookahead must be finite and > 0");
  if (!positive_finite(config_.period)) throw std::invalid_argument("guidance: period must be finite and > 0");
  if (!(config_.crab_gain >= 0.0) || !std::isfinite(config_.crab_gain))
    throw std::invalid_argument("guidance: crab_gain must be finite and >= 0");
  for (std::size_t k = 0; k < config_.waypoints.size(); ++k) {
    const Waypoint& w = config_.waypoints[k];
    if (!std::isfinite(w.x) || !std::isfinite(w.y) || !std::isfinite(w.z) || !positive_finite(w.speed))
      throw std::invalid_argument("guidance: waypoint " + std::to_string(k) + " needs finite x, y, z and a speed > 0");
    if (const ReferenceRange* range = plant.reference_range(r.surge))
      if (w.speed < range->lower || w.speed > range->upper)
        throw std::invalid_argument("guidance: waypoint " + std::to_string(k) + " speed " + std::to_string(w.speed) +
                                    " m/s is outside [" + std::to_string(range->lower) + ", " +
                                    std::to_string(range->upper) + "] m/s, " + range->reason);
  }
  if (!controller.has_reference(r.surge) || !controller.has_reference(r.heading) || !controller.has_reference(r.depth))
    throw std::invalid_argument("guidance: needs objectives with terms in " + plant.states[r.surge].name + ", " +
                                plant.states[r.heading].name + " and " + plant.states[r.depth].name);
  trim_state_ = Vector::Zero(plant.n_states());
  const double t0 = qss.executor().now();
  leg_start_x_ = qss.state(r.north, t0);
  leg_start_y_ = qss.state(r.east, t0);
  last_update_ = t0;
  id_ = qss.executor().attach(*this, EventKind::Time, 1);
  update(t0);
  qss.executor().schedule(id_, 0, t0 + config_.period);
}

void Guidance::on_event(int, double time) {
  update(time);
  controller_.update(time);
  qss_.executor().schedule(id_, 0, active_ < static_cast<int>(config_.waypoints.size()) ? time + config_.period : kNever);
}

void Guidance::update(double time) {
  const double x = qss_.state(roles_.north, time), y = qss_.state(roles_.east, time), z = qss_.state(roles_.depth, time);
  const double psi = qss_.state(roles_.heading, time);
  const int count = static_cast<int>(config_.waypoints.size());
  // The crab-angle estimate integrates the cross-track error of the leg that was followed
  // since the last update, before any switch.
  const double dt = time - last_update_;
  last_update_ = time;
  LegFrame leg{};
  bool first = true;
  while (active_ < count) {
    const Waypoint& w = config_.waypoints[active_];
    leg = leg_frame(leg_start_x_, leg_start_y_, w.x, w.y, x, y);
    if (first && dt > 0.0 &&
        std::abs(wrap_to_pi(alos_.heading(leg.path_angle, leg.cross_track) - psi)) < kSteadyHeadingError)
      alos_.update(leg.cross_track, dt);
    first = false;
    const double distance = std::sqrt((w.x - x) * (w.x - x) + (w.y - y) * (w.y - y) + (w.z - z) * (w.z - z));
    if (!waypoint_reached(leg, distance, config_.acceptance_radius)) break;
    reached_times_.push_back(time);
    reached_distances_.push_back(distance);
    leg_start_x_ = w.x;
    leg_start_y_ = w.y;
    ++active_;
  }
  if (active_ == count) return;  // past the last waypoint the references stay where they are
  const Waypoint& w = config_.waypoints[active_];
  const double los = alos_.heading(leg.path_angle, leg.cross_track);
  // The heading objective is (psi_r - psi)^2: keep psi_r within half a turn of psi.
  controller_.set_reference(roles_.heading, psi + wrap_to_pi(los - psi));
  controller_.set_reference(roles_.depth, w.z);
  controller_.set_reference(roles_.surge, w.speed);
  // The thrust's preset level follows the speed reference: the plant's trim at that speed
  // (for the NPS AUV n = 2500 u / pi).
  if (roles_.thrust >= 0 && trim_) {
    if (preset_leg_ != active_) {
      qss_.states(time, trim_state_.data());
      trim_state_[roles_.surge] = w.speed;
      preset_ = trim_(trim_state_)[roles_.thrust];
      preset_leg_ = active_;
    }
    controller_.set_preset(roles_.thrust, preset_);
  }
}

}  // namespace qsscontrol
