#include "controller.hpp"

#include "simd.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace qsscontrol {

QuadraticObjective::QuadraticObjective(std::string name, std::vector<int> states,
                                       std::vector<double> weights, std::vector<double> references)
    : name_(std::move(name)), states_(std::move(states)), weights_(std::move(weights)),
      references_(std::move(references)) {
  if (states_.empty()) throw std::invalid_argument("objective '" + name_ + "' has no states");
  if (weights_.size() != states_.size() || references_.size() != states_.size())
    throw std::invalid_argument("objective '" + name_ + "': states, weights and references differ in length");
  for (std::size_t i = 0; i < weights_.size(); ++i) {
    if (!(weights_[i] > 0.0) || !std::isfinite(weights_[i]))
      throw std::invalid_argument("objective '" + name_ + "': weight " + std::to_string(i) +
                                  " must be finite and > 0 (convexity)");
    if (!std::isfinite(references_[i]))
      throw std::invalid_argument("objective '" + name_ + "': reference " + std::to_string(i) + " is not finite");
  }
}

double QuadraticObjective::value(const double* x) const {
  double v = 0.0;
  for (std::size_t i = 0; i < states_.size(); ++i) {
    const double e = x[states_[i]] - references_[i];
    v += weights_[i] * e * e;
  }
  return v;
}

void QuadraticObjective::gradient(const double* x, double* E) const {
  for (std::size_t i = 0; i < states_.size(); ++i)
    E[states_[i]] += 2.0 * weights_[i] * (x[states_[i]] - references_[i]);
}

void QuadraticObjective::set_reference(int state, double reference) {
  if (!std::isfinite(reference)) throw std::invalid_argument("objective '" + name_ + "': reference is not finite");
  for (std::size_t i = 0; i < states_.size(); ++i)
    if (states_[i] == state) {
      references_[i] = reference;
      return;
    }
  throw std::invalid_argument("objective '" + name_ + "' has no term in state " + std::to_string(state));
}

double objective_directed_slope(double c, double down, double up, double curvature) {
  if (curvature > 0.0) return std::min(up, std::max(down, -c / curvature));
  return c > 0.0 ? down : (c < 0.0 ? up : 0.0);
}

namespace {

// integral_0^T e^{A s} ds v for a column-major A (column k at a + k * stride). Pieces of
// length h with x = |A|_inf h <= 4 (one piece over the AUV's usual horizons); on each the
// series sum_j A^j h^(j+1)/(j+1)! r, whose terms never grow past e^4 = 55 times the first,
// so cancellation costs at most two digits. Each term is at most
// x / (j + 1) times the one before, so once that ratio is <= 1/2 the tail is at most the last
// term taken, and the sum stops when that term is below 1e-17 of the sum. The rate r at the start of the next piece is e^{A h} r = r + A (integral
// over the piece). N > 0 fixes n at compile time (the 12-state AUV); N = 0 takes n_dynamic.
template <int N>
QSSCONTROL_INLINE void free_response_kernel(const double* a, std::ptrdiff_t stride, int n_dynamic, const double* v,
                                            double horizon, double norm, double* displacement, double* rate,
                                            double* term, double* next) {
  const int n = N > 0 ? N : n_dynamic;
  auto multiply = [&](const double* in, double* out) {  // out = A in, column by column
    for (int c = 0; c < n; ++c) out[c] = 0.0;
    for (int k = 0; k < n; ++k) {
      const double weight = in[k];
      const double* column = a + k * stride;
      for (int c = 0; c < n; ++c) out[c] += weight * column[c];
    }
  };
  auto largest = [&](const double* x) {
    double m = 0.0;
    for (int c = 0; c < n; ++c) m = std::max(m, std::abs(x[c]));
    return m;
  };
  const int pieces = std::max(1, static_cast<int>(std::ceil(norm * horizon / 4.0)));
  const double h = horizon / pieces, x = norm * h;
  for (int c = 0; c < n; ++c) {
    rate[c] = v[c];
    displacement[c] = 0.0;
  }
  for (int piece = 0; piece < pieces; ++piece) {
    // The piece's sum accumulates in `next` after the loop; `term` walks the series.
    double sum[N > 0 ? N : 1];
    double* piece_sum = N > 0 ? sum : next + n;  // the dynamic caller gives next room for 2n
    for (int c = 0; c < n; ++c) piece_sum[c] = term[c] = h * rate[c];
    for (int j = 1; j < 200; ++j) {
      if (x / (j + 1) <= 0.5 && largest(term) <= 1e-17 * largest(piece_sum)) break;
      multiply(term, next);
      const double scale = h / (j + 1);
      for (int c = 0; c < n; ++c) {
        term[c] = next[c] * scale;
        piece_sum[c] += term[c];
      }
    }
    multiply(piece_sum, next);
    for (int c = 0; c < n; ++c) {
      displacement[c] += piece_sum[c];
      rate[c] += next[c];
    }
  }
}

QSSCONTROL_SIMD_CLONES
void free_response_12(const double* a, std::ptrdiff_t stride, const double* v, double horizon, double norm,
                      double* displacement, double* work) {
  free_response_kernel<12>(a, stride, 12, v, horizon, norm, displacement, work, work + 12, work + 24);
}

QSSCONTROL_SIMD_CLONES
void free_response_n(const double* a, std::ptrdiff_t stride, int n, const double* v, double horizon, double norm,
                     double* displacement, double* work) {
  free_response_kernel<0>(a, stride, n, v, horizon, norm, displacement, work, work + n, work + 2 * n);
}

}  // namespace

