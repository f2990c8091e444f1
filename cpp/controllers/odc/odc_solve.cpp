// The control calculation of objective directed control, in its stages. Nothing here
// allocates: every buffer is sized by the constructor (odc_controller.cpp).
#include <algorithm>
#include <cmath>
#include <string>

#include "controllers/odc/odc_controller.hpp"
#include "controllers/odc/series.hpp"

namespace qsscontrol {

namespace {
// An input carries a guarded state when its held effect on it is at least this share of the
// largest: the same "at least half the largest" as the adaptive rule's persistence test
// (adaptive_multiples, horizon.cpp).
constexpr double kGuardShare = 0.5;
}  // namespace

void OdcController::solve(double time) {
  Profile* profile = qss_.profile();
  const double started = profile ? Profile::now() : 0.0;
  const double qss2_before = profile ? profile->qss2 : 0.0;
  ++calculations_;
  const double common_tau = adaptive_ ? 0.0 : horizon(time);
  read_operating_point(time);
  const double step = build_ladder(common_tau);
  compute_input_effects(time, common_tau, step);
  compute_envelope_directions();
  choose_slopes(time);
  apply_changed_slopes(time);
  // The model update that the new slopes cause counts as QSS2 time, not control time.
  if (profile) profile->control += (Profile::now() - started) - (profile->qss2 - qss2_before);
}

void OdcController::read_operating_point(double time) {
  source_.quantised(time, x_bar_.data());
  for (int i = 0; i < m_; ++i) values_[i] = actuators_.value(i, time);
  new_slope_.setZero();
}

double OdcController::build_ladder(double common_tau) {
  const Matrix& J = qss_.jacobian();
  a_rows_ = J.leftCols(n_);  // row-major copy, see series_row and matrix_products.hpp
  gradients_.setZero();
  for (std::size_t k = 0; k < config_.objectives.size(); ++k)
    if (own_row_[k] >= 0) {  // its own gradient's row, for the adaptive sign rule
      config_.objectives[k]->gradient(x_bar_.data(), gradients_.row(static_cast<Eigen::Index>(k)).data());
      ladder_rows_.row(own_row_[k]) = gradients_.row(static_cast<Eigen::Index>(k));
    }
  double step = 0.0;
  if (adaptive_) {
    int base_level = 0, levels = 0;
    adaptive_grid(a_rows_.data(), n_, config_.horizon, step, base_level, levels);
    ladder_.build(a_rows_.data(), ladder_rows_.data(), step, levels);
    adaptive_multiples(ladder_, base_level, J.data() + static_cast<std::size_t>(n_) * n_, n_, term_rows_,
                       config_.actuator_sets, multiples_, row_scratch_.data());
  } else if (exact_ || predicted_ || !guards_.empty()) {
    // The ladder that ends at the common tau: rows e_t W(tau) at its top.
    const int s = GammaLadder::halvings(a_rows_.data(), n_, common_tau);
    step = std::ldexp(common_tau, -s);
    ladder_.build(a_rows_.data(), ladder_rows_.data(), step, s);
    std::fill(multiples_.begin(), multiples_.end(), std::uint64_t{1} << s);
  }
  return step;
}

void OdcController::compute_input_effects(double time, double common_tau, double step) {
  // c sees the state only through E: at x_bar, for the depth objective, the error and the
  // pitch rate (z, q) but not the rate at which the error closes (w, theta), so a loop that
  // sets the slopes from it has no damping and porpoises. The gradient where the free response
  // will be after tau carries that rate. The QSS2 trajectory x(t), not its quantised copy,
  // since the quantisation error (up to dQ, 3 cm in depth at 30 m) alone keeps a cycle going.
  if (predicted_ || !guards_.empty()) {
    source_.rate(time, state_rate_.data());
    source_.state(time, x_now_.data());
    gradient_point_ = x_now_;
  }
  const Matrix& J = qss_.jacobian();
  const auto B = J.rightCols(m_);
  const Eigen::Index objectives = gradients_.rows();
  for (Eigen::Index k = 0; k < objectives; ++k) {
    const auto& set = config_.actuator_sets[static_cast<std::size_t>(k)];
    const auto& rows = effect_rows_[static_cast<std::size_t>(k)];
    const Objective& objective = *config_.objectives[static_cast<std::size_t>(k)];
    double longest = 0.0;
    std::uint64_t held = 0;  // the multiple whose rows and gradient are in rows_at_ and gradients_
    if (!predicted_) {  // eq. (10) as written: E at x_bar, the same for every tau
      gradients_.row(k).setZero();
      objective.gradient(x_bar_.data(), gradients_.row(k).data());
    }
    for (int i : set) {
      input_tau_[i] = adaptive_ ? static_cast<double>(multiples_[i]) * step : common_tau;
      longest = std::max(longest, input_tau_[i]);
      if (!exact_ && !predicted_) continue;
      if (held != multiples_[i]) {
        held = multiples_[i];
        for (int t : rows) ladder_.row_at(t, held, rows_at_.row(t).data());
        if (predicted_) {
          // The objective reads only its term states: each at x_t + e_t W(tau_i) x_dot.
          for (int t : rows) gradient_point_[unit_states_[t]] = x_now_[unit_states_[t]] +
                                                               rows_at_.row(t).dot(state_rate_.transpose());
          gradients_.row(k).setZero();
          objective.gradient(gradient_point_.data(), gradients_.row(k).data());
        }
      }
      if (!exact_) continue;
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
    if (exact_) continue;
    // The paper's truncated series (eq. 13) at the common tau: E Gamma = sum_j (E A^j) tau^(j+1)/(j+1)! B.
    series_row(a_rows_.data(), n_, gradients_.row(k).data(), common_tau, config_.series_terms, sums_.row(k).data(),
               term_.data(), next_term_.data());
    for (int i : set) input_effect_[i] = sums_.row(k).dot(B.col(i));
  }
  last_horizon_ = *std::max_element(last_horizons_.begin(), last_horizons_.end());
}

void OdcController::compute_envelope_directions() {
  // The safe envelope: per rule, the free response of its state after each input's tau and
  // the input's held effect on it, e_s W(tau_i) b_i, from the same ladder. The inputs that
  // carry the state (at least kGuardShare of the largest effect: the stern plane for pitch,
  // not the rudder's side effect) take the rate bound back toward the envelope; the first
  // rule that claims an input keeps it.
  std::fill(guard_direction_.begin(), guard_direction_.end(), 0);
  if (guards_.empty()) return;
  const Matrix& J = qss_.jacobian();
  // The guard looks guard_lookahead horizons ahead, as far as the ladder reaches (the adaptive
  // grid's max_length): an input's own horizon is the time its effect takes to show, but
  // undoing a motion toward the edge (a climb's pitch) takes several of them.
  const std::uint64_t reach = std::uint64_t{1} << ladder_.levels();
  for (const Guard& guard : guards_) {
    double largest = 0.0;
    for (const auto& set : config_.actuator_sets)
      for (int i : set) {
        const double ahead = config_.guard_lookahead * static_cast<double>(multiples_[i]);
        const std::uint64_t multiple =
            ahead >= static_cast<double>(reach) ? reach : std::max<std::uint64_t>(1, static_cast<std::uint64_t>(ahead));
        ladder_.row_at(guard.row, multiple, row_scratch_.data());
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

void OdcController::choose_slopes(double time) {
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
}

void OdcController::apply_changed_slopes(double time) {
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
}

}  // namespace qsscontrol
