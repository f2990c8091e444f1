// The closed loop's assembly and components: scenario defaults from the plant descriptor, a
// plant defined only here and registered at run time, the actuator component (stops, faults,
// zero-order hold), a sampled-data controller through the ControllerDriver, guidance through
// the controller interface, and REMUS 100 under ODC.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "actuators.hpp"
#include "closed_loop.hpp"
#include "control.hpp"
#include "guidance.hpp"
#include "plant_descriptor.hpp"
#include "plants/basic.hpp"
#include "plants/npsauv.hpp"
#include "qss2.hpp"
#include "scenario.hpp"
#include "state_source.hpp"

using namespace qsscontrol;

namespace {

// ---------------------------------------------------------------------------------------------
// The test plant: a cart with quadratic drag, v' = (F - c v |v|) / mass, p' = v. Its trim is
// F = c v |v|, so the speed F_max sustains is sqrt(F_max / c).
class DragCart final : public Plant {
 public:
  static constexpr double kMass = 2.0, kDrag = 0.5, kForceLimit = 10.0;
  int n_states() const override { return 2; }
  int n_inputs() const override { return 1; }
  std::string name() const override { return "DragCart"; }
  std::vector<std::string> state_names() const override { return {"v", "p"}; }
  std::vector<std::string> input_names() const override { return {"F"}; }
  void derivatives(const double* x, const double* u, double* xdot) const override {
    xdot[0] = (u[0] - kDrag * x[0] * std::abs(x[0])) / kMass;
    xdot[1] = x[0];
  }
  bool has_jacobian() const override { return true; }
  void jacobian_column(const double* x, const double*, int k, double* column) const override {
    column[0] = k == 0 ? -2.0 * kDrag * std::abs(x[0]) / kMass : (k == 2 ? 1.0 / kMass : 0.0);
    column[1] = k == 0 ? 1.0 : 0.0;
  }
  static PlantDescriptor descriptor() {
    PlantDescriptor d;
    d.states = {{"v", "m/s", 1.0, false}, {"p", "m", 10.0, false}};
    d.inputs = {{"F", "N", 0.0, kForceLimit, 2.0, 1.0}};
    d.reference_ranges = {{0, 0.0, std::sqrt(kForceLimit / kDrag), "what 10 N sustain"}};
    d.roles.surge = 0;
    d.roles.thrust = 0;
    d.trim = [](const Vector& x) { return Vector::Constant(1, kDrag * x[0] * std::abs(x[0])); };
    return d;
  }
};

void register_cart() {
  static const bool registered = [] {
    register_plant_model({"test_cart", "a cart with quadratic drag (tests only)", {}, {},
                          [](const PlantConfig&) { return std::make_shared<DragCart>(); },
                          [](const PlantConfig&) { return DragCart::descriptor(); }});
    return true;
  }();
  (void)registered;
}

Scenario cart_scenario(double v0, double v_ref) {
  Scenario s;
  s.plant = {"test_cart", "", {}};
  s.x0 = Vector::Zero(2);
  s.x0[0] = v0;
  s.objectives = {{"speed", {"v"}, {10.0}, {v_ref}, {"F"}}};
  s.dq_rel = 1e-3;
  s.t_end = 120.0;
  s.sample_period = 0.5;
  s.gradient = ControllerConfig::Gradient::Predicted;
  s.horizon.length = 1.0;
  s.horizon.max_length = 16.0;
  return s;  // u0, u_f, limits, P, dq_min left to the descriptor
}

double last(const ScenarioResult& r, int n, int i) { return r.x[(r.t.size() - 1) * n + i]; }

}  // namespace

// ---------------------------------------------------------------------------------------------