void free_response_displacement(const Eigen::Ref<const Matrix>& A, const Eigen::Ref<const Vector>& v,
                                double horizon, Vector& displacement, Matrix& work) {
  const Eigen::Index n = A.rows();
  if (A.cols() != n || v.size() != n) throw std::invalid_argument("free_response_displacement: sizes differ");
  if (work.rows() != n || work.cols() != 4) work.resize(n, 4);  // rate, term, next and the piece's sum
  if (displacement.size() != n) displacement.resize(n);
  double norm = 0.0;  // |A|_inf, the largest row sum
  bool finite = true;
  for (Eigen::Index r = 0; r < n; ++r) {
    double row = 0.0;
    for (Eigen::Index c = 0; c < n; ++c) row += std::abs(A(r, c));
    finite = finite && std::isfinite(row);
    norm = std::max(norm, row);
  }
  if (!(horizon >= 0.0) || !std::isfinite(horizon))
    throw std::invalid_argument("free_response_displacement: the horizon must be finite and >= 0");
  if (!finite) {  // the caller's finiteness check on c reports it, with the time
    displacement.setConstant(std::numeric_limits<double>::quiet_NaN());
    return;
  }
  if (norm * horizon > 4e6)
    throw std::invalid_argument("free_response_displacement: |A| tau = " + std::to_string(norm * horizon) +
                                " needs more than a million pieces");
  if (n == 12)
    free_response_12(A.data(), A.outerStride(), v.data(), horizon, norm, displacement.data(), work.data());
  else
    free_response_n(A.data(), A.outerStride(), static_cast<int>(n), v.data(), horizon, norm, displacement.data(),
                    work.data());
}

ControllerConfig::Gradient gradient_point(const std::string& name) {
  if (name == "current") return ControllerConfig::Gradient::Current;
  if (name == "predicted") return ControllerConfig::Gradient::Predicted;
  throw std::invalid_argument("gradient must be 'current' or 'predicted', got '" + name + "'");
}

const char* gradient_point_name(ControllerConfig::Gradient point) {
  return point == ControllerConfig::Gradient::Current ? "current" : "predicted";
}

Horizon::Policy horizon_policy(const std::string& name) {
  if (name == "literal") return Horizon::Policy::Literal;
  if (name == "fixed") return Horizon::Policy::Fixed;
  if (name == "at_least") return Horizon::Policy::AtLeast;
  throw std::invalid_argument("horizon policy must be 'literal', 'fixed' or 'at_least', got '" + name + "'");
}

