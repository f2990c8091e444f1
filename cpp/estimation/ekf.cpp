#include "estimation/ekf.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>
#include <stdexcept>

namespace qsscontrol::estimation {

namespace {

void check_vector(const Eigen::VectorXd& v, int n, bool nonnegative, const std::string& key) {
  if (v.size() != n)
    throw std::invalid_argument(key + " must have " + std::to_string(n) + " values (one per state), got " +
                                std::to_string(v.size()));
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(v[i])) throw std::invalid_argument(key + "[" + std::to_string(i) + "] must be finite");
    if (nonnegative && v[i] < 0.0) {
      std::ostringstream s;
      s << key << "[" << i << "] is a variance and must be >= 0, got " << v[i];
      throw std::invalid_argument(s.str());
    }
  }
}

}  // namespace

Ekf::Ekf(std::shared_ptr<const Plant> plant, const EkfConfig& config, double t0, const std::string& key)
    : plant_(std::move(plant)), n_(plant_ ? plant_->n_states() : 0), max_step_(config.max_step), time_(t0) {
  if (!plant_) throw std::invalid_argument(key + ": no plant");
  if (!plant_->has_jacobian())
    throw std::invalid_argument(key + ": the plant " + plant_->name() + " has no exact Jacobian");
  check_vector(config.x0, n_, false, key + ".x0");
  check_vector(config.P0_diagonal, n_, true, key + ".P0");
  check_vector(config.Q_diagonal, n_, true, key + ".Q");
  if (!(max_step_ > 0.0) || !std::isfinite(max_step_))
    throw std::invalid_argument(key + ".max_step must be finite and > 0");
  x_ = config.x0;
  q_ = config.Q_diagonal;
  P_ = config.P0_diagonal.asDiagonal();
  A_.resize(n_, n_);
  seeds_ = Eigen::MatrixXd::Zero(n_ + plant_->n_inputs(), n_);
  seeds_.topRows(n_).setIdentity();
  for (int i = 0; i < n_; ++i) angle_.push_back(plant_->is_angle(i) ? 1 : 0);
  for (auto& k : kx_) k.resize(n_);
  for (auto& k : kP_) k.resize(n_, n_);
  xs_.resize(n_);
  Ps_.resize(n_, n_);
  column_.resize(n_);
  innovation_ = {t0, {}, {}, 0.0, 0};
}

void Ekf::set_state(const Eigen::VectorXd& x) {
  check_vector(x, n_, false, "Ekf::set_state x");
  x_ = x;
}

void Ekf::derivatives(const Eigen::VectorXd& x, const Eigen::MatrixXd& P, const Eigen::VectorXd& u,
                      Eigen::VectorXd& xdot, Eigen::MatrixXd& Pdot) {
  // f and A = df/dx together: the plant's tangent passes along the n unit seeds of x (for the
  // dual-number plants a few wide passes instead of n + 1 evaluations).
  plant_->derivatives_and_tangents(x.data(), u.data(), n_, seeds_.data(), xdot.data(), A_.data());
  Pdot.noalias() = A_ * P;
  Pdot += Pdot.transpose().eval();
  Pdot.diagonal() += q_;
}

void Ekf::predict(double t, const Eigen::VectorXd& u) {
  if (u.size() != plant_->n_inputs())
    throw std::invalid_argument("Ekf::predict: u needs " + std::to_string(plant_->n_inputs()) + " values");
  if (t < time_) throw std::invalid_argument("Ekf::predict: cannot go back in time");
  const double span = t - time_;
  if (span == 0.0) return;
  const int steps = static_cast<int>(std::ceil(span / max_step_ - 1e-12));
  const double h = span / steps;
  for (int s = 0; s < steps; ++s) {
    derivatives(x_, P_, u, kx_[0], kP_[0]);
    xs_ = x_ + 0.5 * h * kx_[0];
    Ps_ = P_ + 0.5 * h * kP_[0];
    derivatives(xs_, Ps_, u, kx_[1], kP_[1]);
    xs_ = x_ + 0.5 * h * kx_[1];
    Ps_ = P_ + 0.5 * h * kP_[1];
    derivatives(xs_, Ps_, u, kx_[2], kP_[2]);
    xs_ = x_ + h * kx_[2];
    Ps_ = P_ + h * kP_[2];
    derivatives(xs_, Ps_, u, kx_[3], kP_[3]);
    x_ += (h / 6.0) * (kx_[0] + 2.0 * kx_[1] + 2.0 * kx_[2] + kx_[3]);
    P_ += (h / 6.0) * (kP_[0] + 2.0 * kP_[1] + 2.0 * kP_[2] + kP_[3]);
    P_ = 0.5 * (P_ + P_.transpose()).eval();  // keep it symmetric against rounding
  }
  time_ = t;
}

