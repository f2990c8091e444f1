// NPS AUV II (Healey and Lienard 1993) exactly as the classic 12-state, 6-input MSS toolbox
// function npsauv.m computes it, quirks included; see docs/npsauv.md (toolbox version, states,
// inputs, limits, quirks).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "plant.hpp"
#include "plant_descriptor.hpp"
#include "plants/dual_plant.hpp"

namespace qsscontrol {

class NpsAuv : public DualPlant<NpsAuv> {
 public:
  // Toolbox: npsauv.m as it is. CorrectedCrossFlow: heave and pitch cross-flow drag oppose the
  // local flow like the sway and yaw terms do; everything else identical.
  enum class Variant { Toolbox, CorrectedCrossFlow };

  static constexpr int kStates = 12;
  static constexpr int kInputs = 6;

  enum StateIndex : int { kU, kV, kW, kP, kQ, kR, kX, kY, kZ, kPhi, kTheta, kPsi };
  // The paper's order. npsauv.m takes the port bow plane BEFORE the starboard one; see
  // inputs_to_toolbox_order().
  enum InputIndex : int { kRudder, kSternPlanes, kBowPlanesTopBottom, kBowPlaneStarboard,
                          kBowPlanePort, kShaftSpeed };

  using StateVector = Eigen::Matrix<double, kStates, 1>;
  using InputVector = Eigen::Matrix<double, kInputs, 1>;
  // [X, Y, Z, K, M, N]: body-axis forces (N) and moments (N m).
  using ForceVector = Eigen::Matrix<double, 6, 1>;
  // [Y, Z, M, N]: the cross-flow drag parts of those, with the sign they enter with.
  using CrossFlowVector = Eigen::Matrix<double, 4, 1>;
  using MassMatrix = Eigen::Matrix<double, 6, 6>;

  // What npsauv.m clips every input to before using it (planes +-20 deg, n +-1500 rpm).
  static constexpr double kPlaneLimit = 0.3490658503988659;  // rad
  static constexpr double kShaftSpeedLimit = 1500.0;         // rpm
  // Straight level flight with planes at zero is an equilibrium for u = 0.012 n 2 pi/60.
  static constexpr double kTrimRpmPerSpeed = 2500.0 / 3.14159265358979323846;  // rpm per m/s

  // Domain thresholds (ModelDomainError below them).
  static constexpr double kMinSurgeSpeed = 1e-6;  // m/s, |u|
  static constexpr double kMinCosPitch = 1e-6;    // |cos(theta)|

  explicit NpsAuv(Variant variant = Variant::Toolbox);
  // "toolbox" or "corrected_crossflow"; std::invalid_argument listing them otherwise.
  explicit NpsAuv(const std::string& variant_name);
  // With an ocean current (constant in NED): speed Vc (m/s, >= 0) towards the NED direction
  // betaVc (rad), vertical speed w_c (m/s, positive down). The forces are those of npsauv.m at
  // the velocity relative to the water nu_r = nu - nu_c, nu_c = R(Theta)^T v_c, and
  // nudot = Minv tau(nu_r) + [nu_c x omega; 0] (d nu_c/dt of the rotating body frame); the
  // kinematics use the absolute nu (docs/estimation.md, "NPS AUV II in a current"). With a zero
  // current the model is npsauv.m exactly (the same code path).
  NpsAuv(Variant variant, double current_speed, double current_direction, double current_vertical);
  NpsAuv(const std::string& variant_name, double current_speed, double current_direction,
         double current_vertical);
  double current_speed() const { return current_speed_; }
  double current_direction() const { return current_direction_; }
  double current_vertical() const { return current_vertical_; }

  Variant variant() const { return variant_; }
  std::string variant_name() const { return variant_name(variant_); }
  static std::string variant_name(Variant variant);
  static Variant variant_from_name(const std::string& name);
  static std::vector<std::string> variant_names();

