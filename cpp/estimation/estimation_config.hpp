// What a scenario says about the truth, the current, the sensors and the estimator ([truth],
// [current], [sensors.<name>], [estimator]), and what such a run records. Kept apart from
// estimated_loop.hpp so that scenario.hpp can hold these values without the loop's classes.
//
// Without any of these tables (enabled() false) the run is the paper's: one QSS2 simulation is
// the plant and the controller's model at once, bit for bit as before.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "estimation/ocean_current.hpp"
#include "estimation/sensors.hpp"

namespace qsscontrol::estimation {

// How the truth differs from the controller's model (docs/estimation.md, "Truth and model").
struct TruthConfig {
  // The forces due to the velocity relative to the water in sway and heave and to the angular
  // rates (linear damping, cross-flow drag and the couplings with them) scaled by this (> 0).
  double damping_scale = 1.0;
  // A weight (N, positive: heavier) at ballast_position (m, body axes from the origin of the
  // model): an added mass that also shifts the centre of gravity. Its inertia is neglected.
  double ballast = 0.0;
  Eigen::Vector3d ballast_position = Eigen::Vector3d::Zero();
  // A fixed offset added to an input (by name) before the truth sees it (a misaligned plane).
  std::map<std::string, double> input_bias;
  double step = 0.01;  // s, the truth's fixed RK4 step
};

struct EstimatorConfig {
  // What the controller's model is corrected with: "true" (the true state, every true_period),
  // "ekf" (the EKF's estimate at every measurement) or "raw" (the measurements themselves, each
  // state holding its last measured value).
  std::string source = "true";
  std::vector<double> P0;  // initial covariance diagonal: one value per state, or empty (default)
  std::vector<double> Q;   // process-noise density diagonal (unit^2/s), one per state, or empty
  double max_step = 0.02;  // s, the EKF's RK4 substep
  double true_period = 0.05;  // s, source "true": the truth is injected this often
  // How an estimate enters the model's integrators: "correct" moves the states and requantises
  // only those it takes out of their quantum band (Integrator::correct_states), so the held
  // Jacobian stays what the events made it; "reset" requantises every state and refreshes the
  // whole Jacobian at each injection (Integrator::reset_states), as a fresh start would.
  std::string injection = "correct";
};

struct EstimationSettings {
  // Which tables the scenario has: any of them makes the truth a plant apart from the model.
  bool has_truth = false, has_current = false, has_estimator = false;
  TruthConfig truth;
  OceanCurrentConfig current;  // applies to the truth only: the controller's model has the [plant]'s
  SensorSuiteConfig sensors;
  EstimatorConfig estimator;
  bool enabled() const { return has_truth || has_current || has_estimator || !sensors.sensors.empty(); }
};

// What a run with a separate truth records besides the usual samples (whose x is then the
// truth's state).
struct EstimationRecord {
  std::string source;  // empty: no separate truth (nothing below is recorded)
  int n_states = 0;
  std::vector<double> x_model;  // (len(t), n) the controller's model (the estimate it runs on)
  std::vector<double> sigma;    // (len(t), n) sqrt(diag P) of the last update (ekf; else empty)
  // One row per measured value: time, sensor index, state index, value, innovation and its S
  // (innovation and S are NaN unless the source is "ekf").
  std::vector<std::string> sensor_names;
  std::vector<double> measurement_times, measurement_values, innovations, innovation_variances;
  std::vector<int> measurement_sensors, measurement_states;
  // One per update: time, NIS and its dimension (ekf).
  std::vector<double> update_times, nis;
  std::vector<int> nis_dimension;
  std::int64_t truth_steps = 0, injections = 0;
  std::int64_t requantised = 0;  // states requantised by the injections, summed over them
};

}  // namespace qsscontrol::estimation