TEST(ScenarioAssembly, PaperScenarioTakesTheDescriptorsValues) {
  const Scenario paper = paper_scenario();
  const PlantDescriptor nps = describe_plant(paper.plant);
  // Left out, the plant-dependent values come back as the paper has them.
  Scenario bare = paper;
  bare.u0.resize(0);
  bare.u_f.resize(0);
  bare.rate_limit.resize(0);
  bare.lower.resize(0);
  bare.upper.resize(0);
  bare.P.resize(0, 0);
  bare.dq_min.resize(0);
  const Scenario filled = complete_scenario(bare, nps);
  EXPECT_EQ(filled.u0, paper.u0);
  EXPECT_EQ(filled.u0[NpsAuv::kShaftSpeed], 2500.0 * 1.1 / M_PI);  // trim at x0 (u = 1.1 m/s)
  EXPECT_EQ(filled.u_f, paper.u_f);
  EXPECT_EQ(filled.u_f[NpsAuv::kShaftSpeed], 2500.0 * 1.5 / M_PI);  // trim at the speed reference
  EXPECT_EQ(filled.rate_limit, paper.rate_limit);
  EXPECT_EQ(filled.lower, paper.lower);
  EXPECT_EQ(filled.upper, paper.upper);
  EXPECT_EQ(filled.P, paper.P);
  for (int i = 0; i < 12; ++i) EXPECT_NEAR(filled.dq_min[i], paper.dq_min[i], 1e-18);
}

TEST(ScenarioAssembly, PaperScenarioRunsFromTheRegistry) {
  Scenario s = paper_scenario();
  s.t_end = 5.0;
  const ScenarioResult r = run_scenario(s);
  EXPECT_EQ(r.state_names, NpsAuv().state_names());
  EXPECT_EQ(r.input_names, NpsAuv().input_names());
  EXPECT_EQ(r.t.size(), 51u);
  EXPECT_GT(r.control_calculations, 0);
}

TEST(ScenarioAssembly, UnknownModelAndWrongSizesAreRefused) {
  Scenario s = paper_scenario();
  s.plant.model = "nps_auv";
  try {
    ScenarioRun run(s);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    // Validated once, with the key path and a near miss (scenario_validation.cpp).
    EXPECT_NE(std::string(e.what()).find("plant.model: unknown plant model 'nps_auv' (did you mean 'npsauv'?)"),
              std::string::npos)
        << e.what();
  }
  s = paper_scenario();
  s.x0 = Vector::Zero(6);
  EXPECT_THROW(ScenarioRun run(s), std::invalid_argument);
  s = paper_scenario();
  s.reference_changes.push_back({10.0, "speed", "u", 2.0});  // beyond 1.885 m/s
  try {
    ScenarioRun run(s);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("1500 rpm sustains 1.885 m/s"), std::string::npos) << e.what();
  }
}

// ---------------------------------------------------------------------------------------------

TEST(TestPlant, RegisteredAtRunTimeAndControlledByOdc) {
  register_cart();
  Scenario s = cart_scenario(0.5, 2.0);
  s.reference_changes.push_back({60.0, "speed", "v", 3.0});
  const ScenarioResult r = run_scenario(s);
  ASSERT_EQ(r.state_names, (std::vector<std::string>{"v", "p"}));
  // The input starts at the trim of x0, F = c v0^2.
  EXPECT_EQ(r.u.front(), DragCart::kDrag * 0.25);
  // Before the speed reference changes, the speed settles at 2 m/s with F at its trim c v^2 = 2 N; after it at
  // 3 m/s with F = 4.5 N (the preset followed the speed reference through the trim).
  const std::size_t before = 119;  // sample period 0.5 s
  ASSERT_NEAR(r.t[before], 59.5, 1e-12);
  // (The residual is a limit cycle of the quantised loop, a few 1e-4 m/s.)
  EXPECT_NEAR(r.x[before * 2], 2.0, 0.002);
  EXPECT_NEAR(r.u[before], DragCart::kDrag * 4.0, 0.01);
  EXPECT_NEAR(last(r, 2, 0), 3.0, 0.002);
  EXPECT_NEAR(r.u.back(), DragCart::kDrag * 9.0, 0.01);
  // The position is the integral of the speed (trapezoid over the samples, to its accuracy).
  double p = 0.0;
  for (std::size_t k = 1; k < r.t.size(); ++k) p += 0.5 * (r.x[2 * k] + r.x[2 * (k - 1)]) * (r.t[k] - r.t[k - 1]);
  EXPECT_NEAR(last(r, 2, 1), p, 0.05);
}

