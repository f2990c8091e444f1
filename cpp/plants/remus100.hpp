// REMUS 100 AUV exactly as the MSS toolbox's remus100.m computes it (Fossen; Allen et al. 2000),
// Euler-angle form with the toolbox's ocean current; quirks included, see docs/remus100.md.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "plant.hpp"
#include "plant_descriptor.hpp"
#include "plants/dual_plant.hpp"

namespace qsscontrol {

class Remus100 : public DualPlant<Remus100> {
 public:
  static constexpr int kStates = 12;
  static constexpr int kInputs = 3;

  enum StateIndex : int { kU, kV, kW, kP, kQ, kR, kX, kY, kZ, kPhi, kTheta, kPsi };
  enum InputIndex : int { kRudder, kSternPlanes, kShaftSpeed };

  using StateVector = Eigen::Matrix<double, kStates, 1>;
  using InputVector = Eigen::Matrix<double, kInputs, 1>;
  // [X, Y, Z, K, M, N]: body-axis forces (N) and moments (N m).
  using ForceVector = Eigen::Matrix<double, 6, 1>;
  using MassMatrix = Eigen::Matrix<double, 6, 6>;

  // What remus100.m clips the inputs to before using them: deg2rad(20) and 1525 rpm.
  static constexpr double kPlaneLimit = 0.3490658503988659;  // rad
  static constexpr double kShaftSpeedLimit = 1525.0;          // rpm

  // Domain threshold (ModelDomainError below it).
  static constexpr double kMinCosPitch = 1e-6;  // |cos(theta)|

  // The ocean current of remus100.m: speed Vc (m/s) towards the NED direction betaVc (rad),
  // vertical speed w_c (m/s, positive down). Constant over a run.
  explicit Remus100(double current_speed = 0.0, double current_direction = 0.0,
                    double current_vertical = 0.0);

  double current_speed() const { return current_speed_; }
  double current_direction() const { return current_direction_; }
  double current_vertical() const { return current_vertical_; }

  int n_states() const override { return kStates; }
  int n_inputs() const override { return kInputs; }
  std::string name() const override { return "Remus100"; }
  std::vector<std::string> state_names() const override;
  std::vector<std::string> input_names() const override;
  std::vector<std::string> state_units() const;
  std::vector<std::string> input_units() const;
  bool is_angle(int state) const override { return state == kPhi || state == kTheta || state == kPsi; }

  // The same bounds as the NPS AUV's (z >= 0, |theta| <= 40 deg, |phi| <= 10 deg) with the
  // lower speed where the fins keep authority; see docs/remus100.md.
  std::vector<EnvelopeRule> safe_envelope() const override;
  static constexpr double kSafePitch = 0.6981317007977318;  // rad, 40 deg
  static constexpr double kSafeRoll = 0.17453292519943295;  // rad, 10 deg
  static constexpr double kSafeSurgeSpeed = 0.3;            // m/s

  // The propeller speed [rpm] at which the surge acceleration vanishes for straight level
  // motion at the surge speed u (fins at 0, v = w = p = q = r = 0, level attitude, this
  // plant's current): udot(n) = 0 solved by bisection on [0, 1525] rpm to the last bit. Returns
  // 1525 when even that does not hold u (u beyond the top speed).
  double trim_rpm(double u, double psi = 0.0) const;
  // The largest surge speed 1525 rpm hold (about 2.54 m/s without current).
  double top_speed() const;

  // Names, units, the toolbox's limits (20 deg, n in [0, 1525] rpm), rate limits and
  // penalties chosen in docs/remus100.md, scales, trim, the speed range, envelope, roles.
  PlantDescriptor descriptor() const;
  static constexpr double kRateLimits[kInputs] = {0.4, 0.4, 10.0};     // rad/s, rad/s, rpm/s
  static constexpr double kPenalties[kInputs] = {0.2, 0.1, 0.001};     // diagonal of P (the NPS AUV's)

  // The symmetric clip applied inside f.
  static InputVector saturation_lower();
  static InputVector saturation_upper();

  // The constant 6x6 mass matrix M = MRB + MA of remus100.m (rigid body at rho = 1025,
  // added mass at rho = 1026).
  static const MassMatrix& mass_matrix();

  void derivatives(const double* x, const double* u, double* xdot) const override;

  // The exact Jacobian, the tangent passes and the integrator event's pass with the three input
  // columns come from DualPlant (plants/dual_plant.hpp) on this model.
  struct DualModel;
  DualModel dual_model() const;
  static constexpr bool kPassOfSix = false;  // widths 1, 2, 4, 8 (REMUS's passes were timed that way)

  // psi enters the dynamics only through the current, so the pattern depends on Vc != 0.
  DependencyPattern dependency_pattern() const override;

  // The right-hand side tau + tau_liftdrag + tau_crossflow - C nu_r - D nu_r - g of
  // M (nudot - Dnu_c) = ..., for tests and users (not on the hot path).
  ForceVector generalized_forces(const double* x, const double* u) const;

 private:
  double current_speed_;
  double current_direction_;
  double current_vertical_;
};

extern template class DualPlant<Remus100>;

}  // namespace qsscontrol
