#include "controllers/pid_autopilot.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace qsscontrol::baselines {

namespace {

constexpr double kPi = 3.14159265358979323846;

void require_finite(double value, const std::string& where) {
  if (!std::isfinite(value)) throw std::invalid_argument(where + " must be finite");
}

void require_positive(double value, const std::string& where) {
  require_finite(value, where);
  if (value <= 0.0) throw std::invalid_argument(where + " must be > 0, got " + std::to_string(value));
}

double sign(double value) { return value > 0.0 ? 1.0 : (value < 0.0 ? -1.0 : 0.0); }

// Conditional integration: hold when the output is saturated and the integrator's next
// increment (its effect on the output has the sign `effect`) would push it further out.
bool hold_integrator(bool anti_windup, double unsaturated, double limit, double effect) {
  return anti_windup && std::abs(unsaturated) >= limit && effect * unsaturated > 0.0;
}

}  // namespace

double ssa(double angle) {
  // Octave's mod(x, y) = x - floor(x / y) * y, then - pi: the same doubles as the toolbox.
  const double x = angle + kPi, y = 2.0 * kPi;
  return (x - std::floor(x / y) * y) - kPi;
}

double sat(double value, double limit) { return std::min(std::max(value, -limit), limit); }

void speed_loop_step(const SpeedLoopConfig& s, bool anti_windup, double e_u, double h, double& n,
                     double& integral) {
  const double n_target = s.feedforward + s.kp * e_u + s.ki * integral;
  if (s.toolbox_dither) {
    if (n < n_target)
      n = n + s.rate_per_step;
    else if (n > n_target)
      n = n - s.rate_per_step;
  } else {
    n = n + sat(n_target - n, s.rate_per_step);
  }
  n = sat(n, s.limit);
  if (s.ki > 0.0 && !hold_integrator(anti_windup, n_target, s.limit, e_u)) integral = integral + h * e_u;
}

void AutopilotIndices::check(const std::string& where) const {
  if (n_states < 1) throw std::invalid_argument(where + ".n_states must be >= 1");
  if (n_inputs < 1) throw std::invalid_argument(where + ".n_inputs must be >= 1");
  const struct { const char* name; int value; } states[] = {
      {"surge", surge}, {"heave", heave}, {"pitch_rate", pitch_rate}, {"yaw_rate", yaw_rate},
      {"depth", depth}, {"pitch", pitch}, {"heading", heading}};
  for (const auto& s : states)
    if (s.value < 0 || s.value >= n_states)
      throw std::invalid_argument(where + "." + s.name + " = " + std::to_string(s.value) +
                                  " is not a state index (0.." + std::to_string(n_states - 1) + ")");
  const struct { const char* name; int value; } inputs[] = {
      {"rudder", rudder}, {"stern", stern}, {"propeller", propeller}};
  for (const auto& i : inputs)
    if (i.value < -1 || i.value >= n_inputs)
      throw std::invalid_argument(where + "." + i.name + " = " + std::to_string(i.value) +
                                  " is not an input index (0.." + std::to_string(n_inputs - 1) +
                                  ", or -1 for none)");
  for (int a = 0; a < 3; ++a)
    for (int b = a + 1; b < 3; ++b)
      if (inputs[a].value >= 0 && inputs[a].value == inputs[b].value)
        throw std::invalid_argument(where + "." + inputs[a].name + " and " + where + "." +
                                    inputs[b].name + " are the same input");
}

void PidAutopilotConfig::check() const {
  indices.check("indices");
  check_gains(pid_gain_table(), *this);
  require_positive(rudder_limit, "rudder_limit");
  require_positive(stern_limit, "stern_limit");
  require_finite(speed.initial, "speed.initial");
  require_finite(speed.feedforward, "speed.feedforward");
  require_positive(speed.rate_per_step, "speed.rate_per_step");
  require_positive(speed.limit, "speed.limit");
}