TEST(TestPlant, ReferenceOutsideItsRangeNamesTheReason) {
  register_cart();
  Scenario s = cart_scenario(0.5, 2.0);
  s.reference_changes.push_back({10.0, "speed", "v", 5.0});  // sqrt(10 / 0.5) = 4.47 m/s at most
  try {
    ScenarioRun run(s);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("what 10 N sustain"), std::string::npos) << e.what();
  }
}

// ---------------------------------------------------------------------------------------------
// The actuators on a single integrator x' = u.

namespace {
struct Integrator1 {
  Executor executor;
  std::unique_ptr<Qss2> qss;
  std::unique_ptr<Actuators> actuators;
  explicit Integrator1(double u0 = 0.0) {
    Matrix A = Matrix::Zero(1, 1), B = Matrix::Ones(1, 1);
    Qss2Options options;
    options.dq_rel = Vector::Zero(1);
    options.dq_min = Vector::Constant(1, 1e-3);
    qss = std::make_unique<Qss2>(std::make_shared<LinearPlant>(A, B), executor, Vector::Zero(1),
                                 Vector::Constant(1, u0), options);
    actuators = std::make_unique<Actuators>(
        *qss, ActuatorLimits{Vector::Constant(1, 0.5), Vector::Constant(1, -1.0), Vector::Constant(1, 1.0)});
  }
  void run_to(double t) {
    while (executor.step(t)) {
    }
    executor.set_now(t);
  }
};
}  // namespace

TEST(ActuatorComponent, RampStopsExactlyAtItsLimit) {
  Integrator1 loop(0.25);
  const double value = 0.25, slope = 0.5;
  loop.actuators->apply_slopes(0.0, {0}, &value, &slope);
  // 0.25 + 0.5 t = 1 at t = 1.5 s: the stop is scheduled there exactly.
  loop.run_to(1.4);
  EXPECT_EQ(loop.qss->input_slope(0), 0.5);
  loop.run_to(2.0);
  EXPECT_EQ(loop.qss->input_slope(0), 0.0);
  EXPECT_EQ(loop.qss->input(0, 2.0), 1.0);
  // x = int u = 0.25 t + 0.25 t^2 up to 1.5 s, then + 1 (t - 1.5): exact for QSS2 (quadratic).
  EXPECT_NEAR(loop.qss->state(0, 2.0), 0.25 * 1.5 + 0.25 * 1.5 * 1.5 + 0.5, 2e-3);
  const double down = -0.5, one = 1.0;
  loop.actuators->apply_slopes(2.0, {0}, &one, &down);
  loop.run_to(10.0);  // 1 - 0.5 (t - 2) = -1 at t = 6
  EXPECT_EQ(loop.qss->input(0, 10.0), -1.0);
}

TEST(ActuatorComponent, FaultHoldsTheInputAndRefusesSlopes) {
  Integrator1 loop;
  const double value = 0.0, slope = 0.5;
  loop.actuators->apply_slopes(0.0, {0}, &value, &slope);
  loop.run_to(1.0);
  loop.actuators->fail(1.0, 0, 0.3);
  EXPECT_TRUE(loop.actuators->failed(0));
  loop.run_to(5.0);  // the stop at 2 s was cancelled: the input stays at 0.3
  EXPECT_EQ(loop.qss->input(0, 5.0), 0.3);
  EXPECT_EQ(loop.qss->input_slope(0), 0.0);
  const double v = 0.3, s = 0.1;
  EXPECT_THROW(loop.actuators->apply_slopes(5.0, {0}, &v, &s), std::logic_error);
  loop.actuators->hold(5.0, 0, -0.8);
  EXPECT_EQ(loop.qss->input(0, 6.0), 0.3);
}