  int n_states() const override { return kStates; }
  int n_inputs() const override { return kInputs; }
  std::string name() const override { return "NpsAuv"; }
  std::vector<std::string> state_names() const override;
  std::vector<std::string> input_names() const override;
  bool is_angle(int state) const override { return state == kPhi || state == kTheta || state == kPsi; }
  std::vector<std::string> state_units() const;
  std::vector<std::string> input_units() const;

  // Controller limits (the paper): planes +-20 deg, n in [0, 1500] rpm.
  static InputVector input_lower();
  static InputVector input_upper();
  // The symmetric clip applied inside f (npsauv.m): n may be negative there.
  static InputVector saturation_lower();
  static InputVector saturation_upper();

  // Shaft speed (rpm) at which surge speed u (m/s) is an equilibrium of straight level flight.
  // Evaluated as 2500 u / pi, not kTrimRpmPerSpeed * u: for u = 1.1 that rounds to the same
  // double as 2750/pi, for which eta == 1 and the accelerations vanish exactly.
  static double trim_rpm(double u) { return 2500.0 * u / 3.14159265358979323846; }

  // Typical magnitudes of the states in their own units: 1 m/s, 0.1 rad/s, 10 m, 1 rad. The
  // relative quantum dq_rel |x| vanishes where a state crosses zero (v, w, the rates, the
  // angles all do), so each state needs an absolute floor in its own units.
  static StateVector state_scales();
  // The default floor: dq_min_i = 1e-3 dq_rel scale_i, as for the Van der Pol checks.
  static StateVector default_dq_min(double dq_rel);

  // Swap delta_bs and delta_bp between the paper's order and npsauv.m's [r, s, b, bp, bs, n].
  static InputVector inputs_to_toolbox_order(const InputVector& paper_order);
  static InputVector inputs_from_toolbox_order(const InputVector& toolbox_order);

  // The rounded inverse mass matrix hard-coded in npsauv.m: nudot = Minv [X Y Z K M N].
  static const MassMatrix& inverse_mass_matrix();

  void derivatives(const double* x, const double* u, double* xdot) const override;

  // The exact Jacobian, the tangent passes and the integrator event's pass with all six input
  // columns come from DualPlant (plants/dual_plant.hpp) on this model.
  struct DualModel;
  DualModel dual_model() const;
  static constexpr bool kPassOfSix = true;  // widths 1, 2, 4, 6, 8

  DependencyPattern dependency_pattern() const override;

  // Safe envelope: z >= 0 (no surface breach), |theta| <= 40 deg, |phi| <= 10 deg (the bounds
  // of the envelope matrix), u >= 0.3 m/s (the lower end of the speed range where
  // the model is passively stable; the planes' forces go as u^2, so there they have 4 % of
  // their authority at 1.5 m/s). The limits are the constants below.
  std::vector<EnvelopeRule> safe_envelope() const override;
  static constexpr double kSafePitch = 0.6981317007977318;  // rad, 40 deg
  static constexpr double kSafeRoll = 0.17453292519943295;  // rad, 10 deg
  static constexpr double kSafeSurgeSpeed = 0.3;            // m/s

  // Names, units, limits, the paper's rate limits and penalties, scales, trim (trim_rpm on n,
  // planes at 0), the speed range 0..1500 rpm sustain, the safe envelope and the roles.
  PlantDescriptor descriptor() const;
  static constexpr double kRateLimits[kInputs] = {0.2, 0.4, 0.2, 0.4, 0.4, 1.2};      // rad/s, rpm/s
  static constexpr double kPenalties[kInputs] = {0.2, 0.1, 0.2, 0.1, 0.1, 0.001};     // diagonal of P

  // Diagnostics for tests and users (not on the hot path).
  ForceVector generalized_forces(const double* x, const double* u) const;
  // Depends on v, w, q, r only.
  CrossFlowVector crossflow_forces(const double* x) const;

 private:
  Variant variant_;
  double current_speed_ = 0.0, current_direction_ = 0.0, current_vertical_ = 0.0;
  // v_c in NED, computed once (no trigonometry per evaluation); all zero without current.
  double current_ned_[3] = {0.0, 0.0, 0.0};
};

extern template class DualPlant<NpsAuv>;

}  // namespace qsscontrol
