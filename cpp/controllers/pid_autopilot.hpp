// PID autopilots in the structure of the MSS toolbox's SIMremus100.m, control method 1
// (Fossen): heading by a third-order reference model and the toolbox's integral PID on the
// Nomoto model (integralSMCheading with K_sigma = 0) on the rudder; depth by a low-pass depth
// command, the gradient law for the pitch command and a pitch PID on the stern plane; speed by
// a rate-limited propeller command (trim feed-forward plus an optional PI on surge).
//
// A sampled-data law: call step() once per period T with the state; it returns the input
// vector to hold (zero-order hold) until the next call. Nothing in here knows a vehicle: the
// state and input indices, the gains and limits are all in the config
// (PidAutopilotConfig::simremus100() is the toolbox's REMUS 100 setting).
#pragma once

#include <string>

#include "controllers/gain_table.hpp"

namespace qsscontrol::baselines {

// The smallest signed angle: a wrapped to [-pi, pi), the toolbox's ssa (mod(a + pi, 2 pi) - pi
// with Octave's mod, x - floor(x / y) y).
double ssa(double angle);
// Clamp to [-limit, limit] (the toolbox's sat).
double sat(double value, double limit);

// Where the law reads the state and writes the inputs. -1 for an input: the law does not drive
// it (the command leaves that entry untouched).
struct AutopilotIndices {
  int n_states = 12, n_inputs = 3;
  int surge = 0, heave = 2, pitch_rate = 4, yaw_rate = 5, depth = 8, pitch = 10, heading = 11;
  int rudder = 0, stern = 1, propeller = 2;
  // Throws std::invalid_argument naming the field ("indices.pitch") when an index is outside
  // the state / input vector or a driven input appears twice.
  void check(const std::string& where) const;
};

// The propeller: n moves towards its target by at most rate_per_step each period, then is
// clamped to [-limit, limit]. The target is feedforward + kp (u_ref - u) + ki int(u_ref - u).
struct SpeedLoopConfig {
  double initial = 1000.0;         // rpm at the first step's ramp start
  double feedforward = 1300.0;     // rpm: the trim rpm of the speed reference
  double kp = 0.0, ki = 0.0;       // rpm per m/s, rpm per m: 0 = open-loop ramp (the toolbox)
  double rate_per_step = 0.1;      // rpm per period
  double limit = 1525.0;           // rpm
  // The toolbox's ramp: +-rate_per_step whenever n differs from the target, so it dithers
  // between two values once there. false: the last step lands on the target.
  bool toolbox_dither = false;
};

// One period of the propeller loop: moves n (rpm) and the speed integral for the surge error
// e_u = u_ref - u (m/s) over the period h (s).
void speed_loop_step(const SpeedLoopConfig& config, bool anti_windup, double e_u, double h, double& n,
                     double& integral);

struct PidAutopilotConfig {
  AutopilotIndices indices;
  double period = 0.05;  // s, the sampling period T the discrete states advance by

  // Heading reference model (refModel: three poles, damping zeta, natural frequency omega,
  // yaw-rate clamp), forward Euler at the period.
  double heading_ref_omega = 0.1, heading_ref_zeta = 1.0;
  double heading_ref_rate_limit = 0.087266462599716474;  // rad/s (5 deg/s)
  // Heading law: Nomoto model T r_dot + r = K delta, error dynamics (s + lambda)^2 and the
  // sliding variable decaying at (1 + kd) / T: delta = (T r_r_dot + r_r - kd sigma) / K.
  double heading_lambda = 0.1, heading_kd = 0.5;
  double nomoto_gain = 0.25, nomoto_time = 1.0;  // K (1/s), T (s)
  double rudder_limit = 0.3490658503988659;       // rad
  double rudder_sign = 1.0;  // plant rudder input = rudder_sign * delta

