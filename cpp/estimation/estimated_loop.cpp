#include "estimation/estimated_loop.hpp"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace qsscontrol::estimation {

namespace {

// Slots of RigidBodyInfo::six_dof_states: [u v w p q r x y z phi theta psi].
constexpr int kV = 1, kW = 2, kP = 3, kQ = 4, kR = 5, kPhi = 9, kTheta = 10, kPsi = 11;

bool takes_current(const PlantModel& model) {
  return std::any_of(model.parameters.begin(), model.parameters.end(),
                     [](const PlantParameter& p) { return p.name == "current_speed"; });
}

void check_positive(double value, const std::string& key, const char* unit) {
  if (!(value > 0.0) || !std::isfinite(value)) {
    std::ostringstream s;
    s << key << " must be finite and > 0 " << unit << ", got " << value;
    throw std::invalid_argument(s.str());
  }
}

}  // namespace

Eigen::VectorXd default_P0(const PlantDescriptor& d) {
  Eigen::VectorXd v(d.n_states());
  for (int i = 0; i < d.n_states(); ++i) v[i] = std::pow(0.01 * d.states[i].scale, 2);
  return v;
}

Eigen::VectorXd default_Q(const PlantDescriptor& d) { return default_P0(d); }

// ---------------------------------------------------------------------------- PerturbedPlant

PerturbedPlant::PerturbedPlant(const PlantConfig& config, const TruthConfig& truth, const std::string& key)
    : config_(config), truth_(truth) {
  base_ = make_plant(config_);
  n_ = base_->n_states();
  m_ = base_->n_inputs();
  check_positive(truth_.damping_scale, key + ".damping_scale", "");
  if (!std::isfinite(truth_.ballast)) throw std::invalid_argument(key + ".ballast must be finite");
  if (!truth_.ballast_position.allFinite()) throw std::invalid_argument(key + ".ballast_position must be finite");
  const RigidBodyInfo body = describe_plant(config_).rigid_body;
  if ((truth_.damping_scale != 1.0 || truth_.ballast != 0.0) && !body.six_dof())
    throw std::invalid_argument(key + ": damping_scale and ballast need a 6-DOF vehicle's states "
                                "[u v w p q r x y z phi theta psi]; the plant " + config_.model + " has others");
  if (body.six_dof()) std::copy(body.six_dof_states.begin(), body.six_dof_states.end(), layout_);
  if (truth_.ballast != 0.0) {
    if (body.inverse_mass.rows() != 6 || body.inverse_mass.cols() != 6)
      throw std::invalid_argument(key + ".ballast: the mass matrix of the plant " + config_.model + " is not known");
    minv_ = body.inverse_mass;
    has_minv_ = true;
  }
  bias_ = Eigen::VectorXd::Zero(m_);
  const auto inputs = base_->input_names();
  for (const auto& [name, value] : truth_.input_bias) {
    const auto found = std::find(inputs.begin(), inputs.end(), name);
    if (found == inputs.end()) {
      std::string known;
      for (const auto& input : inputs) known += (known.empty() ? "" : ", ") + input;
      throw std::invalid_argument(key + ".input_bias." + name + ": the plant has no input '" + name +
                                  "' (its inputs: " + known + ")");
    }
    if (!std::isfinite(value)) throw std::invalid_argument(key + ".input_bias." + name + " must be finite");
    bias_[found - inputs.begin()] = value;
  }
  u_.resize(m_);
  x0_.resize(n_);
  f0_.resize(n_);
}

void PerturbedPlant::set_current(double speed, double direction, double vertical) {
  // The registered model takes the current as constructor parameters (the NPS AUV II computes
  // its NED vector once there): a new plant per change, at the current's own step, not per
  // evaluation.
  auto& p = config_.parameters;
  if (p["current_speed"] == speed && p["current_direction"] == direction && p["current_vertical"] == vertical) return;
  p["current_speed"] = speed;
  p["current_direction"] = direction;
  p["current_vertical"] = vertical;
  base_ = make_plant(config_);
  current_ned_[0] = speed * std::cos(direction);
  current_ned_[1] = speed * std::sin(direction);
  current_ned_[2] = vertical;
}