TEST(ActuatorComponent, ZeroOrderHoldClipsToTheLimits) {
  Integrator1 loop;
  loop.actuators->hold(0.0, 0, 0.4);
  loop.run_to(1.0);
  EXPECT_EQ(loop.qss->input(0, 1.0), 0.4);
  EXPECT_EQ(loop.qss->input_slope(0), 0.0);
  loop.actuators->hold(1.0, 0, 7.0);
  EXPECT_EQ(loop.qss->input(0, 1.0), 1.0);
  loop.actuators->hold(1.0, 0, -7.0);
  EXPECT_EQ(loop.qss->input(0, 1.0), -1.0);
  EXPECT_NEAR(loop.qss->state(0, 1.0), 0.4, 1e-12);  // x = 0.4 t, linear: exact
}

TEST(ActuatorComponent, LimitsAreChecked) {
  Executor executor;
  Qss2Options options;
  options.dq_rel = Vector::Zero(1);
  options.dq_min = Vector::Constant(1, 1e-3);
  Qss2 qss(std::make_shared<LinearPlant>(Matrix::Zero(1, 1), Matrix::Ones(1, 1)), executor, Vector::Zero(1),
           Vector::Constant(1, 2.0), options);
  EXPECT_THROW(Actuators(qss, ActuatorLimits{Vector::Constant(1, 0.5), Vector::Constant(1, -1.0),
                                             Vector::Constant(1, 1.0)}),
               std::invalid_argument);  // u0 = 2 outside [-1, 1]
  EXPECT_THROW(Actuators(qss, ActuatorLimits{Vector::Constant(1, 0.0), Vector::Constant(1, -3.0),
                                             Vector::Constant(1, 3.0)}),
               std::invalid_argument);  // rate limit 0
}

// ---------------------------------------------------------------------------------------------
// A sampled-data controller: a proportional-derivative heading law at 10 Hz on psi'' = u,
// held by the actuators' zero-order hold. Against the exact discrete-time recursion of the
// same loop: with u constant over each period, psi_{k+1} = psi_k + h r_k + h^2/2 u_k,
// r_{k+1} = r_k + h u_k.

namespace {
class SampledHeadingLaw final : public ClosedLoopController {
 public:
  SampledHeadingLaw(Actuators& actuators, const StateSource& source, double kp, double kd)
      : actuators_(actuators), source_(source), kp_(kp), kd_(kd), x_(2) {}
  std::string name() const override { return "pd_heading_10hz"; }
  double period() const override { return 0.1; }
  void update(double time) override {
    source_.state(time, x_.data());
    const double u = -kp_ * (x_[0] - reference_) - kd_ * x_[1];
    actuators_.hold(time, 0, u);
    ++calculations_;
    times_.push_back(time);
  }
  bool has_reference(int state) const override { return state == 0; }
  void set_reference(int, double value) override { reference_ = value; }
  double reference(int) const override { return reference_; }
  void set_preset(int, double) override {}
  void input_failed(int) override {}
  std::int64_t calculations() const override { return calculations_; }
  const std::vector<double>& times() const { return times_; }

 private:
  Actuators& actuators_;
  const StateSource& source_;
  double kp_, kd_, reference_ = 0.0;
  Vector x_;
  std::int64_t calculations_ = 0;
  std::vector<double> times_;
};
}  // namespace

