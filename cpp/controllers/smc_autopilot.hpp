// Sliding-mode autopilots after Healey and Lienard (1993, IEEE J. Oceanic Eng. 18(3)): each
// plane (steering: rudder on v, r, psi; diving: stern plane on w, q, theta, z) is designed on
// its linearised decoupled subsystem x_dot = A x + b u. A state feedback k places the
// subsystem's poles with one at zero; the sliding surface s is the left eigenvector of
// A - b k^T for that zero pole, so sigma = s^T x_tilde has sigma_dot = s^T b u_bar, and
//   u = u_trim - k^T x_tilde - (eta / s^T b) tanh(sigma / phi)
// drives sigma to the boundary layer |sigma| < phi at the rate eta, on which the remaining
// placed poles govern x_tilde. x_tilde = x - x_trim - reference (the tracked slot), angles
// wrapped; optional per-slot clamps of x_tilde keep a large step inside the linear design.
//
// The gains come from scripts/tuning/smc_design.py (a TOML snippet per vehicle); the law itself
// knows no vehicle. Sampled data: step() once per period, zero-order hold in between.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "controllers/pid_autopilot.hpp"

namespace qsscontrol::baselines {

struct SlidingModeChannelConfig {
  static constexpr int kMaxStates = 6;
  int input = -1;                  // the input it drives; -1: channel off
  std::vector<int> states;         // state indices of the subsystem (1..kMaxStates)
  std::vector<double> trim;        // their values at the linearisation point
  std::vector<double> k;           // state feedback
  std::vector<double> s;           // sliding surface
  std::vector<bool> wrap;          // angle slots: error wrapped with ssa (empty: none)
  std::vector<double> error_limit; // |x_tilde| clamp per slot (empty or <= 0: none)
  int reference_slot = -1;         // the slot the channel's reference is subtracted from
  double s_dot_b = 1.0;            // s^T b of the linear model (nonzero)
  double eta = 0.0;                // switching gain (units of sigma per second), >= 0
  double phi = 1.0;                // boundary layer thickness, > 0
  double input_trim = 0.0;         // the input at the linearisation point
  double limit = 0.3490658503988659;  // |u| clamp

  // Throws std::invalid_argument naming the field ("steering.k") for sizes that disagree,
  // indices outside the vectors, a non-finite value, eta < 0, phi <= 0, s_dot_b = 0.
  void check(const std::string& where, int n_states, int n_inputs) const;
};

struct SmcAutopilotConfig {
  int n_states = 12, n_inputs = 3;
  int surge = 0;                   // read by the speed loop
  int propeller = 2;               // -1: the law leaves the propeller alone
  double period = 0.05;            // s
  SlidingModeChannelConfig steering;  // reference: heading
  SlidingModeChannelConfig diving;    // reference: depth
  SpeedLoopConfig speed;
  bool anti_windup = true;         // speed PI conditional integration

  void check() const;
};

// The law's gains (the keys of [controller.smc]): "period", per channel (steering: slots v, r,
// psi; diving: w, q, theta, z) "<channel>.k<i>", ".s<i>", ".s_dot_b", ".eta", ".phi",
// ".error_limit<i>", and the speed PI's "speed.kp", "speed.ki". The channel entries address the
// slots of the channel vectors, so a config they write has them sized (smc_config does). Only
// the period and the speed PI have law-level defaults; the rest is the vehicle's
// (PlantDescriptor::baseline_gains), from scripts/tuning/smc_design.py.
inline constexpr int kSmcSteeringSlots = 3, kSmcDivingSlots = 4;
const GainTable<SmcAutopilotConfig>& smc_gain_table();

class SmcAutopilot {
 public:
  explicit SmcAutopilot(const SmcAutopilotConfig& config);
  const SmcAutopilotConfig& config() const { return config_; }

  void set_references(double depth, double heading, double speed = 0.0);
  // A new propeller feed-forward (the trim rpm of a new speed reference), from the next step on.
  void set_speed_feedforward(double rpm) { config_.speed.feedforward = rpm; }
  // Propeller at speed.initial, speed integral at 0.
  void reset(const double* x);
  // One sample: writes the driven inputs of u (rudder, stern, propeller as configured).
  void step(double t, const double* x, double* u);

  double steering_sigma() const { return sigma_[0]; }
  double diving_sigma() const { return sigma_[1]; }
  double propeller() const { return n_; }
  long steps() const { return steps_; }

 private:
  struct Channel {
    int input = -1, size = 0, reference_slot = -1;
    std::array<int, SlidingModeChannelConfig::kMaxStates> states{};
    std::array<double, SlidingModeChannelConfig::kMaxStates> trim{}, k{}, s{}, limit{};
    std::array<bool, SlidingModeChannelConfig::kMaxStates> wrap{};
    double gain = 0.0, phi = 1.0, input_trim = 0.0, input_limit = 0.0;
  };
  static Channel make_channel(const SlidingModeChannelConfig& c);
  // The channel's command, and its sigma.
  static double command(const Channel& ch, const double* x, double reference, double* sigma);

  SmcAutopilotConfig config_;
  std::array<Channel, 2> channels_;
  std::array<double, 2> sigma_{};
  double z_ref_ = 0.0, psi_ref_ = 0.0, u_ref_ = 0.0, n_ = 0.0, u_int_ = 0.0;
  long steps_ = 0;
};

}  // namespace qsscontrol::baselines