const GainTable<PidAutopilotConfig>& pid_gain_table() {
  using C = PidAutopilotConfig;
  using R = GainRule;
  static const GainTable<C> table = {
      gain("period", &C::period, R::Positive, 0.05, "sampling period T (s)"),
      gain("heading_ref_omega", &C::heading_ref_omega, R::Positive, 0.15,
           "natural frequency of the heading reference model (rad/s)"),
      gain("heading_ref_zeta", &C::heading_ref_zeta, R::Positive, 1.0, "damping of the heading reference model"),
      gain("heading_ref_rate_limit", &C::heading_ref_rate_limit, R::Positive, 0.087266462599716474,
           "yaw-rate clamp of the heading reference model (rad/s)"),
      gain("heading_lambda", &C::heading_lambda, R::NonNegative, 0.15, "heading error dynamics (s + lambda)^2 (1/s)"),
      gain("heading_kd", &C::heading_kd, R::NonNegative, kNoDefault,
           "sliding variable decay (1 + kd) / T of the heading law"),
      gain("nomoto_gain", &C::nomoto_gain, R::Positive, kNoDefault, "Nomoto gain K (1/s)"),
      gain("nomoto_time", &C::nomoto_time, R::Positive, kNoDefault, "Nomoto time constant T (s)"),
      gain("rudder_sign", &C::rudder_sign, R::Sign, kNoDefault, "plant rudder input = rudder_sign * delta"),
      gain("depth_filter_omega", &C::depth_filter_omega, R::Positive, 0.1,
           "low pass of the depth command (rad/s; 0 would freeze it)"),
      gain("depth_kp", &C::depth_kp, R::NonNegative, kNoDefault, "depth gain of the gradient law (1/s)"),
      gain("depth_integral_time", &C::depth_integral_time, R::PositiveOrInf, std::numeric_limits<double>::infinity(),
           "depth integral time T_z (s; inf: no depth integral)"),
      gain("depth_gradient_gain", &C::depth_gradient_gain, R::NonNegative, kNoDefault,
           "gain of the gradient law for the pitch command"),
      gain("steep_ratio", &C::steep_ratio, R::NonNegative, 0.176, "|w/u| above which the exact gradient is used"),
      gain("pitch_command_limit", &C::pitch_command_limit, R::Positive, 0.52359877559829882,
           "clamp of the pitch command (rad)"),
      gain("pitch_kp", &C::pitch_kp, R::NonNegative, kNoDefault, "pitch PID proportional gain"),
      gain("pitch_kd", &C::pitch_kd, R::NonNegative, kNoDefault, "pitch PID derivative gain (on q)"),
      gain("pitch_ki", &C::pitch_ki, R::NonNegative, kNoDefault, "pitch PID integral gain"),
      gain("stern_sign", &C::stern_sign, R::Sign, kNoDefault, "plant stern input = stern_sign * c"),
      gain("speed.kp", &C::speed, &SpeedLoopConfig::kp, R::NonNegative, 0.0,
           "surge PI proportional gain (rpm per m/s; 0 with ki = 0: open-loop ramp)"),
      gain("speed.ki", &C::speed, &SpeedLoopConfig::ki, R::NonNegative, 0.0, "surge PI integral gain (rpm per m)"),
      gain("speed.toolbox_dither", &C::speed, &SpeedLoopConfig::toolbox_dither, R::Switch, 0.0,
           "1: the toolbox's propeller ramp that dithers about its target"),
      gain("anti_windup", &C::anti_windup, R::Switch, 1.0, "1: conditional integration of the integrators"),
  };
  return table;
}

PidAutopilotConfig PidAutopilotConfig::simremus100() {
  // The defaults above are the script's values; only the toolbox quirks differ.
  PidAutopilotConfig c;
  c.anti_windup = false;
  c.speed.toolbox_dither = true;
  return c;
}

PidAutopilot::PidAutopilot(const PidAutopilotConfig& config) : config_(config) {
  config_.check();
  filter_pole_ = std::exp(-config_.period * config_.depth_filter_omega);
}

void PidAutopilot::set_references(double depth, double heading, double speed) {
  require_finite(depth, "depth reference");
  require_finite(heading, "heading reference");
  require_finite(speed, "speed reference");
  z_ref_ = depth;
  psi_ref_ = heading;
  u_ref_ = speed;
}

void PidAutopilot::reset(const double* x) {
  const AutopilotIndices& ix = config_.indices;
  // The pitch command and the depth filter start at the current pitch and depth (SIMremus100
  // starts at 0 from z = 0, theta = 0: the same); a filter at 0 would first command the surface.
  theta_d_ = x[ix.pitch];
  theta_int_ = 0.0;
  z_filter_ = z_d_used_ = x[ix.depth];
  z_int_ = 0.0;
  psi_d_ = x[ix.heading];
  r_d_ = a_d_ = psi_int_ = 0.0;
  n_ = config_.speed.initial;
  u_int_ = 0.0;
  last_time_ = 0.0;
  steps_ = 0;
}