  // Depth: z_d is the first-order low pass (exp(-omega T)) of the depth reference, delayed one
  // period as makeLowPass is; sigma = -u sin(theta) + w cos(theta) + kp_z ((z - z_d) + int / T_z)
  // and theta_d <- sat(theta_d - T k_grad gradJ sigma, theta_max).
  double depth_filter_omega = 0.05;  // rad/s
  double depth_kp = 0.1;             // 1/s
  double depth_integral_time = 100.0;  // s; +inf: no depth integral
  double depth_gradient_gain = 0.1;
  double steep_ratio = 0.176;  // |w/u| above which the exact gradient is used (10 deg)
  double pitch_command_limit = 0.52359877559829882;  // rad (30 deg)

  // Pitch PID on the stern plane: c = -kp ssa(theta - theta_d) - kd q - ki int, saturated at
  // stern_limit; the plant gets stern_sign * c (SIMremus100 sends -c).
  double pitch_kp = 5.0095031778574031, pitch_kd = 10.019006355714806,
         pitch_ki = 0.40076025422859224;
  double stern_limit = 0.3490658503988659;  // rad
  double stern_sign = -1.0;

  SpeedLoopConfig speed;

  // Conditional integration: an integrator holds while its loop's output is saturated and the
  // error would drive it further in. The toolbox has none (false in simremus100()).
  bool anti_windup = true;

  // Throws std::invalid_argument naming the field for a gain outside its rule (pid_gain_table()),
  // a non-finite value, or a limit <= 0.
  void check() const;

  // SIMremus100.m's values (method 1), anti-windup off, propeller dithering as the toolbox.
  static PidAutopilotConfig simremus100();
};

// The law's gains (the keys of [controller.pid]): name, field, rule, default and doc. The
// defaults are the settings shared by every tuned vehicle; the vehicle's own values (the Nomoto
// model, the pitch PID, the plane signs, ...) come from its descriptor's baseline_gains. The
// limits and indices are the plant's, not gains.
const GainTable<PidAutopilotConfig>& pid_gain_table();

class PidAutopilot {
 public:
  explicit PidAutopilot(const PidAutopilotConfig& config);

  const PidAutopilotConfig& config() const { return config_; }

  // The commanded depth (m), heading (rad) and surge speed (m/s); the speed only matters
  // with a speed PI (kp or ki > 0).
  void set_references(double depth, double heading, double speed = 0.0);
  // A new propeller feed-forward (the trim rpm of a new speed reference), from the next step on.
  void set_speed_feedforward(double rpm) { config_.speed.feedforward = rpm; }

  // Starts from the state x: heading reference, depth filter and pitch command at x's heading,
  // depth and pitch (the toolbox's zeros for its start at the surface), rates and integrators
  // at 0, the propeller at speed.initial.
  void reset(const double* x);

  // One sample at time t (s): reads x (n_states), writes the driven entries of u
  // (n_inputs) and advances the discrete states by one period. The first call after reset()
  // is step 0. t is not used by the law (it is sampled by the caller every period); it is
  // recorded as last_time() for the caller's bookkeeping.
  void step(double t, const double* x, double* u);

  // Internal signals after the last step, for logging and tests.
  double depth_command() const { return z_d_used_; }   // z_d used in the last step
  double pitch_command() const { return theta_d_; }    // theta_d for the next step
  double heading_reference() const { return psi_d_; }  // psi_d for the next step
  double yaw_rate_reference() const { return r_d_; }
  double yaw_acceleration_reference() const { return a_d_; }
  double propeller() const { return n_; }
  double last_time() const { return last_time_; }
  long steps() const { return steps_; }

 private:
  PidAutopilotConfig config_;
  double z_ref_ = 0.0, psi_ref_ = 0.0, u_ref_ = 0.0;
  double theta_d_ = 0.0, theta_int_ = 0.0;
  double z_filter_ = 0.0, z_d_used_ = 0.0, z_int_ = 0.0, filter_pole_ = 0.0;
  double psi_d_ = 0.0, r_d_ = 0.0, a_d_ = 0.0, psi_int_ = 0.0;
  double n_ = 0.0, u_int_ = 0.0;
  double last_time_ = 0.0;
  long steps_ = 0;
};

}  // namespace qsscontrol::baselines