void PerturbedPlant::derivatives(const double* x, const double* u, double* xdot) const {
  for (int k = 0; k < m_; ++k) u_[k] = u[k] + bias_[k];
  base_->derivatives(x, u_.data(), xdot);
  if (truth_.damping_scale == 1.0 && truth_.ballast == 0.0) return;
  const double phi = x[layout_[kPhi]], theta = x[layout_[kTheta]];
  const double sf = std::sin(phi), cf = std::cos(phi), st = std::sin(theta), ct = std::cos(theta);
  if (truth_.damping_scale != 1.0) {
    // The same state with the relative sway and heave velocity and the rates at zero: what the
    // model gives then is the part that is not damping (surge, propulsion, planes, restoring).
    const double sp = std::sin(x[layout_[kPsi]]), cp = std::cos(x[layout_[kPsi]]);
    const double* c = current_ned_;
    const double uc = cp * ct * c[0] + sp * ct * c[1] - st * c[2];
    const double vc = (cp * st * sf - sp * cf) * c[0] + (cf * cp + sf * st * sp) * c[1] + ct * sf * c[2];
    const double wc = (sp * sf + cp * cf * st) * c[0] + (cf * st * sp - cp * sf) * c[1] + cf * ct * c[2];
    for (int i = 0; i < n_; ++i) x0_[i] = x[i];
    x0_[layout_[kV]] = vc;
    x0_[layout_[kW]] = wc;
    x0_[layout_[kP]] = x0_[layout_[kQ]] = x0_[layout_[kR]] = 0.0;
    base_->derivatives(x0_.data(), u_.data(), f0_.data());
    // The rotating frame's nu_c x omega is kinematics, not a force: left out of the scaled part.
    const double p = x[layout_[kP]], q = x[layout_[kQ]], r = x[layout_[kR]];
    const double kinematic[3] = {vc * r - wc * q, wc * p - uc * r, uc * q - vc * p};
    const double s = truth_.damping_scale - 1.0;
    for (int i = 0; i < 6; ++i) {
      const int k = layout_[i];
      xdot[k] += s * (xdot[k] - f0_[k] - (i < 3 ? kinematic[i] : 0.0));
    }
  }
  if (truth_.ballast != 0.0) {
    // The extra weight, down in NED, in body axes; its moment about the origin.
    Eigen::Matrix<double, 6, 1> tau;
    tau.head<3>() = truth_.ballast * Eigen::Vector3d(-st, ct * sf, ct * cf);
    tau.tail<3>() = truth_.ballast_position.cross(Eigen::Vector3d(tau.head<3>()));
    const Eigen::Matrix<double, 6, 1> a = minv_ * tau;
    for (int i = 0; i < 6; ++i) xdot[layout_[i]] += a[i];
  }
}

// ---------------------------------------------------------------------------- EstimatedLoop

namespace {

PlantConfig truth_plant_config(const PlantConfig& config, const EstimationSettings& s) {
  PlantConfig truth = config;
  if (s.has_current) {
    if (!takes_current(plant_model(config.model)))
      throw std::invalid_argument("current: the plant " + config.model + " takes no ocean current");
    truth.parameters["current_speed"] = s.current.speed.initial;
    truth.parameters["current_direction"] = s.current.direction.initial;
    truth.parameters["current_vertical"] = s.current.vertical;
  }
  return truth;
}

}  // namespace

EstimateSource source_from_name(const std::string& name) {
  if (name == "true") return EstimateSource::True;
  if (name == "ekf") return EstimateSource::Ekf;
  if (name == "raw") return EstimateSource::Raw;
  throw std::invalid_argument("estimator.source: unknown source '" + name + "'; known sources: true, ekf, raw");
}

Injection injection_from_name(const std::string& name) {
  if (name == "correct") return Injection::Correct;
  if (name == "reset") return Injection::Reset;
  throw std::invalid_argument("estimator.injection: unknown injection '" + name + "'; known: correct, reset");
}