const Innovation& Ekf::update(const Measurement& m) {
  if (m.time != time_)
    throw std::invalid_argument("Ekf::update: the measurement at t = " + std::to_string(m.time) +
                                " is not at the filter's time " + std::to_string(time_) + " (predict first)");
  const int d = m.size();
  Eigen::VectorXd nu = m.y - m.h(x_);
  for (int i = 0; i < d; ++i)
    if (m.angle[i]) nu[i] = wrap_angle(nu[i]);
  const Eigen::MatrixXd H = m.H(n_);
  const Eigen::MatrixXd PHt = P_ * H.transpose();
  Eigen::MatrixXd S = H * PHt;
  S.diagonal() += m.r;
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(S);
  if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().array() > 0.0).all())
    throw std::runtime_error("Ekf::update: the innovation covariance is not positive definite at t = " +
                             std::to_string(m.time));
  const Eigen::MatrixXd K = ldlt.solve(PHt.transpose()).transpose();
  x_ += K * nu;
  Eigen::MatrixXd IKH = -K * H;
  IKH.diagonal().array() += 1.0;
  P_ = IKH * P_ * IKH.transpose() + K * m.r.asDiagonal() * K.transpose();
  innovation_ = {m.time, nu, S.diagonal(), nu.dot(ldlt.solve(nu)), d};
  ++updates_;
  return innovation_;
}

double Ekf::nees(const Eigen::VectorXd& x_true) const {
  Eigen::VectorXd e = x_true - x_;
  for (int i = 0; i < n_; ++i)
    if (angle_[i]) e[i] = wrap_angle(e[i]);
  return e.dot(P_.ldlt().solve(e));
}

// ---------------------------------------------------------------------------------------------

BiasAugmentedPlant::BiasAugmentedPlant(std::shared_ptr<const Plant> base, std::vector<std::string> extra_names)
    : base_(std::move(base)), extra_names_(std::move(extra_names)) {
  if (!base_ || !base_->has_jacobian()) throw std::invalid_argument("BiasAugmentedPlant: needs a plant with a Jacobian");
  n_ = base_->n_states();
  m_ = base_->n_inputs();
  extra_ = static_cast<int>(extra_names_.size());
}

std::vector<std::string> BiasAugmentedPlant::state_names() const {
  std::vector<std::string> names = base_->state_names();
  names.insert(names.end(), extra_names_.begin(), extra_names_.end());
  return names;
}

void BiasAugmentedPlant::derivatives(const double* x, const double* u, double* xdot) const {
  base_->derivatives(x, u, xdot);
  std::fill(xdot + n_, xdot + n_ + extra_, 0.0);
}

void BiasAugmentedPlant::jacobian_column(const double* x, const double* u, int k, double* column) const {
  std::fill(column, column + n_ + extra_, 0.0);
  if (k < n_)
    base_->jacobian_column(x, u, k, column);
  else if (k >= n_ + extra_)
    base_->jacobian_column(x, u, k - extra_, column);
}

void BiasAugmentedPlant::derivatives_and_tangents(const double* x, const double* u, int count, const double* seeds,
                                                  double* xdot, double* tangents) const {
  const int z = n_ + extra_ + m_, zb = n_ + m_, na = n_ + extra_;
  base_seeds_.resize(zb, count);
  base_tangents_.resize(n_, count);
  for (int j = 0; j < count; ++j) {
    for (int i = 0; i < n_; ++i) base_seeds_(i, j) = seeds[j * z + i];
    for (int i = 0; i < m_; ++i) base_seeds_(n_ + i, j) = seeds[j * z + na + i];
  }
  base_->derivatives_and_tangents(x, u, count, base_seeds_.data(), xdot, base_tangents_.data());
  std::fill(xdot + n_, xdot + na, 0.0);
  for (int j = 0; j < count; ++j) {
    for (int i = 0; i < n_; ++i) tangents[j * na + i] = base_tangents_(i, j);
    for (int i = n_; i < na; ++i) tangents[j * na + i] = 0.0;
  }
}

// ---------------------------------------------------------------------------------------------

