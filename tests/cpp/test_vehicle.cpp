#include "test_vehicle.hpp"

#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "plant_descriptor.hpp"
#include "plants/dual_plant.hpp"

namespace qsscontrol::testing {

namespace {

constexpr int kU = 0, kV = 1, kW = 2, kP = 3, kQ = 4, kR = 5, kX = 6, kY = 7, kZ = 8, kPhi = 9, kTheta = 10,
              kPsi = 11;
constexpr int kRudder = 0, kStern = 1, kShaft = 2;
constexpr const char* kStateNames[12] = {"u", "v", "w", "p", "q", "r", "x", "y", "z", "phi", "theta", "psi"};
constexpr const char* kStateUnits[12] = {"m/s", "m/s", "m/s", "rad/s", "rad/s", "rad/s",
                                         "m",   "m",   "m",   "rad",   "rad",   "rad"};
constexpr const char* kInputNames[3] = {"delta_r", "delta_s", "n"};

// Damping (1/s), input authority and restoring terms; the rigid body plus added mass.
constexpr double kDampU = 0.5, kDampV = 1.0, kDampW = 1.0, kDampP = 2.0, kDampQ = 1.0, kDampR = 1.0;
constexpr double kThrust = 7.5e-4;   // m/s^2 per rpm: 1000 rpm hold 1.5 m/s
constexpr double kRudderGain = 0.2;  // 1/(m^2) : r_dot per rad of rudder per (m/s)^2
constexpr double kSternGain = 4.0 / 9.0;  // q_dot per rad of stern plane per (m/s)^2: 1 at 1.5 m/s
constexpr double kRollRestoring = 1.0, kPitchRestoring = 0.5;  // 1/s^2
constexpr double kMass[6] = {50.0, 60.0, 60.0, 5.0, 20.0, 20.0};
constexpr double kPlaneLimit = 0.3490658503988659;  // rad, 20 deg
constexpr double kShaftLimit = 1500.0;              // rpm

template <class TX, class TU>
void evaluate(const TX* x, const TU* in, TU* xdot) {
  // State-only quantities in TX, lifted where they meet an input (dual.hpp's lane-compressed form).
  using std::cos;
  using std::sin;
  using std::tan;
  const TX u = x[kU], v = x[kV], w = x[kW], p = x[kP], q = x[kQ], r = x[kR];
  const TX sf = sin(x[kPhi]), cf = cos(x[kPhi]), st = sin(x[kTheta]), ct = cos(x[kTheta]), tt = tan(x[kTheta]);
  const TX sp = sin(x[kPsi]), cp = cos(x[kPsi]);
  xdot[kU] = kThrust * in[kShaft] - lift<TU>(kDampU * u);
  xdot[kV] = lift<TU>(-kDampV * v);
  xdot[kW] = lift<TU>(-kDampW * w);
  xdot[kP] = lift<TU>(-kDampP * p - kRollRestoring * sf);
  xdot[kQ] = lift<TU>(-kDampQ * q - kPitchRestoring * st) - lift<TU>(kSternGain * u * u) * in[kStern];
  xdot[kR] = lift<TU>(-kDampR * r) + lift<TU>(kRudderGain * u * u) * in[kRudder];
  xdot[kX] = lift<TU>(cp * ct * u + (cp * st * sf - sp * cf) * v + (sp * sf + cp * cf * st) * w);
  xdot[kY] = lift<TU>(sp * ct * u + (sp * st * sf + cp * cf) * v + (sp * st * cf - cp * sf) * w);
  xdot[kZ] = lift<TU>(-st * u + ct * sf * v + ct * cf * w);
  xdot[kPhi] = lift<TU>(p + (q * sf + r * cf) * tt);
  xdot[kTheta] = lift<TU>(q * cf - r * sf);
  xdot[kPsi] = lift<TU>((q * sf + r * cf) / ct);
}

[[noreturn]] void non_finite(const std::string& quantity, double value) {
  throw ModelDomainError("TestTorpedo: " + quantity + " = " + std::to_string(value));
}

class TestTorpedo final : public DualPlant<TestTorpedo> {
 public:
  struct DualModel;
  DualModel dual_model() const;
  static constexpr bool kPassOfSix = false;