void PidAutopilot::step(double t, const double* x, double* u_out) {
  const PidAutopilotConfig& c = config_;
  const AutopilotIndices& ix = c.indices;
  const double h = c.period;
  const double u = x[ix.surge], w = x[ix.heave], q = x[ix.pitch_rate], r = x[ix.yaw_rate];
  const double z = x[ix.depth], theta = x[ix.pitch], psi = x[ix.heading];

  // Pitch PID with the pitch command of the previous step (the toolbox's order).
  const double stern_raw = -c.pitch_kp * ssa(theta - theta_d_) - c.pitch_kd * q - c.pitch_ki * theta_int_;
  const double stern = sat(stern_raw, c.stern_limit);

  // Depth command: the low pass hands out its state before the update.
  const double z_d = z_filter_;
  z_filter_ = filter_pole_ * z_filter_ + (1 - filter_pole_) * z_ref_;
  z_d_used_ = z_d;

  // Gradient law for the pitch command.
  const double sigma_z = -u * std::sin(theta) + w * std::cos(theta) +
                         c.depth_kp * ((z - z_d) + (1 / c.depth_integral_time) * z_int_);
  const double grad = std::abs(w / u) > c.steep_ratio ? -(u * std::cos(theta) + w * std::sin(theta))
                                                      : -sign(u);
  const double theta_d_raw = theta_d_ - h * c.depth_gradient_gain * grad * sigma_z;
  theta_d_ = sat(theta_d_raw, c.pitch_command_limit);

  // Heading: integral PID on the Nomoto model, on the references of this step.
  const double lambda = c.heading_lambda;
  const double e_psi = ssa(psi - psi_d_);
  const double e_r = r - r_d_;
  const double r_r_dot = a_d_ - 2 * lambda * e_r - std::pow(lambda, 2) * e_psi;
  const double r_r = r_d_ - 2 * lambda * e_psi - std::pow(lambda, 2) * psi_int_;
  const double sigma_r = r - r_r;
  const double rudder_raw = (c.nomoto_time * r_r_dot + r_r - c.heading_kd * sigma_r) / c.nomoto_gain;
  const double rudder = sat(rudder_raw, c.rudder_limit);
  if (!hold_integrator(c.anti_windup, rudder_raw, c.rudder_limit, -e_psi)) psi_int_ = psi_int_ + h * e_psi;

  // Reference model, forward Euler, then the yaw-rate clamp.
  const double wn = c.heading_ref_omega, k = 2 * c.heading_ref_zeta + 1;
  const double e_ref = ssa(psi_d_ - psi_ref_);
  const double jerk = -std::pow(wn, 3) * e_ref - k * std::pow(wn, 2) * r_d_ - k * wn * a_d_;
  psi_d_ = psi_d_ + h * r_d_;
  r_d_ = r_d_ + h * a_d_;
  a_d_ = a_d_ + h * jerk;
  if (std::abs(r_d_) > c.heading_ref_rate_limit) r_d_ = sign(r_d_) * c.heading_ref_rate_limit;

  speed_loop_step(c.speed, c.anti_windup, u_ref_ - u, h, n_, u_int_);

  if (ix.rudder >= 0) u_out[ix.rudder] = c.rudder_sign * rudder;
  if (ix.stern >= 0) u_out[ix.stern] = c.stern_sign * stern;
  if (ix.propeller >= 0) u_out[ix.propeller] = n_;

  // Integrators with this step's state and the new pitch command. The depth integral raises
  // theta_d by -h k_grad grad kp_z / T_z per unit; it holds while theta_d is clamped.
  const double depth_effect = -grad * (z - z_d);
  if (!hold_integrator(c.anti_windup, theta_d_raw, c.pitch_command_limit, depth_effect))
    z_int_ = z_int_ + h * (z - z_d);
  const double e_theta = ssa(theta - theta_d_);
  if (!hold_integrator(c.anti_windup, stern_raw, c.stern_limit, -e_theta))
    theta_int_ = theta_int_ + h * e_theta;

  last_time_ = t;
  ++steps_;
}

}  // namespace qsscontrol::baselines
