#include "guidance.hpp"

#include <cmath>

#include "plants/npsauv.hpp"

namespace qsscontrol {

namespace {
double wrap_to_pi(double angle) { return std::remainder(angle, 2.0 * M_PI); }
}  // namespace

Guidance::Guidance(Qss2& qss, Controller& controller, GuidanceTargets targets, GuidanceConfig config)
    : qss_(qss), controller_(controller), targets_(targets), config_(std::move(config)) {
  if (config_.waypoints.empty()) throw std::invalid_argument("guidance: no waypoints");
  if (!(config_.acceptance_radius > 0.0) || !std::isfinite(config_.acceptance_radius))
    throw std::invalid_argument("guidance: acceptance_radius must be finite and > 0");
  if (!(config_.lookahead > 0.0) || !std::isfinite(config_.lookahead))
    throw std::invalid_argument("guidance: lookahead must be finite and > 0");
  if (!(config_.period > 0.0) || !std::isfinite(config_.period))
    throw std::invalid_argument("guidance: period must be finite and > 0");
  for (std::size_t k = 0; k < config_.waypoints.size(); ++k) {
    const Waypoint& w = config_.waypoints[k];
    if (!std::isfinite(w.x) || !std::isfinite(w.y) || !std::isfinite(w.z) || !(w.speed > 0.0) || !std::isfinite(w.speed))
      throw std::invalid_argument("guidance: waypoint " + std::to_string(k) + " needs finite x, y, z and a speed > 0");
    if (NpsAuv::trim_rpm(w.speed) > NpsAuv::kShaftSpeedLimit)
      throw std::invalid_argument("guidance: waypoint " + std::to_string(k) + " speed " + std::to_string(w.speed) +
                                  " m/s is beyond what 1500 rpm sustain (1.885 m/s)");
  }
  if (!targets_.speed || !targets_.heading || !targets_.depth)
    throw std::invalid_argument("guidance: needs objectives with terms in u, psi and z");
  const double t0 = qss.executor().now();
  leg_start_x_ = qss.state(NpsAuv::kX, t0);
  leg_start_y_ = qss.state(NpsAuv::kY, t0);
  id_ = qss.executor().attach(*this, EventKind::Time, 1);
  update(t0);
  qss.executor().schedule(id_, 0, t0 + config_.period);
}

void Guidance::on_event(int, double time) {
  update(time);
  controller_.solve(time);
  qss_.executor().schedule(id_, 0, active_ < static_cast<int>(config_.waypoints.size()) ? time + config_.period : kNever);
}

void Guidance::update(double time) {
  const double x = qss_.state(NpsAuv::kX, time), y = qss_.state(NpsAuv::kY, time), z = qss_.state(NpsAuv::kZ, time);
  const int count = static_cast<int>(config_.waypoints.size());
  while (active_ < count) {
    const Waypoint& w = config_.waypoints[active_];
    const double distance = std::sqrt((w.x - x) * (w.x - x) + (w.y - y) * (w.y - y) + (w.z - z) * (w.z - z));
    if (distance > config_.acceptance_radius) break;
    reached_times_.push_back(time);
    reached_distances_.push_back(distance);
    leg_start_x_ = w.x;
    leg_start_y_ = w.y;
    ++active_;
  }
  if (active_ == count) return;  // past the last waypoint the references stay where they are
  const Waypoint& w = config_.waypoints[active_];
  // Line of sight: aim at the point `lookahead` ahead along the leg from its start.
  const double leg_angle = std::atan2(w.y - leg_start_y_, w.x - leg_start_x_);
  const double cross_track = -(x - leg_start_x_) * std::sin(leg_angle) + (y - leg_start_y_) * std::cos(leg_angle);
  const double los = leg_angle - std::atan2(cross_track, config_.lookahead);
  // The heading objective is (psi_r - psi)^2: keep psi_r within half a turn of psi.
  const double psi = qss_.state(NpsAuv::kPsi, time);
  targets_.heading->set_reference(NpsAuv::kPsi, psi + wrap_to_pi(los - psi));
  targets_.depth->set_reference(NpsAuv::kZ, w.z);
  targets_.speed->set_reference(NpsAuv::kU, w.speed);
  // The propeller's preset level follows the speed reference (steady flight: n = 2500 u / pi).
  controller_.set_preset(NpsAuv::kShaftSpeed, NpsAuv::trim_rpm(w.speed));
}

}  // namespace qsscontrol