void validate_estimation(const EstimationSettings& s, const PlantConfig& plant, const PlantDescriptor& d) {
  if (!s.enabled()) return;
  const std::string& source = s.estimator.source;
  source_from_name(source);
  injection_from_name(s.estimator.injection);
  check_positive(s.truth.step, "truth.step", "s");
  check_positive(s.estimator.true_period, "estimator.true_period", "s");
  check_positive(s.estimator.max_step, "estimator.max_step", "s");
  const int n = d.n_states();
  for (const auto& [name, values] : {std::pair<const char*, const std::vector<double>&>{"P0", s.estimator.P0},
                                     std::pair<const char*, const std::vector<double>&>{"Q", s.estimator.Q}}) {
    const std::string key = std::string("estimator.") + name;
    if (!values.empty() && values.size() != 1 && static_cast<int>(values.size()) != n)
      throw std::invalid_argument(key + ": needs one value for all states or one per state (" + std::to_string(n) +
                                  "), got " + std::to_string(values.size()));
    for (std::size_t i = 0; i < values.size(); ++i)
      if (!(values[i] >= 0.0) || !std::isfinite(values[i])) {
        std::ostringstream m;
        m << key << "[" << i << "]: a variance must be finite and >= 0, got " << values[i];
        throw std::invalid_argument(m.str());
      }
  }
  const PerturbedPlant truth(truth_plant_config(plant, s), s.truth, "truth");
  if (s.has_current) const OceanCurrent current(s.current, "current");
  std::vector<bool> angles;
  for (const auto& state : d.states) angles.push_back(state.angle);
  if (!s.sensors.sensors.empty()) const SensorSuite sensors(s.sensors, d.state_names(), angles, "sensors");
  if (source != "true" && s.sensors.sensors.empty())
    throw std::invalid_argument("estimator.source: " + source + " needs at least one [sensors.<name>] table");
}

EstimatedLoop::EstimatedLoop(const EstimationSettings& settings, const PlantConfig& plant_config,
                             std::shared_ptr<const Plant> model_plant, const PlantDescriptor& descriptor,
                             Integrator& model, ClosedLoopController& controller, const Eigen::VectorXd& x0,
                             Executor& executor, EstimationRecord& record)
    : n_(model.n_states()), m_(model.n_inputs()), model_(model), controller_(controller), executor_(executor),
      record_(record), truth_plant_(truth_plant_config(plant_config, settings), settings.truth),
      truth_source_(*this), h_(settings.truth.step), true_period_(settings.estimator.true_period) {
  const std::string& source = settings.estimator.source;
  source_ = source_from_name(source);
  reset_on_injection_ = injection_from_name(settings.estimator.injection) == Injection::Reset;
  check_positive(h_, "truth.step", "s");
  check_positive(true_period_, "estimator.true_period", "s");
  if (settings.has_current) {
    current_ = std::make_unique<OceanCurrent>(settings.current, "current");
    truth_plant_.set_current(current_->speed(), current_->direction(), current_->vertical());
  }
  std::vector<bool> angles;
  for (const auto& state : descriptor.states) angles.push_back(state.angle);
  if (!settings.sensors.sensors.empty())
    sensors_ = std::make_unique<SensorSuite>(settings.sensors, descriptor.state_names(), angles, "sensors");
  if (source_ != Source::True && !sensors_)
    throw std::invalid_argument("estimator.source = " + source + " needs at least one [sensors.<name>] table");
  if (source_ == Source::Ekf) {
    EkfConfig config;
    config.x0 = x0;
    auto diagonal = [&](const std::vector<double>& given, Eigen::VectorXd fallback) {
      if (given.empty()) return fallback;
      // One value for every state, or one per state (the Ekf names a wrong count).
      if (given.size() == 1) return Eigen::VectorXd::Constant(n_, given[0]).eval();
      return Eigen::Map<const Eigen::VectorXd>(given.data(), static_cast<Eigen::Index>(given.size())).eval();
    };
    config.P0_diagonal = diagonal(settings.estimator.P0, default_P0(descriptor));
    config.Q_diagonal = diagonal(settings.estimator.Q, default_Q(descriptor));
    config.max_step = settings.estimator.max_step;
    ekf_ = std::make_unique<Ekf>(std::move(model_plant), config, executor.now(), "estimator");
  }

  x_k_ = x0;
  x_next_ = x0;
  for (auto* v : {&u_k_, &udot_k_, &us_, &u_hold_}) v->resize(m_);
  for (auto* v : {&k1_, &k2_, &k3_, &k4_, &xs_, &partial_, &x_model_, &inject_}) v->resize(n_);
  held_ = x0;
  measured_.assign(static_cast<std::size_t>(n_), 0);
  for (int k = 0; k < m_; ++k) u_hold_[k] = model_.input(k, executor.now());
  t_k_ = t0_ = executor.now();

  record_.source = source;
  record_.n_states = n_;
  if (sensors_) record_.sensor_names = sensors_->sensor_names();

  // Attached after the controller's driver: at t0 the controller's first update comes before
  // the truth reads the inputs.
  id_ = executor.attach(*this, EventKind::Time, 3);
  executor.schedule(id_, kTruthStep, t_k_);
  if (sensors_) executor.schedule(id_, kMeasurement, sensors_->next_time());
  if (source_ == Source::True) executor.schedule(id_, kInjectTrue, t_k_ + true_period_);
}