FilterRunResult run_filter(std::shared_ptr<const Plant> plant, const FilterRunConfig& config) {
  const int n = plant->n_states();
  if (config.x0.size() != n || config.u.size() != plant->n_inputs())
    throw std::invalid_argument("run_filter: x0 or u has the wrong size");
  if (!(config.truth_step > 0.0) || !(config.duration > 0.0) || !(config.output_step > 0.0))
    throw std::invalid_argument("run_filter: truth_step, duration and output_step must be > 0");
  std::mt19937_64 rng(config.seed);
  std::normal_distribution<double> normal(0.0, 1.0);

  std::vector<bool> angles(n);
  for (int i = 0; i < n; ++i) angles[i] = plant->is_angle(i);
  SensorSuite sensors(config.sensors, plant->state_names(), angles);

  // The filter's model: the plant, or the plant with the sensor biases appended.
  EkfConfig ekf_config = config.ekf;
  std::shared_ptr<const Plant> model = plant;
  if (config.estimate_biases) {
    std::vector<std::string> names;
    const Eigen::VectorXd q = sensors.estimate_biases(n, plant->state_names(), &names);
    const auto nb = q.size();
    model = std::make_shared<BiasAugmentedPlant>(plant, names);
    ekf_config.P0_diagonal.conservativeResize(n + nb);
    ekf_config.P0_diagonal.tail(nb).setConstant(config.bias_P0);
    ekf_config.Q_diagonal.conservativeResize(n + nb);
    ekf_config.Q_diagonal.tail(nb) = q;
  }
  const int na = model->n_states();
  ekf_config.x0 = Eigen::VectorXd::Zero(na);
  ekf_config.x0.head(n) = config.x0;
  if (config.ekf.P0_diagonal.size() != n)
    throw std::invalid_argument("estimator.P0 must have " + std::to_string(n) + " values (one per state)");
  for (int i = 0; i < na; ++i) ekf_config.x0[i] += std::sqrt(std::max(ekf_config.P0_diagonal[i], 0.0)) * normal(rng);
  Ekf ekf(model, ekf_config);

  const double h = config.truth_step;
  const auto total = static_cast<std::int64_t>(std::llround(config.duration / h));
  const auto output_every = std::max<std::int64_t>(1, std::llround(config.output_step / h));
  Eigen::VectorXd x = config.x0, k1(n), k2(n), k3(n), k4(n), xs(n), truth(na);
  const Eigen::VectorXd noise_scale = (config.ekf.Q_diagonal.head(n) * h).cwiseSqrt();
  const Eigen::VectorXd& u = config.u;

  FilterRunResult out;
  out.state_dimension = na;
  out.state_names = model->state_names();
  const auto rows = static_cast<Eigen::Index>(total / output_every + 1);
  out.errors.resize(rows, na);
  out.sigmas.resize(rows, na);
  Eigen::Index row = 0;
  for (std::int64_t k = 0; k <= total; ++k) {
    const double t = static_cast<double>(k) * h;
    // Every sample due at this grid time (the sensors' times are multiples of h, to rounding).
    while (sensors.next_time() <= t + 1e-9 * h) {
      if (sensors.next_time() < t - 1e-9 * h)
        throw std::invalid_argument("run_filter: a sensor sample at t = " + std::to_string(sensors.next_time()) +
                                    " s is not on the truth grid of step " + std::to_string(h) +
                                    " s (choose rates and offsets that put every sample on it)");
      Measurement m = sensors.sample(x.data());
      m.time = t;
      ekf.predict(t, u);
      const Innovation& inn = ekf.update(m);
      out.update_times.push_back(t);
      out.nis.push_back(inn.nis);
      out.nis_dimension.push_back(inn.dimension);
    }
    if (k % output_every == 0) {
      ekf.predict(t, u);
      out.times.push_back(t);
      truth.head(n) = x;
      if (na > n) truth.tail(na - n) = sensors.estimated_bias_values();
      out.nees.push_back(ekf.nees(truth));
      Eigen::VectorXd e = truth - ekf.state();
      for (int i = 0; i < n; ++i)
        if (plant->is_angle(i)) e[i] = wrap_angle(e[i]);
      out.errors.row(row) = e.transpose();
      out.sigmas.row(row) = ekf.covariance().diagonal().cwiseSqrt().transpose();
      ++row;
    }
    if (k == total) break;
    plant->derivatives(x.data(), u.data(), k1.data());
    xs = x + 0.5 * h * k1;
    plant->derivatives(xs.data(), u.data(), k2.data());
    xs = x + 0.5 * h * k2;
    plant->derivatives(xs.data(), u.data(), k3.data());
    xs = x + h * k3;
    plant->derivatives(xs.data(), u.data(), k4.data());
    x += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    for (int i = 0; i < n; ++i) x[i] += noise_scale[i] * normal(rng);
  }
  out.errors.conservativeResize(row, na);
  out.sigmas.conservativeResize(row, na);
  return out;
}

}  // namespace qsscontrol::estimation