TEST(SampledController, PdHeadingLawThroughTheZeroOrderHold) {
  Executor executor;
  Matrix A(2, 2), B(2, 1);
  A << 0, 1, 0, 0;
  B << 0, 1;
  Qss2Options options;
  options.dq_rel = Vector::Zero(2);
  options.dq_min = Vector::Constant(2, 1e-6);
  Qss2 qss(std::make_shared<LinearPlant>(A, B), executor, Vector::Zero(2), Vector::Zero(1), options);
  Actuators actuators(qss, ActuatorLimits{Vector::Constant(1, 1.0), Vector::Constant(1, -0.5), Vector::Constant(1, 0.5)});
  TrueState source(qss);
  SampledHeadingLaw law(actuators, source, 1.0, 1.5);
  law.set_reference(0, -1.0);
  ControllerDriver driver(qss, law);
  while (executor.step(20.0)) {
  }
  // 10 Hz from t = 0: 201 calculations at 0, 0.1, ..., 20 (the one at 20 s included).
  ASSERT_EQ(law.calculations(), 201);
  for (std::size_t k = 0; k < law.times().size(); ++k) EXPECT_NEAR(law.times()[k], 0.1 * k, 1e-12);
  // The exact recursion with the same clip.
  double psi = 0.0, r = 0.0;
  const double h = 0.1;
  for (int k = 0; k < 200; ++k) {
    const double u = std::min(0.5, std::max(-0.5, -1.0 * (psi + 1.0) - 1.5 * r));
    psi += h * r + 0.5 * h * h * u;
    r += h * u;
  }
  // QSS2 integrates psi from the quantised r: its error is of the order of the quantum (1e-6)
  // times the run's length.
  EXPECT_NEAR(qss.state(0, 20.0), psi, 1e-4);
  EXPECT_NEAR(qss.state(1, 20.0), r, 1e-4);
  EXPECT_NEAR(psi, -1.0, 0.02);  // and the loop has converged
}

// ---------------------------------------------------------------------------------------------
// Guidance through the controller interface: which references and presets it sets.

namespace {
class RecordingController final : public ClosedLoopController {
 public:
  explicit RecordingController(std::vector<int> tracked) : tracked_(std::move(tracked)) {}
  std::string name() const override { return "recording"; }
  void update(double) override { ++calculations_; }
  bool has_reference(int state) const override {
    return std::find(tracked_.begin(), tracked_.end(), state) != tracked_.end();
  }
  void set_reference(int state, double value) override { references_[state] = value; }
  double reference(int state) const override { return references_.at(state); }
  void set_preset(int input, double value) override { presets_[input] = value; }
  void input_failed(int) override {}
  std::int64_t calculations() const override { return calculations_; }
  std::map<int, double> references_, presets_;

 private:
  std::vector<int> tracked_;
  std::int64_t calculations_ = 0;
};

struct NpsAtRest {
  Executor executor;
  std::unique_ptr<Qss2> qss;
  explicit NpsAtRest(double x, double y, double z) {
    Vector x0 = Vector::Zero(12);
    x0[NpsAuv::kU] = 1.2;
    x0[NpsAuv::kX] = x;
    x0[NpsAuv::kY] = y;
    x0[NpsAuv::kZ] = z;
    Vector u0 = Vector::Zero(6);
    u0[NpsAuv::kShaftSpeed] = NpsAuv::trim_rpm(1.2);
    Qss2Options options;
    options.dq_rel = Vector::Constant(12, 1e-3);
    options.dq_min = NpsAuv::default_dq_min(1e-3);
    qss = std::make_unique<Qss2>(std::make_shared<NpsAuv>(), executor, x0, u0, options);
  }
};
}  // namespace

TEST(GuidanceRoles, SetsReferencesAndTheTrimPresetByRole) {
  NpsAtRest auv(0.0, 0.0, 10.0);
  RecordingController controller({NpsAuv::kU, NpsAuv::kPsi, NpsAuv::kZ});
  GuidanceConfig config;
  config.waypoints = {{0.0, 100.0, 15.0, 1.4}};  // due east
  config.lookahead = 20.0;
  Guidance guidance(*auv.qss, controller, describe_plant({"npsauv", "", {}}), config);
  // On the leg (cross-track 0): the heading is the path angle, pi/2.
  EXPECT_NEAR(controller.references_.at(NpsAuv::kPsi), M_PI / 2, 1e-12);
  EXPECT_EQ(controller.references_.at(NpsAuv::kZ), 15.0);
  EXPECT_EQ(controller.references_.at(NpsAuv::kU), 1.4);
  EXPECT_EQ(controller.presets_.at(NpsAuv::kShaftSpeed), 2500.0 * 1.4 / M_PI);  // the trim rpm
  EXPECT_EQ(guidance.active_waypoint(), 0);
}