const char* horizon_policy_name(Horizon::Policy policy) {
  switch (policy) {
    case Horizon::Policy::Literal: return "literal";
    case Horizon::Policy::Fixed: return "fixed";
    case Horizon::Policy::AtLeast: return "at_least";
  }
  return "unknown";
}

Controller::Controller(Qss2& qss, ControllerConfig config) : qss_(qss), config_(std::move(config)) {
  n_ = qss.n_states();
  m_ = qss.n_inputs();
  if (config_.series_terms == 0) config_.series_terms = n_;
  validate();
  failed_.assign(m_, 0);
  const auto objectives = static_cast<Eigen::Index>(config_.objectives.size());
  gradients_.resize(objectives, n_);
  sums_.resize(objectives, n_);
  a_rows_.resize(n_, n_);
  term_.resize(n_);
  next_term_.resize(n_);
  x_bar_.resize(n_);
  gradient_point_.resize(n_);
  state_rate_.resize(n_);
  displacement_.resize(n_);
  displacement_work_.resize(n_, 4);
  new_slope_.resize(m_);
  values_.resize(m_);
  changed_.reserve(m_);
  changed_values_.reserve(m_);
  changed_slopes_.reserve(m_);
  last_c_.resize(config_.objectives.size());
  id_ = qss.executor().attach(*this, EventKind::Controller, m_ + 1);
  qss.add_observer(this);
  qss.prefetch_input_columns(true);
  qss.executor().schedule(id_, m_, qss.executor().now());
}

void Controller::validate() {
  const auto& input_names = qss_.plant().input_names();
  auto fail = [](const std::string& what) { throw std::invalid_argument("controller: " + what); };
  if (config_.objectives.empty()) fail("no objectives");
  if (config_.actuator_sets.size() != config_.objectives.size())
    fail("one actuator set per objective needed (" + std::to_string(config_.objectives.size()) + ")");
  for (auto& objective : config_.objectives)
    if (!objective) fail("an objective is null");
  set_actuator_sets(config_.actuator_sets);
  auto check_vector = [&](const Vector& v, const char* what) {
    if (v.size() != m_) fail(std::string(what) + " needs " + std::to_string(m_) + " values, got " + std::to_string(v.size()));
    if (!v.allFinite()) fail(std::string(what) + " has non-finite values");
  };
  check_vector(config_.rate_limit, "rate_limit");
  check_vector(config_.lower, "lower");
  check_vector(config_.upper, "upper");
  check_vector(config_.u_f, "u_f");
  for (int i = 0; i < m_; ++i) {
    if (!(config_.rate_limit[i] > 0.0)) fail("rate limit of " + input_names[i] + " must be > 0");
    if (!(config_.lower[i] < config_.upper[i])) fail("lower limit of " + input_names[i] + " must lie below its upper limit");
    const double u = qss_.input(i, qss_.executor().now());
    if (u < config_.lower[i] || u > config_.upper[i]) {
      std::ostringstream msg;
      msg << "initial " << input_names[i] << " = " << u << " lies outside its limits [" << config_.lower[i]
          << ", " << config_.upper[i] << "]";
      fail(msg.str());
    }
  }
  if (config_.P.rows() != m_ || config_.P.cols() != m_) fail("P must be " + std::to_string(m_) + "x" + std::to_string(m_));
  if (!config_.P.allFinite()) fail("P has non-finite entries");
  if (!config_.P.isApprox(config_.P.transpose(), 1e-12)) fail("P must be symmetric");
  Eigen::LLT<Matrix> cholesky(config_.P);
  if (cholesky.info() != Eigen::Success) fail("P must be positive definite");
  if (config_.series_terms < 1 || config_.series_terms > 200) fail("series_terms must lie in 1..200");
  if (!(config_.boundary_layer >= 0.0 && config_.boundary_layer <= ControllerConfig::kWidestBoundaryLayer))
    fail("boundary_layer must lie in [0, " + std::to_string(static_cast<int>(ControllerConfig::kWidestBoundaryLayer)) +
         "]");
  // The series is truncated at N terms, so it means nothing for horizons far beyond the
  // plant's time constants; these bounds only catch settings that cannot be meant.
  const Horizon& h = config_.horizon;
  if (!(h.length > 0.0 && h.length <= Horizon::kLongest))
    fail("horizon length must lie in (0, " + std::to_string(static_cast<int>(Horizon::kLongest)) + "] s");
  if (!(h.max_length >= h.length && h.max_length <= Horizon::kLongestCap))
    fail("horizon max_length must lie in [length, " + std::to_string(static_cast<int>(Horizon::kLongestCap)) + "] s");
}

