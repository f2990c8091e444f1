#include "controllers/odc/odc_controller.hpp"

#include "simd.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>

namespace qsscontrol {

QuadraticObjective::QuadraticObjective(std::string name, std::vector<int> states,
                                       std::vector<double> weights, std::vector<double> references,
                                       std::vector<bool> angles)
    : name_(std::move(name)), states_(std::move(states)), weights_(std::move(weights)),
      references_(std::move(references)), angles_(std::move(angles)) {
  if (states_.empty()) throw std::invalid_argument("objective '" + name_ + "' has no states");
  if (weights_.size() != states_.size() || references_.size() != states_.size())
    throw std::invalid_argument("objective '" + name_ + "': states, weights and references differ in length");
  if (angles_.empty()) angles_.assign(states_.size(), false);
  if (angles_.size() != states_.size())
    throw std::invalid_argument("objective '" + name_ + "': one angle flag per term needed");
  for (std::size_t i = 0; i < weights_.size(); ++i) {
    if (!(weights_[i] > 0.0) || !std::isfinite(weights_[i]))
      throw std::invalid_argument("objective '" + name_ + "': weight " + std::to_string(i) +
                                  " must be finite and > 0 (convexity)");
    if (!std::isfinite(references_[i]))
      throw std::invalid_argument("objective '" + name_ + "': reference " + std::to_string(i) + " is not finite");
    if (angles_[i]) references_[i] = wrap_angle(references_[i]);
  }
}

double QuadraticObjective::error(std::size_t i, const double* x) const {
  const double e = x[states_[i]] - references_[i];
  // The shortest turn: e and e +- 2 pi are the same heading.
  return angles_[i] ? wrap_angle(e) : e;
}

double QuadraticObjective::value(const double* x) const {
  double v = 0.0;
  for (std::size_t i = 0; i < states_.size(); ++i) {
    const double e = error(i, x);
    v += weights_[i] * e * e;
  }
  return v;
}

void QuadraticObjective::gradient(const double* x, double* E) const {
  // d/dx of w wrap(x - r)^2 is 2 w wrap(x - r) wherever the wrap is continuous (all but the
  // single direction half a turn away, where either turn is as short).
  for (std::size_t i = 0; i < states_.size(); ++i) E[states_[i]] += 2.0 * weights_[i] * error(i, x);
}

void QuadraticObjective::set_reference(int state, double reference) {
  if (!std::isfinite(reference)) throw std::invalid_argument("objective '" + name_ + "': reference is not finite");
  for (std::size_t i = 0; i < states_.size(); ++i)
    if (states_[i] == state) {
      references_[i] = angles_[i] ? wrap_angle(reference) : reference;
      return;
    }
  throw std::invalid_argument("objective '" + name_ + "' has no term in state " + std::to_string(state));
}

double objective_directed_slope(double c, double down, double up, double curvature) {
  if (curvature > 0.0) return std::min(up, std::max(down, -c / curvature));
  return c > 0.0 ? down : (c < 0.0 ? up : 0.0);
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
  if (name == "adaptive") return Horizon::Policy::Adaptive;
  throw std::invalid_argument("horizon policy must be 'adaptive', 'literal', 'fixed' or 'at_least', got '" + name + "'");
}

const char* horizon_policy_name(Horizon::Policy policy) {
  switch (policy) {
    case Horizon::Policy::Literal: return "literal";
    case Horizon::Policy::Fixed: return "fixed";
    case Horizon::Policy::AtLeast: return "at_least";
    case Horizon::Policy::Adaptive: return "adaptive";
  }
  return "unknown";
}

// The stand-alone form's parts.
struct OdcController::Owned {
  Owned(Integrator& integrator, const ControllerConfig& config)
      : actuators(integrator, ActuatorLimits{config.rate_limit, config.lower, config.upper}), source(integrator) {}
  Actuators actuators;
  TrueState source;
  std::unique_ptr<ControllerDriver> driver;
};

OdcController::OdcController(Integrator& integrator, ControllerConfig config)
    // A copy for the delegated constructor: the order in which arguments are evaluated is
    // unspecified, so `config` must not be moved from while Owned still reads its limits.
    // The controller's own checks first, so that a refused config attaches no actuators to
    // the executor (the comma sequences them before Owned is built).
    : OdcController(integrator, (validate(integrator, config, nullptr), std::make_unique<Owned>(integrator, config)),
                    ControllerConfig(config)) {}

OdcController::OdcController(Integrator& integrator, std::unique_ptr<Owned> owned, ControllerConfig config)
    : OdcController(integrator, owned->actuators, owned->source, std::move(config)) {
  owned_ = std::move(owned);
  owned_->driver = std::make_unique<ControllerDriver>(integrator, *this);
}

OdcController::~OdcController() = default;

OdcController::OdcController(Integrator& integrator, Actuators& actuators, const StateSource& source,
                             ControllerConfig config)
    : qss_(integrator), actuators_(actuators), source_(source), config_(std::move(config)) {
  n_ = integrator.n_states();
  m_ = integrator.n_inputs();
  if (source.n_states() != n_) throw std::invalid_argument("controller: the state source has another number of states");
  if (actuators.n_inputs() != m_) throw std::invalid_argument("controller: the actuators have another number of inputs");
  validate(integrator, config_, &actuators);
  const auto objectives = static_cast<Eigen::Index>(config_.objectives.size());
  gradients_.resize(objectives, n_);
  sums_.resize(objectives, n_);
  a_rows_.resize(n_, n_);
  term_.resize(n_);
  next_term_.resize(n_);
  x_bar_.resize(n_);
  gradient_point_.resize(n_);
  state_rate_.resize(n_);
  x_now_.resize(n_);
  new_slope_.resize(m_);
  values_.resize(m_);
  changed_.reserve(m_);
  changed_values_.reserve(m_);
  changed_slopes_.reserve(m_);
  last_c_.resize(config_.objectives.size());
  last_horizons_.assign(config_.objectives.size(), 0.0);
  multiples_.assign(m_, 1);
  input_tau_.assign(m_, 0.0);
  input_effect_.assign(m_, 0.0);
  row_scratch_.resize(n_);
  // The exact Gamma and the predicted gradient both come from one ladder of rows e_t W(tau),
  // W(tau) = int_0^tau e^{A s} ds: one unit row per state that is a term of some objective
  // (shared between objectives), so that e_k W(tau) b_i is the gradient's combination of those
  // rows and the free response of each term state after tau is x_t + e_t W(tau) x_dot. An
  // objective that declares no terms makes every state a unit row and adds a row of its own
  // gradient (at x_bar) for the adaptive sign rule.
  std::vector<int> row_of_state(n_, -1);
  auto unit_row = [&](int state) {
    if (row_of_state[state] < 0) {
      row_of_state[state] = static_cast<int>(unit_states_.size());
      unit_states_.push_back(state);
    }
    return row_of_state[state];
  };
  term_rows_.assign(config_.objectives.size(), {});
  effect_rows_.assign(config_.objectives.size(), {});
  own_row_.assign(config_.objectives.size(), -1);
  for (std::size_t k = 0; k < config_.objectives.size(); ++k)
    for (int state : config_.objectives[k]->term_states()) {
      if (state < 0 || state >= n_) throw std::invalid_argument("controller: objective term in no state");
      term_rows_[k].push_back(unit_row(state));
    }
  for (std::size_t k = 0; k < config_.objectives.size(); ++k)
    if (term_rows_[k].empty())
      for (int state = 0; state < n_; ++state) effect_rows_[k].push_back(unit_row(state));
    else
      effect_rows_[k] = term_rows_[k];
  if (config_.envelope_guard)
    for (const EnvelopeRule& rule : integrator.plant().safe_envelope())
      if (rule.state >= 0 && rule.state < n_) guards_.push_back({unit_row(rule.state), rule.lower, rule.upper});
  guard_direction_.assign(m_, 0);
  guard_effect_.assign(m_, 0.0);
  guard_predicted_.assign(m_, 0.0);
  int rows = static_cast<int>(unit_states_.size());
  for (std::size_t k = 0; k < config_.objectives.size(); ++k)
    if (term_rows_[k].empty()) {
      own_row_[k] = rows++;
      term_rows_[k].push_back(own_row_[k]);
    }
  ladder_rows_ = RowMajorMatrix::Zero(rows, n_);
  for (std::size_t r = 0; r < unit_states_.size(); ++r) ladder_rows_(static_cast<Eigen::Index>(r), unit_states_[r]) = 1.0;
  ladder_ = GammaLadder(n_, rows);
  rows_at_.resize(rows, n_);
  integrator.prefetch_input_columns(true);
}

void OdcController::start(double) {}

QuadraticObjective* OdcController::term_objective(int state) const {
  for (const auto& objective : config_.objectives)
    if (auto* quadratic = dynamic_cast<QuadraticObjective*>(objective.get()))
      if (std::find(quadratic->states().begin(), quadratic->states().end(), state) != quadratic->states().end())
        return quadratic;
  return nullptr;
}

bool OdcController::has_reference(int state) const { return term_objective(state) != nullptr; }

void OdcController::set_reference(int state, double value) {
  QuadraticObjective* objective = term_objective(state);
  if (!objective) throw std::invalid_argument("controller: no objective has a term in state " + std::to_string(state));
  objective->set_reference(state, value);
}

double OdcController::reference(int state) const {
  const QuadraticObjective* objective = term_objective(state);
  if (!objective) throw std::invalid_argument("controller: no objective has a term in state " + std::to_string(state));
  for (std::size_t i = 0; i < objective->states().size(); ++i)
    if (objective->states()[i] == state) return objective->references()[i];
  return 0.0;  // not reached: term_objective found the term
}

void OdcController::set_reference(int objective, int state, double value) {
  if (objective < 0 || objective >= static_cast<int>(config_.objectives.size()))
    throw std::invalid_argument("controller: no objective " + std::to_string(objective));
  auto* quadratic = dynamic_cast<QuadraticObjective*>(config_.objectives[static_cast<std::size_t>(objective)].get());
  if (!quadratic) throw std::invalid_argument("controller: objective " + std::to_string(objective) + " has no references");
  quadratic->set_reference(state, value);
}

void OdcController::validate(const Integrator& integrator, const ControllerConfig& config, const Actuators* actuators) {
  const int m = integrator.n_inputs();
  auto fail = [](const std::string& what) { throw std::invalid_argument("controller: " + what); };
  if (config.objectives.empty()) fail("no objectives");
  if (config.actuator_sets.size() != config.objectives.size())
    fail("one actuator set per objective needed (" + std::to_string(config.objectives.size()) + ")");
  for (auto& objective : config.objectives)
    if (!objective) fail("an objective is null");
  check_sets(integrator, config, config.actuator_sets, actuators);
  auto check_vector = [&](const Vector& v, const char* what) {
    if (v.size() != m) fail(std::string(what) + " needs " + std::to_string(m) + " values, got " + std::to_string(v.size()));
    if (!v.allFinite()) fail(std::string(what) + " has non-finite values");
  };
  // The rate and saturation limits and the initial inputs are the actuators' to check.
  check_vector(config.u_f, "u_f");
  if (config.P.rows() != m || config.P.cols() != m) fail("P must be " + std::to_string(m) + "x" + std::to_string(m));
  if (!config.P.allFinite()) fail("P has non-finite entries");
  if (!config.P.isApprox(config.P.transpose(), 1e-12)) fail("P must be symmetric");
  Eigen::LLT<Matrix> cholesky(config.P);
  if (cholesky.info() != Eigen::Success) fail("P must be positive definite");
  if (config.series_terms < 0 || config.series_terms > 200)
    fail("series_terms must be 0 (exact Gamma) or lie in 1..200");
  if (config.series_terms > 0 && config.horizon.policy == Horizon::Policy::Adaptive)
    fail("the adaptive horizon needs the exact Gamma (series_terms = 0)");
  if (!(config.boundary_layer >= 0.0 && config.boundary_layer <= ControllerConfig::kWidestBoundaryLayer))
    fail("boundary_layer must lie in [0, " + std::to_string(static_cast<int>(ControllerConfig::kWidestBoundaryLayer)) +
         "]");
  // Gamma is exact for any horizon; these bounds only catch settings that cannot be meant.
  const Horizon& h = config.horizon;
  if (!(h.length > 0.0 && h.length <= Horizon::kLongest))
    fail("horizon length must lie in (0, " + std::to_string(static_cast<int>(Horizon::kLongest)) + "] s");
  if (!(h.max_length >= h.length && h.max_length <= Horizon::kLongestCap))
    fail("horizon max_length must lie in [length, " + std::to_string(static_cast<int>(Horizon::kLongestCap)) + "] s");
  if (h.policy == Horizon::Policy::Adaptive && h.max_length > Horizon::kWidestGrid * h.length)
    fail("the adaptive horizon's grid from length to max_length doubles at most 40 times (max_length <= 2^40 length)");
}

void OdcController::set_actuator_sets(std::vector<std::vector<int>> sets) {
  check_sets(qss_, config_, sets, &actuators_);
  config_.actuator_sets = std::move(sets);
}

void OdcController::check_sets(const Integrator& integrator, const ControllerConfig& config,
                               const std::vector<std::vector<int>>& sets, const Actuators* actuators) {
  const auto input_names = integrator.plant().input_names();
  const int m = integrator.n_inputs();
  if (sets.size() != config.objectives.size())
    throw std::invalid_argument("controller: one actuator set per objective needed");
  std::vector<int> owner(m, -1);
  for (std::size_t k = 0; k < sets.size(); ++k) {
    if (sets[k].empty())
      throw std::invalid_argument("controller: objective '" + config.objectives[k]->name() + "' has no actuator");
    for (int i : sets[k]) {
      if (i < 0 || i >= m) throw std::invalid_argument("controller: no input " + std::to_string(i));
      if (owner[i] >= 0)
        throw std::invalid_argument("controller: actuator sets overlap (eq. 19): " + input_names[i] +
                                    " is in the sets of '" + config.objectives[owner[i]]->name() + "' and '" +
                                    config.objectives[k]->name() + "'");
      if (actuators && actuators->failed(i))
        throw std::invalid_argument("controller: " + input_names[i] + " has failed and cannot be allocated");
      owner[i] = static_cast<int>(k);
    }
  }
}

void OdcController::fail_input(double time, int input, double value) {
  actuators_.fail(time, input, value);
  input_failed(input);
}

void OdcController::input_failed(int input) {
  if (input < 0 || input >= m_) throw std::invalid_argument("controller: no input " + std::to_string(input));
  for (auto& set : config_.actuator_sets) set.erase(std::remove(set.begin(), set.end(), input), set.end());
}

void OdcController::set_preset(int input, double value) {
  if (input < 0 || input >= m_) throw std::invalid_argument("controller: no input " + std::to_string(input));
  if (!std::isfinite(value)) throw std::invalid_argument("controller: preset level is not finite");
  config_.u_f[input] = value;
}

double OdcController::horizon(double time) const {
  const Horizon& h = config_.horizon;
  if (h.policy == Horizon::Policy::Fixed) return h.length;
  if (h.policy == Horizon::Policy::Adaptive) return last_horizon_;
  const double to_next = std::min(qss_.next_integrator_time() - time, h.max_length);
  if (h.policy == Horizon::Policy::Literal) return to_next > 0.0 ? to_next : h.length;
  return std::max(to_next, h.length);
}

Matrix OdcController::gamma(const Matrix& A, const Matrix& B, double tau, int terms) {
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

namespace {

// Z = X Y for row-major n x n matrices: row i of Z is the sum of the rows of Y weighted by row
// i of X, accumulated in a local row (registers for n = 12) without reductions, so it
// vectorises (see series_row_kernel). Z must not alias X or Y.
template <int N>
QSSCONTROL_INLINE void matrix_product(const double* __restrict X, const double* __restrict Y, double* __restrict Z,
                                      int n_dynamic) {
  const int n = N > 0 ? N : n_dynamic;
  constexpr int kRow = N > 0 ? N : 64;
  for (int i = 0; i < n; ++i) {
    if (N > 0 || n <= kRow) {
      double acc[kRow];
      for (int c = 0; c < n; ++c) acc[c] = 0.0;
      for (int k = 0; k < n; ++k) {
        const double weight = X[i * n + k];
        if (weight == 0.0) continue;  // the AUV's A and Phi are a third zeros (no x, y, z feedback)
        const double* y = Y + k * n;
        for (int c = 0; c < n; ++c) acc[c] += weight * y[c];
      }
      for (int c = 0; c < n; ++c) Z[i * n + c] = acc[c];
    } else {
      double* z = Z + i * n;
      for (int c = 0; c < n; ++c) z[c] = 0.0;
      for (int k = 0; k < n; ++k) {
        const double weight = X[i * n + k];
        const double* y = Y + k * n;
        for (int c = 0; c < n; ++c) z[c] += weight * y[c];
      }
    }
  }
}

// out = r Y for a row r and a row-major n x n Y; out must not alias r or Y.
template <int N>
QSSCONTROL_INLINE void row_product(const double* __restrict r, const double* __restrict Y, double* __restrict out,
                                   int n_dynamic) {
  const int n = N > 0 ? N : n_dynamic;
  for (int c = 0; c < n; ++c) out[c] = 0.0;
  for (int k = 0; k < n; ++k) {
    const double weight = r[k];
    const double* y = Y + k * n;
    for (int c = 0; c < n; ++c) out[c] += weight * y[c];
  }
}

// The same two products for n = 12 in explicit 4-wide vectors (GCC's vector extension: one
// AVX2 register in the avx2 clone, two SSE2 ones in the baseline), three rows at a time: one
// loaded row of Y feeds nine independent accumulators. One row at a time is a chain of 12
// dependent additions per lane, latency-bound; nine chains keep the adders busy. Every entry is
// the same sum, in the same order, of the same products as the loops above give (a skipped
// zero weight is skipped here too), so the results are the same bit for bit.
using V4 = double __attribute__((vector_size(32)));

// By reference: a 32-byte vector passed or returned by value changes the ABI without AVX
// (-Wpsabi), even where it is inlined.
QSSCONTROL_INLINE void load4(V4& v, const double* p) { __builtin_memcpy(&v, p, sizeof v); }
QSSCONTROL_INLINE void store4(double* p, const V4& v) { __builtin_memcpy(p, &v, sizeof v); }

// Z = X Y, X rows x 12, Y 12 x 12, all row-major; SkipZeros as matrix_product (true) or
// row_product (false).
template <bool SkipZeros>
QSSCONTROL_INLINE void rows_times_12(const double* __restrict X, int row_count, const double* __restrict Y,
                                     double* __restrict Z) {
  const std::ptrdiff_t rows = row_count;
  std::ptrdiff_t i = 0;
  for (; i + 3 <= rows; i += 3) {
    const double* x0 = X + i * 12;
    const double* x1 = x0 + 12;
    const double* x2 = x1 + 12;
    V4 a0 = {0, 0, 0, 0}, a1 = a0, a2 = a0, b0 = a0, b1 = a0, b2 = a0, c0 = a0, c1 = a0, c2 = a0;
    for (int k = 0; k < 12; ++k) {
      const double w0 = x0[k], w1 = x1[k], w2 = x2[k];
      if (SkipZeros && w0 == 0.0 && w1 == 0.0 && w2 == 0.0) continue;
      V4 y0, y1, y2;
      load4(y0, Y + k * 12), load4(y1, Y + k * 12 + 4), load4(y2, Y + k * 12 + 8);
      if (!SkipZeros || w0 != 0.0) {
        a0 += w0 * y0;
        a1 += w0 * y1;
        a2 += w0 * y2;
      }
      if (!SkipZeros || w1 != 0.0) {
        b0 += w1 * y0;
        b1 += w1 * y1;
        b2 += w1 * y2;
      }
      if (!SkipZeros || w2 != 0.0) {
        c0 += w2 * y0;
        c1 += w2 * y1;
        c2 += w2 * y2;
      }
    }
    double* z = Z + i * 12;
    store4(z, a0), store4(z + 4, a1), store4(z + 8, a2);
    store4(z + 12, b0), store4(z + 16, b1), store4(z + 20, b2);
    store4(z + 24, c0), store4(z + 28, c1), store4(z + 32, c2);
  }
  double* z = Z + i * 12;
  for (const double* x0 = X + i * 12; x0 != X + rows * 12; x0 += 12, z += 12) {
    V4 a0 = {0, 0, 0, 0}, a1 = a0, a2 = a0;
    for (int k = 0; k < 12; ++k) {
      const double w0 = x0[k];
      if (SkipZeros && w0 == 0.0) continue;
      V4 y0, y1, y2;
      load4(y0, Y + k * 12), load4(y1, Y + k * 12 + 4), load4(y2, Y + k * 12 + 8);
      a0 += w0 * y0;
      a1 += w0 * y1;
      a2 += w0 * y2;
    }
    store4(z, a0), store4(z + 4, a1), store4(z + 8, a2);
  }
}

template <int N>
QSSCONTROL_INLINE void square_product(const double* __restrict X, const double* __restrict Y, double* __restrict Z,
                                      int n) {
  if constexpr (N == 12)
    rows_times_12<true>(X, 12, Y, Z);
  else
    matrix_product<N>(X, Y, Z, n);
}

// out_r = r_r Y for `rows` rows (row-major rows x n), each as row_product gives it.
template <int N>
QSSCONTROL_INLINE void rows_product(const double* __restrict r, int rows, const double* __restrict Y,
                                    double* __restrict out, int n) {
  if constexpr (N == 12) {
    rows_times_12<false>(r, rows, Y, out);
  } else {
    for (int i = 0; i < rows; ++i) row_product<N>(r + i * n, Y, out + i * n, n);
  }
}

// Taylor terms for ||A h||_1 = theta <= 1/8: the first term left out, theta^(K+1)/(K+1)!,
// below 1e-17, a tenth of the rounding of the sum.
int taylor_terms(double theta) {
  int terms = 1;
  double left_out = theta * theta / 2.0;
  while (left_out > 1e-17 && terms < 29) {
    ++terms;
    left_out *= theta / (terms + 1);
  }
  return terms;
}

// scratch: 5 n^2. phi: levels n^2 (Phi(h 2^j), j < levels). rows_out: (levels + 1) rows n.
template <int N>
QSSCONTROL_INLINE void ladder_kernel(const double* a_rows, int n_dynamic, const double* e_rows, int rows, double h,
                                     int levels, int terms, double* phi, double* rows_out, double* scratch) {
  const int n = N > 0 ? N : n_dynamic;
  const int nn = n * n;
  // W(h)/h = sum_{k<=K} X^k/(k+1)!, X = A h, by Paterson-Stockmeyer in blocks of three
  // powers (K/3 + 2 products instead of K), then Phi(h) = I + X W(h)/h.
  double* x1 = scratch;
  double* x2 = scratch + nn;
  double* x3 = scratch + 2 * nn;
  double* acc = scratch + 3 * nn;
  double* product = scratch + 4 * nn;
  double* w_over_h = acc;
  for (int i = 0; i < nn; ++i) x1[i] = a_rows[i] * h;
  square_product<N>(x1, x1, x2, n);
  square_product<N>(x2, x1, x3, n);
  double coefficient[33];  // 1/(k+1)!
  coefficient[0] = 1.0;
  for (int k = 1; k <= terms; ++k) coefficient[k] = coefficient[k - 1] / (k + 1);
  for (int k = terms + 1; k < 33; ++k) coefficient[k] = 0.0;
  const int blocks = terms / 3 + 1;
  auto add_block = [&](int block, double* into) {  // into += c0 I + c1 X + c2 X^2
    const double c0 = coefficient[3 * block], c1 = coefficient[3 * block + 1], c2 = coefficient[3 * block + 2];
    for (int i = 0; i < nn; ++i) into[i] += c1 * x1[i] + c2 * x2[i];
    for (int i = 0; i < n; ++i) into[i * n + i] += c0;
  };
  for (int i = 0; i < nn; ++i) acc[i] = 0.0;
  add_block(blocks - 1, acc);
  for (int block = blocks - 2; block >= 0; --block) {
    square_product<N>(acc, x3, product, n);
    for (int i = 0; i < nn; ++i) acc[i] = product[i];
    add_block(block, acc);
  }
  double* phi0 = phi;
  square_product<N>(x1, acc, phi0, n);
  for (int i = 0; i < n; ++i) phi0[i * n + i] += 1.0;
  for (int i = 0; i < nn; ++i) w_over_h[i] *= h;  // now W(h)
  rows_product<N>(e_rows, rows, w_over_h, rows_out, n);
  for (int j = 0; j < levels; ++j) {
    const double* phi_j = phi + j * nn;
    const double* from = rows_out + j * rows * n;
    double* to = rows_out + (j + 1) * rows * n;
    // e W(2t) = e W(t) + (e W(t)) Phi(t)
    rows_product<N>(from, rows, phi_j, to, n);
    for (int i = 0; i < rows * n; ++i) to[i] += from[i];
    if (j + 1 < levels) square_product<N>(phi_j, phi_j, phi + (j + 1) * nn, n);
  }
}

QSSCONTROL_SIMD_CLONES
void ladder_12(const double* a_rows, const double* e_rows, int rows, double h, int levels, int terms, double* phi,
               double* rows_out, double* scratch) {
  ladder_kernel<12>(a_rows, 12, e_rows, rows, h, levels, terms, phi, rows_out, scratch);
}

QSSCONTROL_SIMD_CLONES
void ladder_any(const double* a_rows, int n, const double* e_rows, int rows, double h, int levels, int terms,
                double* phi, double* rows_out, double* scratch) {
  ladder_kernel<0>(a_rows, n, e_rows, rows, h, levels, terms, phi, rows_out, scratch);
}

double norm_1(const double* a_rows, int n) {  // largest column sum of |A|
  double largest = 0.0;
  for (int c = 0; c < n; ++c) {
    double sum = 0.0;
    for (int r = 0; r < n; ++r) sum += std::abs(a_rows[r * n + c]);
    largest = std::max(largest, sum);
  }
  return largest;
}

constexpr double kTaylorRange = 0.125;  // ||A h||_1 at the bottom of the ladder

}  // namespace

GammaLadder::GammaLadder(int n, int rows) : n_(n), rows_n_(rows) {
  phi_.assign(static_cast<std::size_t>(kMaxLevels) * n * n, 0.0);
  rows_.assign(static_cast<std::size_t>(kMaxLevels + 1) * rows * n, 0.0);
  scratch_.assign(static_cast<std::size_t>(5) * n * n, 0.0);
  held_.assign(n, 0.0);
  last_a_.assign(static_cast<std::size_t>(n) * n, 0.0);
  last_e_.assign(static_cast<std::size_t>(rows) * n, 0.0);
}

int GammaLadder::halvings(const double* a_rows, int n, double tau) {
  const double size = norm_1(a_rows, n) * tau / kTaylorRange;
  if (!(size > 1.0)) return 0;
  const int s = static_cast<int>(std::ceil(std::log2(size)));
  if (s > kMaxLevels - 8)
    throw SimulationError("controller: ||A|| tau = " + std::to_string(size * kTaylorRange) +
                          " is too large for Gamma's ladder");
  return s;
}

void GammaLadder::build(const double* a_rows, const double* e_rows, double h, int levels) {
  if (levels < 0 || levels > kMaxLevels) throw std::invalid_argument("GammaLadder: levels must lie in 0..62");
  ++builds_;
  const std::size_t nn = static_cast<std::size_t>(n_) * n_, rn = static_cast<std::size_t>(rows_n_) * n_;
  // The ladder is a function of these four alone: the same bits give the same ladder.
  if (built_ && h == h_ && levels == levels_ && std::memcmp(a_rows, last_a_.data(), nn * sizeof(double)) == 0 &&
      std::memcmp(e_rows, last_e_.data(), rn * sizeof(double)) == 0) {
    ++reuses_;
    return;
  }
  built_ = false;
  h_ = h;
  levels_ = levels;
  const int terms = taylor_terms(norm_1(a_rows, n_) * h);
  if (n_ == 12)
    ladder_12(a_rows, e_rows, rows_n_, h, levels, terms, phi_.data(), rows_.data(), scratch_.data());
  else
    ladder_any(a_rows, n_, e_rows, rows_n_, h, levels, terms, phi_.data(), rows_.data(), scratch_.data());
  std::memcpy(last_a_.data(), a_rows, nn * sizeof(double));
  std::memcpy(last_e_.data(), e_rows, rn * sizeof(double));
  built_ = true;
}

namespace {
// row_at's digit loop for n = 12 in 4-wide vectors: the same sums in the same order as the
// loop in GammaLadder::row_at.
QSSCONTROL_SIMD_CLONES
void row_at_12(const double* phi, const double* rows, int rows_n, int r, std::uint64_t k, double* out) {
  int j = 0;
  while (!((k >> j) & 1u)) ++j;
  V4 o0, o1, o2;
  const double* first = rows + (static_cast<std::size_t>(j) * rows_n + r) * 12;
  load4(o0, first), load4(o1, first + 4), load4(o2, first + 8);
  for (++j; j < 64 && (k >> j); ++j) {
    if (!((k >> j) & 1u)) continue;
    double held[12];
    store4(held, o0), store4(held + 4, o1), store4(held + 8, o2);
    const double* phi_j = phi + static_cast<std::size_t>(j) * 144;
    const double* base = rows + (static_cast<std::size_t>(j) * rows_n + r) * 12;
    load4(o0, base), load4(o1, base + 4), load4(o2, base + 8);
    for (int q = 0; q < 12; ++q) {
      const double weight = held[q];
      V4 y0, y1, y2;
      load4(y0, phi_j + q * 12), load4(y1, phi_j + q * 12 + 4), load4(y2, phi_j + q * 12 + 8);
      o0 += weight * y0;
      o1 += weight * y1;
      o2 += weight * y2;
    }
  }
  store4(out, o0), store4(out + 4, o1), store4(out + 8, o2);
}
}  // namespace

void GammaLadder::row_at(int r, std::uint64_t k, double* out) const {
  if (k == 0 || (levels_ < 63 && k > (std::uint64_t{1} << levels_)))
    throw std::invalid_argument("GammaLadder::row_at: the multiple lies outside the ladder");
  if (n_ == 12) {
    row_at_12(phi_.data(), rows_.data(), rows_n_, r, k, out);
    return;
  }
  // Lowest binary digit first: acc = e W(T); a higher digit 2^j h makes it
  // e W(2^j h + T) = e W(2^j h) + acc Phi(2^j h).
  int j = 0;
  while (!((k >> j) & 1u)) ++j;
  const double* first = row(j, r);
  std::copy(first, first + n_, out);
  for (++j; j < 64 && (k >> j); ++j) {
    if (!((k >> j) & 1u)) continue;
    std::copy(out, out + n_, held_.begin());
    const double* phi_j = &phi_[static_cast<std::size_t>(j) * n_ * n_];
    const double* base = row(j, r);
    for (int c = 0; c < n_; ++c) out[c] = base[c];
    for (int q = 0; q < n_; ++q) {
      const double weight = held_[q];
      const double* y = phi_j + static_cast<std::size_t>(q) * n_;
      for (int c = 0; c < n_; ++c) out[c] += weight * y[c];
    }
  }
}

namespace {
constexpr double kGuardShare = 0.5;  // the same "at least half the largest" as the persistence test below
}  // namespace

namespace {
// The adaptive rule. Per objective k, per actuator a of its set and per term row t (the unit
// row of one of its states, or its own gradient): g(tau) = e_t W(tau) b_a, the response of
// the term to a held step of the actuator, on the grid tau_j = T 2^j, j = 0..J (T = length,
// tau_J the largest <= max_length). A pair is persistent when its response at tau_J is at
// least half its largest on the grid and has the same sign at tau_{J-1} (a held deflection
// keeps acting on that term: positions and angles; a rate such as q, whose response dies
// away, is not); its long-run sign is that of g(tau_J), and it has settled at the smallest tau
// from which every grid point has that sign, refined by bisection on multiples of the ladder
// step. tau_a = max(T, kSettleMargin x the latest settling over the terms), capped at tau_J.
// kSettleMargin = 1.125: at trim, from 0.5 to 1.8 m/s, Gamma[z, delta_s] recovers the
// wrong-way excursion it makes before its sign change at 1.13 times the sign change.
void adaptive_multiples(const GammaLadder& ladder, int base_level, const double* b_cols, int n,
                        const std::vector<std::vector<int>>& term_rows, const std::vector<std::vector<int>>& sets,
                        std::vector<std::uint64_t>& multiples, double* row_scratch) {
  const int top = ladder.levels();
  const std::uint64_t floor_multiple = std::uint64_t{1} << base_level;
  const std::uint64_t cap_multiple = std::uint64_t{1} << top;
  auto dot = [n](const double* row, const double* col) {
    double sum = 0.0;
    for (int c = 0; c < n; ++c) sum += row[c] * col[c];
    return sum;
  };
  for (std::size_t k = 0; k < sets.size(); ++k)
    for (int input : sets[k]) {
      const double* b = b_cols + static_cast<std::size_t>(input) * n;
      std::uint64_t settled = floor_multiple;
      for (int t : term_rows[k]) {
        // g(tau_j) on the grid, each dot product once (the tests below read it three times).
        double g_at[GammaLadder::kMaxLevels + 1];
        for (int j = base_level; j <= top; ++j) g_at[j] = dot(ladder.row(j, t), b);
        const double at_top = g_at[top];
        double largest = 0.0;
        for (int j = base_level; j <= top; ++j) largest = std::max(largest, std::abs(g_at[j]));
        if (at_top == 0.0 || std::abs(at_top) < 0.5 * largest) continue;  // not persistent
        const bool positive = at_top > 0.0;
        // A long-run sign must hold over the last octave of the grid; one that turns there is a
        // far reach of the local model, not a property of the vehicle.
        if (top > base_level) {
          const double before_top = g_at[top - 1];
          if (before_top == 0.0 || (before_top > 0.0) != positive) continue;
        }
        int last_wrong = -1;
        for (int j = base_level; j < top; ++j) {
          const double g = g_at[j];
          if ((g > 0.0) != positive || g == 0.0) last_wrong = j;
        }
        if (last_wrong < 0) continue;  // the sign is the long-run one from T on
        std::uint64_t lo = std::uint64_t{1} << last_wrong, hi = lo << 1;  // wrong at lo, right at hi
        while (hi - lo > 1) {
          const std::uint64_t mid = lo + (hi - lo) / 2;
          ladder.row_at(t, mid, row_scratch);
          const double g = dot(row_scratch, b);
          if (g != 0.0 && (g > 0.0) == positive)
            hi = mid;
          else
            lo = mid;
        }
        settled = std::max(settled, hi);
      }
      std::uint64_t chosen = floor_multiple;
      if (settled > floor_multiple)
        chosen = std::max(floor_multiple,
                          static_cast<std::uint64_t>(std::ceil(Horizon::kSettleMargin * static_cast<double>(settled))));
      multiples[input] = std::min(chosen, cap_multiple);
    }
}

// The grid of the adaptive policy: T / 2^s in the Taylor range, J doublings of T up to the cap.
void adaptive_grid(const double* a_rows, int n, const Horizon& horizon, double& step, int& base_level, int& levels) {
  base_level = GammaLadder::halvings(a_rows, n, horizon.length);
  const int doublings = static_cast<int>(std::floor(std::log2(horizon.max_length / horizon.length) + 1e-12));
  levels = base_level + std::max(0, doublings);
  if (levels > GammaLadder::kMaxLevels) throw SimulationError("controller: the horizon grid is too long");
  step = std::ldexp(horizon.length, -base_level);
}

}  // namespace

namespace {
void check_model(const Matrix& A, const Matrix& B, const char* who) {
  if (A.rows() != A.cols() || A.rows() == 0)
    throw std::invalid_argument(std::string(who) + ": A must be square and non-empty, got " + std::to_string(A.rows()) +
                                "x" + std::to_string(A.cols()));
  if (B.rows() != A.rows())
    throw std::invalid_argument(std::string(who) + ": B must have as many rows as A (" + std::to_string(A.rows()) +
                                "), got " + std::to_string(B.rows()));
  if (!A.allFinite() || !B.allFinite()) throw std::invalid_argument(std::string(who) + ": A and B must be finite");
}
}  // namespace

Matrix OdcController::gamma_exact(const Matrix& A, const Matrix& B, double tau, const Matrix* E) {
  check_model(A, B, "gamma_exact");
  if (!(tau > 0.0) || !std::isfinite(tau)) throw std::invalid_argument("gamma_exact: tau must be finite and > 0");
  const int n = static_cast<int>(A.rows());
  const RowMajorMatrix rows = E ? RowMajorMatrix(*E) : RowMajorMatrix(Matrix::Identity(n, n));
  if (rows.cols() != n || rows.rows() == 0)
    throw std::invalid_argument("gamma_exact: E must have " + std::to_string(n) + " columns");
  const RowMajorMatrix a_rows = A;
  const int s = GammaLadder::halvings(a_rows.data(), n, tau);
  GammaLadder ladder(n, static_cast<int>(rows.rows()));
  ladder.build(a_rows.data(), rows.data(), std::ldexp(tau, -s), s);
  RowMajorMatrix w(rows.rows(), n);
  for (Eigen::Index r = 0; r < rows.rows(); ++r) std::copy(ladder.row(s, static_cast<int>(r)), ladder.row(s, static_cast<int>(r)) + n, w.row(r).data());
  return w * B;
}

std::vector<double> OdcController::adaptive_horizons(const Matrix& A, const Matrix& B,
                                                  const std::vector<std::vector<int>>& term_states,
                                                  const std::vector<std::vector<int>>& actuator_sets,
                                                  const Horizon& horizon) {
  check_model(A, B, "adaptive_horizons");
  const int n = static_cast<int>(A.rows());
  if (term_states.size() != actuator_sets.size())
    throw std::invalid_argument("adaptive_horizons: one actuator set per objective needed");
  if (!(horizon.length > 0.0 && horizon.max_length >= horizon.length && std::isfinite(horizon.max_length)))
    throw std::invalid_argument("adaptive_horizons: need 0 < length <= max_length");
  std::vector<int> states;
  std::vector<std::vector<int>> term_rows(term_states.size());
  for (std::size_t k = 0; k < term_states.size(); ++k) {
    if (term_states[k].empty()) throw std::invalid_argument("adaptive_horizons: an objective has no terms");
    for (int state : term_states[k]) {
      if (state < 0 || state >= n) throw std::invalid_argument("adaptive_horizons: no state " + std::to_string(state));
      term_rows[k].push_back(static_cast<int>(states.size()));
      states.push_back(state);
    }
    for (int input : actuator_sets[k])
      if (input < 0 || input >= B.cols()) throw std::invalid_argument("adaptive_horizons: no input " + std::to_string(input));
  }
  RowMajorMatrix rows = RowMajorMatrix::Zero(static_cast<Eigen::Index>(states.size()), n);
  for (std::size_t r = 0; r < states.size(); ++r) rows(static_cast<Eigen::Index>(r), states[r]) = 1.0;
  const RowMajorMatrix a_rows = A;
  double step = 0.0;
  int base_level = 0, levels = 0;
  adaptive_grid(a_rows.data(), n, horizon, step, base_level, levels);
  GammaLadder ladder(n, static_cast<int>(states.size()));
  ladder.build(a_rows.data(), rows.data(), step, levels);
  std::vector<std::uint64_t> multiples(B.cols(), 0);
  Vector scratch(n);
  const Matrix b = B;
  adaptive_multiples(ladder, base_level, b.data(), n, term_rows, actuator_sets, multiples, scratch.data());
  std::vector<double> taus;
  for (const auto& set : actuator_sets) {
    std::uint64_t longest = 0;
    for (int input : set) longest = std::max(longest, multiples[input]);
    taus.push_back(static_cast<double>(longest) * step);
  }
  return taus;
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

void series_gamma_rows(const double* a_rows, int n, const double* e_rows, int rows, double tau, int terms,
                       double* out) {
  std::vector<double> term(n), next(n);
  for (int r = 0; r < rows; ++r)
    if (n == 12)
      series_row_12(a_rows, e_rows + r * n, tau, terms, out + r * n);
    else
      series_row(a_rows, n, e_rows + r * n, tau, terms, out + r * n, term.data(), next.data());
}

void OdcController::solve(double time) {
  Profile* profile = qss_.profile();
  const double started = profile ? Profile::now() : 0.0;
  const double qss2_before = profile ? profile->qss2 : 0.0;
  ++calculations_;
  const bool adaptive = config_.horizon.policy == Horizon::Policy::Adaptive;
  const double common_tau = adaptive ? 0.0 : horizon(time);
  const Matrix& J = qss_.jacobian();
  const auto A = J.leftCols(n_);
  const auto B = J.rightCols(m_);
  source_.quantised(time, x_bar_.data());
  for (int i = 0; i < m_; ++i) values_[i] = actuators_.value(i, time);
  new_slope_.setZero();

  // c sees the state only through E: at x_bar, for the depth objective, the error and the
  // pitch rate (z, q) but not the rate at which the error closes (w, theta), so a loop that
  // sets the slopes from it has no damping and porpoises. The gradient where the free response
  // will be after tau carries that rate. The QSS2 trajectory x(t), not its quantised copy,
  // since the quantisation error (up to dQ, 3 cm in depth at 30 m) alone keeps a cycle going.
  const bool predicted = config_.gradient == ControllerConfig::Gradient::Predicted;
  const bool exact = config_.series_terms == 0;
  const Eigen::Index objectives = gradients_.rows();
  a_rows_ = A;  // row-major copy, see series_row and matrix_product
  gradients_.setZero();
  for (std::size_t k = 0; k < config_.objectives.size(); ++k)
    if (own_row_[k] >= 0) {  // its own gradient's row, for the adaptive sign rule
      config_.objectives[k]->gradient(x_bar_.data(), gradients_.row(static_cast<Eigen::Index>(k)).data());
      ladder_rows_.row(own_row_[k]) = gradients_.row(static_cast<Eigen::Index>(k));
    }
  double step = 0.0;
  if (adaptive) {
    int base_level = 0, levels = 0;
    adaptive_grid(a_rows_.data(), n_, config_.horizon, step, base_level, levels);
    ladder_.build(a_rows_.data(), ladder_rows_.data(), step, levels);
    adaptive_multiples(ladder_, base_level, J.data() + static_cast<std::size_t>(n_) * n_, n_, term_rows_,
                       config_.actuator_sets, multiples_, row_scratch_.data());
  } else if (exact || predicted || !guards_.empty()) {
    // The ladder that ends at the common tau: rows e_t W(tau) at its top.
    const int s = GammaLadder::halvings(a_rows_.data(), n_, common_tau);
    step = std::ldexp(common_tau, -s);
    ladder_.build(a_rows_.data(), ladder_rows_.data(), step, s);
    std::fill(multiples_.begin(), multiples_.end(), std::uint64_t{1} << s);
  }
  if (predicted || !guards_.empty()) {
    source_.rate(time, state_rate_.data());
    source_.state(time, x_now_.data());
    gradient_point_ = x_now_;
  }

  for (Eigen::Index k = 0; k < objectives; ++k) {
    const auto& set = config_.actuator_sets[static_cast<std::size_t>(k)];
    const auto& rows = effect_rows_[static_cast<std::size_t>(k)];
    const Objective& objective = *config_.objectives[static_cast<std::size_t>(k)];
    double longest = 0.0;
    std::uint64_t held = 0;  // the multiple whose rows and gradient are in rows_at_ and gradients_
    if (!predicted) {  // eq. (10) as written: E at x_bar, the same for every tau
      gradients_.row(k).setZero();
      objective.gradient(x_bar_.data(), gradients_.row(k).data());
    }
    for (int i : set) {
      input_tau_[i] = adaptive ? static_cast<double>(multiples_[i]) * step : common_tau;
      longest = std::max(longest, input_tau_[i]);
      if (!exact && !predicted) continue;
      if (held != multiples_[i]) {
        held = multiples_[i];
        for (int t : rows) ladder_.row_at(t, held, rows_at_.row(t).data());
        if (predicted) {
          // The objective reads only its term states: each at x_t + e_t W(tau_i) x_dot.
          for (int t : rows) gradient_point_[unit_states_[t]] = x_now_[unit_states_[t]] +
                                                               rows_at_.row(t).dot(state_rate_.transpose());
          gradients_.row(k).setZero();
          objective.gradient(gradient_point_.data(), gradients_.row(k).data());
        }
      }
      if (!exact) continue;
      // e_k W(tau_i) b_i: the gradient is a combination of its terms' unit rows.
      const double* b = J.data() + static_cast<std::size_t>(n_ + i) * n_;
      double effect = 0.0;
      for (int t : rows) {
        const double weight = gradients_(k, unit_states_[t]);
        if (weight != 0.0) effect += weight * rows_at_.row(t).dot(Eigen::Map<const Eigen::RowVectorXd>(b, n_));
      }
      input_effect_[i] = effect;
    }
    last_horizons_[static_cast<std::size_t>(k)] = longest;
    if (exact) continue;
    // The paper's truncated series (eq. 13) at the common tau: E Gamma = sum_j (E A^j) tau^(j+1)/(j+1)! B.
    if (n_ == 12)
      series_row_12(a_rows_.data(), gradients_.row(k).data(), common_tau, config_.series_terms, sums_.row(k).data());
    else
      series_row(a_rows_.data(), n_, gradients_.row(k).data(), common_tau, config_.series_terms, sums_.row(k).data(),
                 term_.data(), next_term_.data());
    for (int i : set) input_effect_[i] = sums_.row(k).dot(B.col(i));
  }
  last_horizon_ = *std::max_element(last_horizons_.begin(), last_horizons_.end());

  // The safe envelope: per rule, the free response of its state after each input's tau and
  // the input's held effect on it, e_s W(tau_i) b_i, from the same ladder. The inputs that
  // carry the state (at least kGuardShare of the largest effect: the stern plane for pitch,
  // not the rudder's side effect) take the rate bound back toward the envelope; the first
  // rule that claims an input keeps it.
  std::fill(guard_direction_.begin(), guard_direction_.end(), 0);
  if (!guards_.empty()) {
    for (const Guard& guard : guards_) {
      double largest = 0.0;
      for (const auto& set : config_.actuator_sets)
        for (int i : set) {
          ladder_.row_at(guard.row, multiples_[i], row_scratch_.data());
          const double* b = J.data() + static_cast<std::size_t>(n_ + i) * n_;
          guard_effect_[i] = row_scratch_.dot(Eigen::Map<const Vector>(b, n_));
          guard_predicted_[i] = x_now_[unit_states_[guard.row]] + row_scratch_.dot(state_rate_);
          largest = std::max(largest, std::abs(guard_effect_[i]));
        }
      if (!(largest > 0.0)) continue;
      for (const auto& set : config_.actuator_sets)
        for (int i : set) {
          if (guard_direction_[i] != 0 || std::abs(guard_effect_[i]) < kGuardShare * largest) continue;
          const double sign = guard_effect_[i] > 0.0 ? 1.0 : -1.0;
          if (guard_predicted_[i] > guard.upper) guard_direction_[i] = sign > 0 ? -1 : 1;
          if (guard_predicted_[i] < guard.lower) guard_direction_[i] = sign > 0 ? 1 : -1;
        }
    }
  }

  const Vector& rate_limit = actuators_.rate_limit();
  const Vector& lower = actuators_.lower();
  const Vector& upper = actuators_.upper();
  for (std::size_t k = 0; k < config_.objectives.size(); ++k) {
    const auto& set = config_.actuator_sets[k];
    Vector& c = last_c_[k];
    c.resize(static_cast<Eigen::Index>(set.size()));
    for (std::size_t a = 0; a < set.size(); ++a) {
      const int i = set[a];
      const double tau = input_tau_[i];
      double penalty = 0.0;
      for (int b : set) penalty += (values_[b] - config_.u_f[b]) * config_.P(b, i);
      c[a] = input_effect_[i] + tau * penalty;
      if (!std::isfinite(c[a]))
        throw SimulationError("controller: c for input " + qss_.plant().input_names()[i] + " of objective '" +
                              config_.objectives[k]->name() + "' is not finite at t = " + std::to_string(time) +
                              " s (horizon " + std::to_string(tau) + " s)");
      // Bounds that respect the rate limit and keep the ramp inside the limits over tau.
      const double up = std::min(rate_limit[i], (upper[i] - values_[i]) / tau);
      const double down = std::max(-rate_limit[i], (lower[i] - values_[i]) / tau);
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
      if (guard_direction_[i] > 0) new_slope_[i] = up;
      if (guard_direction_[i] < 0) new_slope_[i] = down;
    }
  }

  changed_.clear();
  changed_values_.clear();
  changed_slopes_.clear();
  for (int i = 0; i < m_; ++i)
    if (new_slope_[i] != actuators_.slope(i)) {
      changed_.push_back(i);
      changed_values_.push_back(values_[i]);
      changed_slopes_.push_back(new_slope_[i]);
    }
  actuators_.apply_slopes(time, changed_, changed_values_.data(), changed_slopes_.data());
  // The model update that the new slopes cause counts as QSS2 time, not control time.
  if (profile) profile->control += (Profile::now() - started) - (profile->qss2 - qss2_before);
}

}  // namespace qsscontrol