TEST(GuidanceRoles, SwitchesLegInsideTheCircle) {
  NpsAtRest auv(98.0, 0.0, 10.0);  // 2 m short of the first waypoint
  RecordingController controller({NpsAuv::kU, NpsAuv::kPsi, NpsAuv::kZ});
  GuidanceConfig config;
  config.waypoints = {{100.0, 0.0, 10.0, 1.5}, {100.0, -100.0, 20.0, 1.0}};
  config.acceptance_radius = 5.0;
  Guidance guidance(*auv.qss, controller, describe_plant({"npsauv", "", {}}), config);
  ASSERT_EQ(guidance.active_waypoint(), 1);
  ASSERT_EQ(guidance.reached_times().size(), 1u);
  EXPECT_NEAR(guidance.reached_distances()[0], 2.0, 1e-12);
  // The second leg starts at the first waypoint and points west (-pi/2); the vehicle is 2 m
  // behind its start on the leg's extension, cross-track 2 m... to port: along the leg's normal
  // the offset is (98 - 100) north, i.e. y_e = -(-2) sin(-pi/2)... computed by leg_frame:
  const LegFrame leg = leg_frame(100.0, 0.0, 100.0, -100.0, 98.0, 0.0);
  EXPECT_NEAR(controller.references_.at(NpsAuv::kPsi), leg.path_angle - std::atan(leg.cross_track / 20.0), 1e-12);
  EXPECT_EQ(controller.references_.at(NpsAuv::kZ), 20.0);
  EXPECT_EQ(controller.presets_.at(NpsAuv::kShaftSpeed), 2500.0 * 1.0 / M_PI);
}