void Controller::set_actuator_sets(std::vector<std::vector<int>> sets) {
  const auto& input_names = qss_.plant().input_names();
  if (sets.size() != config_.objectives.size())
    throw std::invalid_argument("controller: one actuator set per objective needed");
  std::vector<int> owner(m_, -1);
  for (std::size_t k = 0; k < sets.size(); ++k) {
    if (sets[k].empty())
      throw std::invalid_argument("controller: objective '" + config_.objectives[k]->name() + "' has no actuator");
    for (int i : sets[k]) {
      if (i < 0 || i >= m_) throw std::invalid_argument("controller: no input " + std::to_string(i));
      if (owner[i] >= 0)
        throw std::invalid_argument("controller: actuator sets overlap (eq. 19): " + input_names[i] +
                                    " is in the sets of '" + config_.objectives[owner[i]]->name() + "' and '" +
                                    config_.objectives[k]->name() + "'");
      if (!failed_.empty() && failed_[i])
        throw std::invalid_argument("controller: " + input_names[i] + " has failed and cannot be allocated");
      owner[i] = static_cast<int>(k);
    }
  }
  config_.actuator_sets = std::move(sets);
}

void Controller::fail_input(double time, int input, double value) {
  if (input < 0 || input >= m_) throw std::invalid_argument("controller: no input " + std::to_string(input));
  failed_[input] = 1;
  for (auto& set : config_.actuator_sets) set.erase(std::remove(set.begin(), set.end(), input), set.end());
  qss_.executor().cancel(id_, input);
  const double slope = 0.0;
  qss_.set_inputs(time, {input}, &value, &slope);
}

void Controller::set_preset(int input, double value) {
  if (input < 0 || input >= m_) throw std::invalid_argument("controller: no input " + std::to_string(input));
  if (!std::isfinite(value)) throw std::invalid_argument("controller: preset level is not finite");
  config_.u_f[input] = value;
}

double Controller::horizon(double time) const {
  const Horizon& h = config_.horizon;
  if (h.policy == Horizon::Policy::Fixed) return h.length;
  const double to_next = std::min(qss_.next_integrator_time() - time, h.max_length);
  if (h.policy == Horizon::Policy::Literal) return to_next > 0.0 ? to_next : h.length;
  return std::max(to_next, h.length);
}

Matrix Controller::gamma(const Matrix& A, const Matrix& B, double tau, int terms) {
  if (A.rows() != A.cols() || A.rows() == 0)
    throw std::invalid_argument("gamma: A must be square and non-empty, got " + std::to_string(A.rows()) + "x" +
                                std::to_string(A.cols()));
  if (B.rows() != A.rows())
    throw std::invalid_argument("gamma: B must have as many rows as A (" + std::to_string(A.rows()) + "), got " +
                                std::to_string(B.rows()));
  if (!A.allFinite() || !B.allFinite()) throw std::invalid_argument("gamma: A and B must be finite");
  if (!(tau >= 0.0) || !std::isfinite(tau)) throw std::invalid_argument("gamma: tau must be finite and >= 0");
  if (terms < 1 || terms > 200) throw std::invalid_argument("gamma: terms must lie in 1..200");
  Matrix sum = Matrix::Zero(A.rows(), B.cols());
  Matrix term = tau * B;  // A^k tau^(k+1)/(k+1)! B for k = 0
  for (int k = 0; k < terms; ++k) {
    sum += term;
    term = (A * term) * (tau / (k + 2));
  }
  return sum;
}