void EstimatedLoop::on_event(int slot, double time) {
  switch (slot) {
    case kTruthStep:
      truth_step(time);
      break;
    case kMeasurement:
      measure(time);
      executor_.schedule(id_, kMeasurement, sensors_->next_time());
      break;
    case kInjectTrue: {
      truth_state(time, inject_.data());
      inject(time, inject_);
      ++injections_;
      executor_.schedule(id_, kInjectTrue, time + true_period_);
      break;
    }
    default:
      break;
  }
  record_.truth_steps = k_;
  record_.injections = injections_;
  record_.requantised = requantised_;
}

void EstimatedLoop::inputs_at(double time, double* u) const {
  const double dt = time - t_k_;
  for (int k = 0; k < m_; ++k) u[k] = u_k_[k] + udot_k_[k] * dt;
}

void EstimatedLoop::rk4(double h, const Eigen::VectorXd& x, Eigen::VectorXd& out) const {
  // Classical RK4 from (t_k, x); the inputs are the ramps read at t_k (an input event inside
  // the step is seen from the next step on: a timing error of at most one step).
  inputs_at(t_k_, us_.data());
  truth_plant_.derivatives(x.data(), us_.data(), k1_.data());
  xs_ = x + 0.5 * h * k1_;
  inputs_at(t_k_ + 0.5 * h, us_.data());
  truth_plant_.derivatives(xs_.data(), us_.data(), k2_.data());
  xs_ = x + 0.5 * h * k2_;
  truth_plant_.derivatives(xs_.data(), us_.data(), k3_.data());
  xs_ = x + h * k3_;
  inputs_at(t_k_ + h, us_.data());
  truth_plant_.derivatives(xs_.data(), us_.data(), k4_.data());
  out = x + (h / 6.0) * (k1_ + 2.0 * k2_ + 2.0 * k3_ + k4_);
}

void EstimatedLoop::truth_step(double time) {
  x_k_ = x_next_;
  t_k_ = time;
  for (int k = 0; k < m_; ++k) {
    u_k_[k] = model_.input(k, time);
    udot_k_[k] = model_.input_slope(k);
  }
  if (current_) {
    // The current held over the step at its value at t_k.
    current_->advance_to(time);
    truth_plant_.set_current(current_->speed(), current_->direction(), current_->vertical());
  }
  rk4(h_, x_k_, x_next_);
  ++k_;
  executor_.schedule(id_, kTruthStep, t0_ + static_cast<double>(k_) * h_);
  if (after_step_) after_step_(time);  // may throw (the envelope's "stop"): the step is committed
}