TEST(GuidanceRoles, RefusesAPlantWithoutRolesAndMissingTerms) {
  NpsAtRest auv(0.0, 0.0, 10.0);
  GuidanceConfig config;
  config.waypoints = {{0.0, 100.0, 15.0, 1.4}};
  RecordingController no_depth({NpsAuv::kU, NpsAuv::kPsi});
  EXPECT_THROW(Guidance(*auv.qss, no_depth, describe_plant({"npsauv", "", {}}), config), std::invalid_argument);
  RecordingController all({NpsAuv::kU, NpsAuv::kPsi, NpsAuv::kZ});
  PlantDescriptor no_roles = describe_plant({"npsauv", "", {}});
  no_roles.roles = PlantRoles{};
  try {
    Guidance guidance(*auv.qss, all, no_roles, config);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("PlantRoles"), std::string::npos) << e.what();
  }
  config.waypoints[0].speed = 2.0;  // beyond what 1500 rpm sustain
  EXPECT_THROW(Guidance(*auv.qss, all, describe_plant({"npsauv", "", {}}), config), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------
// REMUS 100 under ODC: a 20 m depth step, a heading change of -1.0 rad at 1.5 m/s, with the NPS
// AUV's objective weights (no tuning), the inputs from the descriptor's trim.

TEST(Remus100ClosedLoop, DepthStepAndTurnConverge) {
  Scenario s = paper_scenario();
  s.plant = {"remus100", "", {}};
  s.x0 = Vector::Zero(12);
  s.x0[0] = 1.5;   // u
  s.x0[8] = 10.0;  // z
  s.u0.resize(0);
  s.u_f.resize(0);
  s.rate_limit.resize(0);
  s.lower.resize(0);
  s.upper.resize(0);
  s.P.resize(0, 0);
  s.dq_min.resize(0);
  s.objectives = {{"speed", {"u"}, {10.0}, {1.5}, {"n"}},
                  {"heading", {"psi"}, {2.0}, {-1.0}, {"delta_r"}},
                  {"depth", {"z", "q"}, {1.0, 3.0}, {30.0, 0.0}, {"delta_s"}}};
  s.t_end = 300.0;
  const ScenarioResult r = run_scenario(s);
  ASSERT_EQ(r.input_names, (std::vector<std::string>{"delta_r", "delta_s", "n"}));
  double depth_error = 0.0, heading_error = 0.0, speed_error = 0.0;
  for (std::size_t k = 0; k < r.t.size(); ++k) {
    if (r.t[k] < 200.0) continue;
    const double* x = &r.x[k * 12];
    depth_error = std::max(depth_error, std::abs(x[8] - 30.0));
    heading_error = std::max(heading_error, std::abs(x[11] + 1.0));
    speed_error = std::max(speed_error, std::abs(x[0] - 1.5));
  }
  EXPECT_LT(depth_error, 0.5);
  EXPECT_LT(heading_error, 0.02);
  EXPECT_LT(speed_error, 0.01);
  EXPECT_TRUE(r.envelope_violations.empty());
  for (std::size_t k = 0; k < r.t.size(); ++k) {  // the inputs stayed within the toolbox's limits
    EXPECT_LE(std::abs(r.u[k * 3 + 0]), 20.0 * M_PI / 180.0 + 1e-12);
    EXPECT_LE(std::abs(r.u[k * 3 + 1]), 20.0 * M_PI / 180.0 + 1e-12);
    EXPECT_LE(r.u[k * 3 + 2], 1525.0 + 1e-9);
  }
}

// ---------------------------------------------------------------------------------------------
// Another controller in the scenario's closed loop (ControllerFactory): a 10 Hz proportional
// speed law with the trim as feed-forward on the test plant, F = trim(v_r) + k (v_r - v).

namespace {
class SampledSpeedLaw final : public ClosedLoopController {
 public:
  SampledSpeedLaw(Actuators& actuators, const StateSource& source, double v_ref)
      : actuators_(actuators), source_(source), reference_(v_ref), x_(2) {}
  std::string name() const override { return "p_speed_10hz"; }
  double period() const override { return 0.1; }
  void update(double time) override {
    source_.state(time, x_.data());
    actuators_.hold(time, 0, preset_ + 2.0 * (reference_ - x_[0]));
    ++calculations_;
  }
  bool has_reference(int state) const override { return state == 0; }
  void set_reference(int, double value) override { reference_ = value; }
  double reference(int) const override { return reference_; }
  void set_preset(int, double value) override { preset_ = value; }
  void input_failed(int) override {}
  std::int64_t calculations() const override { return calculations_; }

 private:
  Actuators& actuators_;
  const StateSource& source_;
  double reference_, preset_ = 0.0;
  Vector x_;
  std::int64_t calculations_ = 0;
};
}  // namespace

TEST(TestPlant, SampledControllerThroughTheFactory) {
  register_cart();
  Scenario s = cart_scenario(0.5, 2.0);
  s.reference_changes.push_back({0.0, "speed", "v", 2.0});  // sets the preset: trim(2) = 2 N
  s.reference_changes.push_back({60.0, "speed", "v", 3.0});
  const ScenarioResult r = run_scenario(s, 0, [](Integrator&, Actuators& actuators, const StateSource& source,
                                                 const ControllerConfig&) {
    return std::make_unique<SampledSpeedLaw>(actuators, source, 2.0);
  });
  // 10 Hz over 120 s from 0: 1201 ticks, plus one update per reference change.
  EXPECT_EQ(r.control_calculations, 1201 + 2);
  const std::size_t before = 119;
  EXPECT_NEAR(r.x[before * 2], 2.0, 1e-3);  // proportional law with the exact trim: no offset
  EXPECT_NEAR(r.u[before], 2.0, 2e-3);
  EXPECT_EQ(r.u_dot[before], 0.0);  // held, not ramped
  EXPECT_NEAR(last(r, 2, 0), 3.0, 1e-3);
  EXPECT_NEAR(r.u.back(), 4.5, 2e-3);
  // Reallocations are ODC's (actuator sets): refused for another controller.
  s.reallocations.push_back({10.0, "speed", {"F"}});
  EXPECT_THROW(run_scenario(s, 0, [](Integrator&, Actuators& a, const StateSource& src, const ControllerConfig&) {
                 return std::make_unique<SampledSpeedLaw>(a, src, 2.0);
               }),
               std::invalid_argument);
}