void Controller::after_event(Qss2&, EventKind kind, int, double time) {
  if (kind == EventKind::Integrator) solve(time);
}

void Controller::on_event(int slot, double time) {
  if (slot == m_) {
    qss_.executor().cancel(id_, m_);
    solve(time);
    return;
  }
  // The ramp reached its limit: stop exactly there.
  const int input = slot;
  const double limit = qss_.input_slope(input) > 0.0 ? config_.upper[input] : config_.lower[input];
  const double slope = 0.0;
  qss_.executor().cancel(id_, input);
  qss_.set_inputs(time, {input}, &limit, &slope);
}

void Controller::schedule_limit(int input, double time) {
  const double slope = qss_.input_slope(input);
  double when = kNever;
  if (slope > 0.0) when = time + (config_.upper[input] - qss_.input(input, time)) / slope;
  if (slope < 0.0) when = time + (config_.lower[input] - qss_.input(input, time)) / slope;
  qss_.executor().schedule(id_, input, std::max(when, time));
}

namespace {


// sum = sum_{j<terms} e A^j tau^(j+1)/(j+1)! for one row vector e, with A given row-major
// (n x n). Each next term is a sum of rows of A weighted by the current term: contiguous, no
// reduction, so it vectorises without reassociating anything. N > 0 fixes n at compile time
// (fully unrolled for the 12-state AUV); N = 0 takes it from the argument.
template <int N>
QSSCONTROL_INLINE void series_row_kernel(const double* a_rows, int n_dynamic, const double* e, double tau, int terms,
                              double* sum, double* term, double* next) {
  const int n = N > 0 ? N : n_dynamic;
  for (int c = 0; c < n; ++c) sum[c] = term[c] = tau * e[c];
  for (int j = 1; j < terms; ++j) {
    for (int c = 0; c < n; ++c) next[c] = 0.0;
    for (int k = 0; k < n; ++k) {
      const double weight = term[k];
      const double* row = a_rows + k * n;
      for (int c = 0; c < n; ++c) next[c] += weight * row[c];
    }
    const double scale = tau / (j + 1);
    for (int c = 0; c < n; ++c) {
      term[c] = next[c] * scale;
      sum[c] += term[c];
    }
  }
}

QSSCONTROL_SIMD_CLONES
void series_row_12(const double* a_rows, const double* e, double tau, int terms, double* sum) {
  alignas(64) double term[12], next[12];
  series_row_kernel<12>(a_rows, 12, e, tau, terms, sum, term, next);
}

QSSCONTROL_SIMD_CLONES
void series_row(const double* a_rows, int n, const double* e, double tau, int terms, double* sum, double* term,
                double* next) {
  series_row_kernel<0>(a_rows, n, e, tau, terms, sum, term, next);
}

}  // namespace