  int n_states() const override { return 12; }
  int n_inputs() const override { return 3; }
  std::string name() const override { return "TestTorpedo"; }
  std::vector<std::string> state_names() const override { return {std::begin(kStateNames), std::end(kStateNames)}; }
  std::vector<std::string> input_names() const override { return {std::begin(kInputNames), std::end(kInputNames)}; }
  bool is_angle(int state) const override { return state == kPhi || state == kTheta || state == kPsi; }
  void derivatives(const double* x, const double* u, double* xdot) const override;
  DependencyPattern dependency_pattern() const override;
  std::vector<EnvelopeRule> safe_envelope() const override {
    const double inf = std::numeric_limits<double>::infinity();
    return {{kZ, 0.0, inf, "no surface breach: z >= 0 m"},
            {kTheta, -0.6981317007977318, 0.6981317007977318, "pitch within +-40 deg"},
            {kPhi, -0.17453292519943295, 0.17453292519943295, "roll within +-10 deg"},
            {kU, 0.3, inf, "surge speed above 0.3 m/s"}};
  }
};

struct TestTorpedo::DualModel {
  static constexpr int kStates = 12, kInputs = 3;
  template <class TX, class TU>
  void evaluate(const TX* x, const TU* u, TU* xdot) const {
    qsscontrol::testing::evaluate(x, u, xdot);
  }
  [[noreturn]] void non_finite(const double*, const double*, const std::string& quantity, double value) const {
    qsscontrol::testing::non_finite(quantity, value);
  }
  std::string rate_name(int i) const { return std::string(kStateNames[i]) + "dot"; }
  std::string variable_name(int k) const { return k < 12 ? kStateNames[k] : kInputNames[k - 12]; }
  const char* name() const { return "TestTorpedo"; }
};

// Straight and level at x's surge speed: the propeller's trim, planes at 0.
Vector trim(const Vector& x) {
  Vector u = Vector::Zero(3);
  u[kShaft] = kDampU * x[kU] / kThrust;
  return u;
}

PlantDescriptor descriptor() {
  PlantDescriptor d;
  const double scales[12] = {1, 1, 1, 0.1, 0.1, 0.1, 10, 10, 10, 1, 1, 1};
  for (int i = 0; i < 12; ++i) d.states.push_back({kStateNames[i], kStateUnits[i], scales[i], i >= kPhi});
  d.inputs = {{"delta_r", "rad", -kPlaneLimit, kPlaneLimit, 0.4, 0.2},
              {"delta_s", "rad", -kPlaneLimit, kPlaneLimit, 0.4, 0.1},
              {"n", "rpm", 0.0, kShaftLimit, 10.0, 0.001}};
  const double top_speed = kThrust * kShaftLimit / kDampU;
  d.reference_ranges.push_back({kU, 0.3, top_speed, "what 0..1500 rpm sustain"});
  for (const auto& range : depth_and_pitch_ranges(kZ, kTheta)) d.reference_ranges.push_back(range);
  d.safe_envelope = TestTorpedo().safe_envelope();
  d.roles = PlantRoles{kU, kPsi, kX, kY, kZ, kShaft};
  d.trim = trim;
  // The tuned gains: the PID's Nomoto model is the yaw dynamics at 1.5 m/s (T = 1 s, K = 0.45),
  // its pitch PID places the pitch poles of s^2 + 2.5 s + 2.5; the SMC's channels are designed as
  // in scripts/tuning/smc_design.py by hand: state feedback with a zero pole, the surface its
  // left eigenvector (steering: r = -1.45 psi on the surface; diving: k = [0, -1.5, -2, 0]); the
  // switching gains bring sigma to the layer at about 0.25 m/s of depth.
  d.baseline_gains = {
      {"pid",
       {{"heading_kd", 0.5},
        {"nomoto_gain", 0.45},
        {"nomoto_time", 1.0},
        {"rudder_sign", 1.0},
        {"depth_kp", 0.0625},
        {"depth_gradient_gain", 0.24},
        {"pitch_kp", 2.0},
        {"pitch_kd", 1.5},
        {"pitch_ki", 0.2},
        {"stern_sign", -1.0}}},
      {"smc",
       {{"steering.k0", 0.0},
        {"steering.k1", 1.0},
        {"steering.k2", 0.0},
        {"steering.s0", 0.0},
        {"steering.s1", 0.567734},
        {"steering.s2", 0.823214},
        {"steering.s_dot_b", 0.255480},
        {"steering.eta", 0.05},
        {"steering.phi", 0.1},
        {"steering.error_limit0", 0.0},
        {"steering.error_limit1", 0.0},
        {"steering.error_limit2", 0.3},
        {"diving.k0", 0.0},
        {"diving.k1", -1.5},
        {"diving.k2", -2.0},
        {"diving.k3", 0.0},
        {"diving.s0", 0.465746},
        {"diving.s1", -0.279448},
        {"diving.s2", -0.698620},
        {"diving.s3", 0.465746},
        {"diving.s_dot_b", 0.279448},
        {"diving.eta", 0.12},
        {"diving.phi", 0.1},
        {"diving.error_limit0", 0.0},
        {"diving.error_limit1", 0.0},
        {"diving.error_limit2", 0.0},
        {"diving.error_limit3", 3.0}}},
  };
  d.rigid_body.six_dof_states = {kU, kV, kW, kP, kQ, kR, kX, kY, kZ, kPhi, kTheta, kPsi};
  d.rigid_body.inverse_mass = Eigen::MatrixXd::Zero(6, 6);
  for (int i = 0; i < 6; ++i) d.rigid_body.inverse_mass(i, i) = 1.0 / kMass[i];
  return d;
}

TestTorpedo::DualModel TestTorpedo::dual_model() const { return {}; }

void TestTorpedo::derivatives(const double* x, const double* u, double* xdot) const {
  qsscontrol::testing::evaluate(x, u, xdot);
  for (int i = 0; i < 12; ++i)
    if (!std::isfinite(xdot[i])) non_finite(std::string(kStateNames[i]) + "dot", xdot[i]);
}

DependencyPattern TestTorpedo::dependency_pattern() const {
  DependencyPattern pattern = DependencyPattern::Constant(12, 15, false);
  const int z = 12;
  const std::vector<int> rows[12] = {
      {kU, z + kShaft},
      {kV},
      {kW},
      {kP, kPhi},
      {kU, kQ, kTheta, z + kStern},
      {kU, kR, z + kRudder},
      {kU, kV, kW, kPhi, kTheta, kPsi},
      {kU, kV, kW, kPhi, kTheta, kPsi},
      {kU, kV, kW, kPhi, kTheta},
      {kP, kQ, kR, kPhi, kTheta},
      {kQ, kR, kPhi},
      {kQ, kR, kPhi, kTheta},
  };
  for (int i = 0; i < 12; ++i)
    for (int k : rows[i]) pattern(i, k) = true;
  return pattern;
}

}  // namespace

void register_test_vehicle() {
  static const bool registered = [] {
    register_plant_model({kTestVehicle, "a small torpedo with decoupled channels (tests only)", {}, {},
                          [](const PlantConfig&) { return std::make_shared<TestTorpedo>(); },
                          [](const PlantConfig&) { return descriptor(); }});
    return true;
  }();
  (void)registered;
}

}  // namespace qsscontrol::testing
