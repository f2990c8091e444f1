#include "controllers/odc/odc_controller.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace qsscontrol {

ControllerConfig::Gradient gradient_point(const std::string& name) {
  if (name == "current") return ControllerConfig::Gradient::Current;
  if (name == "predicted") return ControllerConfig::Gradient::Predicted;
  throw std::invalid_argument("gradient must be 'current' or 'predicted', got '" + name + "'");
}

const char* gradient_point_name(ControllerConfig::Gradient point) {
  return point == ControllerConfig::Gradient::Current ? "current" : "predicted";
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
  adaptive_ = config_.horizon.policy == Horizon::Policy::Adaptive;
  exact_ = config_.series_terms == 0;
  predicted_ = config_.gradient == ControllerConfig::Gradient::Predicted;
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
  if (!ControllerConfig::valid_guard_lookahead(config.guard_lookahead))
    fail("guard_lookahead must lie in [1, 1e6] (multiples of each input's horizon), got " +
         std::to_string(config.guard_lookahead));
  if (!(config.boundary_layer >= 0.0 && config.boundary_layer <= ControllerConfig::kWidestBoundaryLayer))
    fail("boundary_layer must lie in [0, " + std::to_string(static_cast<int>(ControllerConfig::kWidestBoundaryLayer)) +
         "]");
  if (const auto problem = horizon_problem(config.horizon)) fail(problem->key + ": " + problem->problem);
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
  return event_horizon(h, qss_.next_integrator_time() - time);
}

}  // namespace qsscontrol