void Controller::solve(double time) {
  Profile* profile = qss_.profile();
  const double started = profile ? Profile::now() : 0.0;
  const double qss2_before = profile ? profile->qss2 : 0.0;
  ++calculations_;
  const double tau = horizon(time);
  last_horizon_ = tau;
  const Matrix& J = qss_.jacobian();
  const auto A = J.leftCols(n_);
  const auto B = J.rightCols(m_);
  for (int i = 0; i < n_; ++i) x_bar_[i] = qss_.quantised(i, time);
  for (int i = 0; i < m_; ++i) values_[i] = qss_.input(i, time);
  new_slope_.setZero();

  gradients_.setZero();
  // c sees the state only through E: at x_bar, for the depth objective, the error and the
  // pitch rate (z, q) but not the rate at which the error closes (w, theta), so a loop that
  // sets the slopes from it has no damping and porpoises. The gradient where the free response
  // will be after tau carries that rate. The QSS2 trajectory x(t), not its quantised copy,
  // since the quantisation error (up to dQ, 3 cm in depth at 30 m) alone keeps a cycle going.
  const double* gradient_at = x_bar_.data();
  if (config_.gradient == ControllerConfig::Gradient::Predicted) {
    for (int i = 0; i < n_; ++i) state_rate_[i] = qss_.state_derivative(i, time);
    free_response_displacement(A, state_rate_, tau, displacement_, displacement_work_);
    for (int i = 0; i < n_; ++i) gradient_point_[i] = qss_.state(i, time) + displacement_[i];
    gradient_at = gradient_point_.data();
  }
  for (std::size_t k = 0; k < config_.objectives.size(); ++k)
    config_.objectives[k]->gradient(gradient_at, gradients_.row(static_cast<Eigen::Index>(k)).data());
  // E Gamma = sum_j (E A^j) tau^(j+1)/(j+1)! B: row vectors times A, never matrix powers.
  a_rows_ = A;  // row-major copy, see series_row
  for (Eigen::Index r = 0; r < gradients_.rows(); ++r)
    if (n_ == 12)
      series_row_12(a_rows_.data(), gradients_.row(r).data(), tau, config_.series_terms, sums_.row(r).data());
    else
      series_row(a_rows_.data(), n_, gradients_.row(r).data(), tau, config_.series_terms, sums_.row(r).data(),
                 term_.data(), next_term_.data());

  for (std::size_t k = 0; k < config_.objectives.size(); ++k) {
    const auto& set = config_.actuator_sets[k];
    Vector& c = last_c_[k];
    c.resize(static_cast<Eigen::Index>(set.size()));
    for (std::size_t a = 0; a < set.size(); ++a) {
      const int i = set[a];
      double penalty = 0.0;
      for (int b : set) penalty += (values_[b] - config_.u_f[b]) * config_.P(b, i);
      c[a] = sums_.row(static_cast<Eigen::Index>(k)).dot(B.col(i)) + tau * penalty;
      if (!std::isfinite(c[a]))
        throw SimulationError("controller: c for input " + qss_.plant().input_names()[i] + " of objective '" +
                              config_.objectives[k]->name() + "' is not finite at t = " + std::to_string(time) +
                              " s (horizon " + std::to_string(tau) + " s)");
      // Bounds that respect the rate limit and keep the ramp inside the limits over tau.
      const double up = std::min(config_.rate_limit[i], (config_.upper[i] - values_[i]) / tau);
      const double down = std::max(-config_.rate_limit[i], (config_.lower[i] - values_[i]) / tau);
      // Eq. (15) keeps only the first-order part of the penalty's change over the horizon,
      // tau (u - u_f) P u_dot; the second-order part, (tau u_dot)^T P (tau u_dot) / 2, makes the
      // minimiser -c / kappa inside a layer |c_i| < kappa |bound| and the bound outside it, with
      // kappa = boundary_layer tau^2 P_ii. Its curvature over the set is bounded by tau^2 sum_b |P_bi| (Gershgorin), so that the
      // inputs stay separate problems also for a full P.
      double curvature = 0.0;
      if (config_.boundary_layer > 0.0) {
        for (int b : set) curvature += std::abs(config_.P(b, i));
        curvature *= config_.boundary_layer * tau * tau;
      }
      new_slope_[i] = objective_directed_slope(c[a], down, up, curvature);
    }
  }

  changed_.clear();
  changed_values_.clear();
  changed_slopes_.clear();
  for (int i = 0; i < m_; ++i)
    if (new_slope_[i] != qss_.input_slope(i)) {
      changed_.push_back(i);
      changed_values_.push_back(values_[i]);
      changed_slopes_.push_back(new_slope_[i]);
    }
  if (!changed_.empty()) {
    qss_.set_inputs(time, changed_, changed_values_.data(), changed_slopes_.data());
    for (int i : changed_) schedule_limit(i, time);
  }
  // The model update that the new slopes cause counts as QSS2 time, not control time.
  if (profile) profile->control += (Profile::now() - started) - (profile->qss2 - qss2_before);
}

}  // namespace qsscontrol
