// A continuous-discrete extended Kalman filter on a plant's exact Jacobian.
//
// Predict: x' = f(x, u), P' = A P + P A^T + Q with A = df/dx from the plant's exact tangents
// (Plant::derivatives_and_tangents along the unit seeds of x: the dual-number Jacobian, the
// same values as jacobian_column), integrated together by classical RK4 in substeps of at most
// max_step; A is evaluated at each RK4 stage's x. Q is the continuous process-noise spectral
// density (state units^2 / s). The input u is held over a predict interval (zero-order hold,
// as the controller's samples are).
// Update: at each Measurement (sensors.hpp), y - h(x) with angle components wrapped to
// (-pi, pi], S = H P H^T + R, K = P H^T S^-1, x += K nu, P = (I - K H) P (I - K H)^T + K R K^T
// (Joseph form), and the normalised innovation squared NIS = nu^T S^-1 nu is kept.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "estimation/sensors.hpp"
#include "plant.hpp"

namespace qsscontrol::estimation {

struct EkfConfig {
  Eigen::VectorXd x0;           // initial estimate
  Eigen::VectorXd P0_diagonal;  // initial covariance (diagonal), >= 0
  Eigen::VectorXd Q_diagonal;   // process-noise spectral density (diagonal), >= 0
  double max_step = 0.02;       // s, the RK4 substep of the predict
};

struct Innovation {
  double time;
  Eigen::VectorXd nu;  // y - h(x_prior), angles wrapped
  Eigen::VectorXd S_diagonal;
  double nis;
  int dimension;
};

class Ekf {
 public:
  // Checks sizes and signs; std::invalid_argument naming "<key>.x0", "<key>.P0", "<key>.Q",
  // "<key>.max_step". The plant must have an exact Jacobian (has_jacobian()).
  Ekf(std::shared_ptr<const Plant> plant, const EkfConfig& config, double t0 = 0.0,
      const std::string& key = "estimator");

  // Propagates x and P from time() to t (>= time()) with the inputs u held.
  void predict(double t, const Eigen::VectorXd& u);
  // The measurement update at m.time, which must equal time() (predict there first).
  const Innovation& update(const Measurement& m);

  double time() const { return time_; }
  const Eigen::VectorXd& state() const { return x_; }
  const Eigen::MatrixXd& covariance() const { return P_; }
  const Innovation& last_innovation() const { return innovation_; }
  const Plant& plant() const { return *plant_; }
  std::int64_t updates() const { return updates_; }
  // Sets the estimate (a reset by the user; P unchanged unless given).
  void set_state(const Eigen::VectorXd& x);

  // (x - x_hat)^T P^-1 (x - x_hat) with angle errors wrapped.
  double nees(const Eigen::VectorXd& x_true) const;

 private:
  // xdot and Pdot at (x, P).
  void derivatives(const Eigen::VectorXd& x, const Eigen::MatrixXd& P, const Eigen::VectorXd& u,
                   Eigen::VectorXd& xdot, Eigen::MatrixXd& Pdot);

  std::shared_ptr<const Plant> plant_;
  int n_;
  Eigen::VectorXd x_, q_;
  Eigen::MatrixXd P_, A_, seeds_;
  std::vector<char> angle_;
  double max_step_, time_;
  Innovation innovation_;
  std::int64_t updates_ = 0;
  // RK4 work space (allocated once).
  Eigen::VectorXd kx_[4], xs_, column_;
  Eigen::MatrixXd kP_[4], Ps_;
};

// A plant with `extra` constant states appended (sensor biases as random walks: f = 0, their
// noise is the filter's Q). Exact Jacobian: the base plant's, padded with zeros.
class BiasAugmentedPlant final : public Plant {
 public:
  BiasAugmentedPlant(std::shared_ptr<const Plant> base, std::vector<std::string> extra_names);
  int n_states() const override { return n_ + extra_; }
  int n_inputs() const override { return m_; }
  std::string name() const override { return base_->name() + "+biases"; }
  std::vector<std::string> state_names() const override;
  std::vector<std::string> input_names() const override { return base_->input_names(); }
  bool is_angle(int state) const override { return state < n_ && base_->is_angle(state); }
  void derivatives(const double* x, const double* u, double* xdot) const override;
  bool has_jacobian() const override { return true; }
  void jacobian_column(const double* x, const double* u, int k, double* column) const override;
  void derivatives_and_tangents(const double* x, const double* u, int count, const double* seeds, double* xdot,
                                double* tangents) const override;

 private:
  std::shared_ptr<const Plant> base_;
  std::vector<std::string> extra_names_;
  int n_, m_, extra_;
  mutable Eigen::MatrixXd base_seeds_, base_tangents_;  // work space (not thread-safe)
};

// ---------------------------------------------------------------------------------------------
// A truth run and the filter on it, all in C++ (for the consistency tests and the benchmark):
// the truth is the plant integrated by RK4 with fixed step `truth_step` and a Wiener increment
// sqrt(Q h) n_k added after each step (the process noise the filter's Q describes); the sensors
// sample it; the filter starts from x0 + sqrt(P0) n and predicts with the same plant.
struct FilterRunConfig {
  Eigen::VectorXd x0, u;     // true initial state, held inputs
  EkfConfig ekf;             // ekf.x0 is ignored: the filter starts from a draw around x0
  SensorSuiteConfig sensors;
  double duration = 60.0;
  double truth_step = 0.01;  // s; the sensors' rates must put their samples on this grid
  double output_step = 1.0;  // s, NEES sampled every output_step
  std::uint64_t seed = 0;    // process noise and initial error; the sensors use sensors.seed
  // Estimate every sensor bias with a bias walk > 0 as an extra state (BiasAugmentedPlant): its
  // Q is bias_walk^2, its P0 bias_P0 (the truth's biases start at 0).
  bool estimate_biases = false;
  double bias_P0 = 1e-8;
};

struct FilterRunResult {
  int state_dimension = 0;          // of the estimated state (the plant's plus the biases)
  std::vector<std::string> state_names;
  std::vector<double> times;        // output times
  std::vector<double> nees;         // at the output times
  Eigen::MatrixXd errors;           // x_true - x_hat at the output times (rows: times; biases last)
  Eigen::MatrixXd sigmas;           // sqrt(diag P) at the output times
  std::vector<double> update_times; // every update
  std::vector<double> nis;
  std::vector<int> nis_dimension;
};

FilterRunResult run_filter(std::shared_ptr<const Plant> plant, const FilterRunConfig& config);

}  // namespace qsscontrol::estimation
