// Truth and model apart: the truth is a plant of its own (perturbed, in the current),
// integrated by classical RK4 at a fixed step; the controller's model is the closed loop's QSS2
// simulation, whose events drive the controller. The sensors sample the truth; at every
// measurement (or, for the "true" source, every true_period) the corrected state is injected into
// the model's integrators (Integrator::correct_states requantises there only the states it takes
// out of their quantum band) and the controller recomputes. See docs/estimation.md, "Truth and
// model in the closed loop".
#pragma once

#include <functional>

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "control.hpp"
#include "estimation/ekf.hpp"
#include "estimation/estimation_config.hpp"
#include "estimation/ocean_current.hpp"
#include "estimation/sensors.hpp"
#include "executor.hpp"
#include "integrator.hpp"
#include "plant_descriptor.hpp"
#include "state_source.hpp"

namespace qsscontrol::estimation {

// The truth's right-hand side: a registered plant (rebuilt when the current changes) with the
// perturbations of TruthConfig applied from outside. Only f: RK4 needs no Jacobian.
class PerturbedPlant {
 public:
  // `config` is the truth's plant config (the current goes into its parameters); `key` prefixes
  // errors ("truth").
  PerturbedPlant(const PlantConfig& config, const TruthConfig& truth, const std::string& key = "truth");
  int n_states() const { return n_; }
  int n_inputs() const { return m_; }
  // A new current (NED speed and direction, vertical) for the plants that take one.
  void set_current(double speed, double direction, double vertical);
  void derivatives(const double* x, const double* u, double* xdot) const;

 private:
  PlantConfig config_;
  TruthConfig truth_;
  std::shared_ptr<Plant> base_;
  int n_ = 0, m_ = 0;
  Eigen::VectorXd bias_;
  Eigen::Matrix<double, 6, 6> minv_;  // the rigid-body + added mass inverse (ballast only)
  bool has_minv_ = false;
  // The state indices of [u v w p q r x y z phi theta psi] (the descriptor's rigid_body).
  int layout_[RigidBodyInfo::kSixDofStates] = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11};
  double current_ned_[3] = {0.0, 0.0, 0.0};
  mutable Eigen::VectorXd u_, x0_, f0_;
};

// What corrects the model ([estimator] source) and how the correction enters its integrators
// ([estimator] injection); the names as the scenario file spells them.
enum class EstimateSource { True, Ekf, Raw };
enum class Injection { Correct, Reset };
// The enum for a name; std::invalid_argument naming the key and the known names otherwise.
EstimateSource source_from_name(const std::string& name);
Injection injection_from_name(const std::string& name);

class EstimatedLoop final : public Component {
 public:
  // `model` is the controller's QSS2 simulation (started at x0), `model_plant` its plant and
  // `plant_config` the scenario's [plant]; the truth starts at x0 too.
  EstimatedLoop(const EstimationSettings& settings, const PlantConfig& plant_config,
                std::shared_ptr<const Plant> model_plant, const PlantDescriptor& descriptor, Integrator& model,
                ClosedLoopController& controller, const Eigen::VectorXd& x0, Executor& executor,
                EstimationRecord& record);

  void on_event(int slot, double time) override;

  // The truth at `time` (>= the last committed step): a partial RK4 step from it, not committed.
  void truth_state(double time, double* x) const;
  // Appends the model's state and the filter's sigmas at a sample time.
  void record_sample(double time);

  // The truth as a StateSource (what the samples record).
  class Truth final : public StateSource {
   public:
    explicit Truth(const EstimatedLoop& loop) : loop_(loop) {}
    int n_states() const override { return loop_.n_; }
    void state(double time, double* x) const override { loop_.truth_state(time, x); }
    void rate(double, double* xdot) const override;
    void quantised(double time, double* x) const override { loop_.truth_state(time, x); }

   private:
    const EstimatedLoop& loop_;
  };
  const StateSource& truth() const { return truth_source_; }
  // Called with t_k after each committed truth step (the safe envelope's check of the truth).
  void set_after_step(std::function<void(double time)> hook) { after_step_ = std::move(hook); }
  const Ekf* ekf() const { return ekf_.get(); }

 private:
  enum Slot : int { kTruthStep = 0, kMeasurement = 1, kInjectTrue = 2 };
  using Source = EstimateSource;
  void truth_step(double time);
  void rk4(double h, const Eigen::VectorXd& x, Eigen::VectorXd& out) const;
  void inputs_at(double time, double* u) const;  // the truth's inputs (the stored ramps)
  void measure(double time);
  void inject(double time, const Eigen::VectorXd& x);

  Source source_;
  int n_, m_;
  Integrator& model_;
  ClosedLoopController& controller_;
  Executor& executor_;
  EstimationRecord& record_;
  PerturbedPlant truth_plant_;
  std::unique_ptr<OceanCurrent> current_;
  std::unique_ptr<SensorSuite> sensors_;
  std::unique_ptr<Ekf> ekf_;
  Truth truth_source_;
  int id_ = -1;
  double h_, true_period_;
  std::int64_t k_ = 0, injections_ = 0, requantised_ = 0;
  bool reset_on_injection_ = false;
  // The committed truth x_k at t_k and the ramps of the inputs read there.
  double t_k_ = 0.0, t0_ = 0.0;
  Eigen::VectorXd x_k_, x_next_, u_k_, udot_k_;
  // Work space (allocated once).
  mutable Eigen::VectorXd k1_, k2_, k3_, k4_, xs_, us_, partial_;
  Eigen::VectorXd x_model_, u_hold_, held_, inject_;
  std::vector<char> measured_;
  std::function<void(double)> after_step_;
};

// Every value rule of the estimation tables, with the key in front of each message
// ("sensors.dvl.rate must be ..."); nothing when the scenario has none of them.
void validate_estimation(const EstimationSettings& settings, const PlantConfig& plant, const PlantDescriptor& descriptor);

// The default EKF diagonals from the states' scales: P0 = (0.01 scale)^2, Q = (0.01 scale)^2 / s.
Eigen::VectorXd default_P0(const PlantDescriptor& descriptor);
Eigen::VectorXd default_Q(const PlantDescriptor& descriptor);

}  // namespace qsscontrol::estimation