void EstimatedLoop::truth_state(double time, double* x) const {
  const double dt = time - t_k_;
  if (k_ == 0 || dt <= 0.0) {
    for (int i = 0; i < n_; ++i) x[i] = x_k_[i];
  } else if (dt >= h_ * (1.0 - 1e-9)) {
    for (int i = 0; i < n_; ++i) x[i] = x_next_[i];
  } else {
    rk4(dt, x_k_, partial_);
    for (int i = 0; i < n_; ++i) x[i] = partial_[i];
  }
}

void EstimatedLoop::Truth::rate(double time, double* xdot) const {
  Eigen::VectorXd x(loop_.n_), u(loop_.m_);
  loop_.truth_state(time, x.data());
  loop_.inputs_at(time, u.data());
  loop_.truth_plant_.derivatives(x.data(), u.data(), xdot);
}

void EstimatedLoop::inject(double time, const Eigen::VectorXd& x) {
  if (reset_on_injection_) {
    model_.reset_states(time, x.data());
    requantised_ += n_;
  } else {
    requantised_ += model_.correct_states(time, x.data());
  }
  controller_.update(time);
}

void EstimatedLoop::measure(double time) {
  truth_state(time, partial_.data());
  const Eigen::VectorXd x_true = partial_;
  const Measurement m = sensors_->sample(x_true.data());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::size_t first = record_.measurement_values.size();
  // The rows are stacked in the order of m.sensors, each sensor's channels together.
  for (int i = 0; i < m.size(); ++i) {
    record_.measurement_times.push_back(m.time);
    record_.measurement_states.push_back(m.states[i]);
    record_.measurement_values.push_back(m.y[i]);
    record_.innovations.push_back(nan);
    record_.innovation_variances.push_back(nan);
  }
  for (int sensor : m.sensors)
    for (std::size_t j = 0; j < sensors_->sensor_states(sensor).size(); ++j) record_.measurement_sensors.push_back(sensor);
  model_.states(time, x_model_.data());
  switch (source_) {
    case Source::Ekf: {
      // The prior is the controller's model: the QSS2 prediction from the last injected
      // estimate; the filter's own RK4 carries P (and the Jacobian's operating points).
      ekf_->predict(time, u_hold_);
      ekf_->set_state(x_model_);
      const Innovation& innovation = ekf_->update(m);
      for (int i = 0; i < m.size(); ++i) {
        record_.innovations[first + i] = innovation.nu[i];
        record_.innovation_variances[first + i] = innovation.S_diagonal[i];
      }
      record_.update_times.push_back(time);
      record_.nis.push_back(innovation.nis);
      record_.nis_dimension.push_back(innovation.dimension);
      inject_ = ekf_->state();
      inject(time, inject_);
      ++injections_;
      break;
    }
    case Source::Raw: {
      for (int i = 0; i < m.size(); ++i) {
        held_[m.states[i]] = m.y[i];
        measured_[m.states[i]] = 1;
      }
      // Every state ever measured holds its last value; the others are the model's own.
      for (int i = 0; i < n_; ++i) inject_[i] = measured_[i] ? held_[i] : x_model_[i];
      inject(time, inject_);
      ++injections_;
      break;
    }
    case Source::True:
      break;
  }
  // The inputs the filter holds until the next measurement (zero-order hold).
  for (int k = 0; k < m_; ++k) u_hold_[k] = model_.input(k, time);
}

void EstimatedLoop::record_sample(double time) {
  const std::size_t row = record_.x_model.size();
  record_.x_model.resize(row + static_cast<std::size_t>(n_));
  model_.states(time, record_.x_model.data() + row);
  if (ekf_) {
    const Eigen::MatrixXd& P = ekf_->covariance();
    for (int i = 0; i < n_; ++i) record_.sigma.push_back(std::sqrt(std::max(P(i, i), 0.0)));
  }
}

}  // namespace qsscontrol::estimation
