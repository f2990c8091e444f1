#include "controllers/odc/horizon.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "controllers/odc/gamma_ladder.hpp"

namespace qsscontrol {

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

namespace {
// %.6g, as the scenario's messages write numbers (scenario_validation.cpp).
std::string number(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.6g", value);
  return buffer;
}
}  // namespace

std::optional<HorizonProblem> horizon_problem(const Horizon& h) {
  const std::string why = "far beyond the vehicle's time constants";
  if (!std::isfinite(h.length)) return HorizonProblem{"horizon.length", "expected a finite number, got " + number(h.length)};
  if (!(h.length > 0 && h.length <= Horizon::kLongest))
    return HorizonProblem{"horizon.length", "the horizon length must lie in (0, " + number(Horizon::kLongest) + "] s (" +
                                                why + "), got " + number(h.length)};
  if (!std::isfinite(h.max_length))
    return HorizonProblem{"horizon.max_length", "expected a finite number, got " + number(h.max_length)};
  if (!(h.max_length >= h.length))
    return HorizonProblem{"horizon.max_length", "the horizon cap " + number(h.max_length) +
                                                    " s must be >= horizon.length = " + number(h.length) + " s"};
  if (h.max_length > Horizon::kLongestCap)
    return HorizonProblem{"horizon.max_length", "the horizon cap must lie in [horizon.length, " +
                                                    number(Horizon::kLongestCap) + "] s (" + why + "), got " +
                                                    number(h.max_length)};
  if (h.policy == Horizon::Policy::Adaptive && h.max_length > Horizon::kWidestGrid * h.length)
    return HorizonProblem{"horizon.length",
                          "the adaptive horizon's grid doubles from length to max_length at most 40 times: length must "
                          "be >= max_length / 2^40 = " + number(h.max_length / Horizon::kWidestGrid) + " s, got " +
                              number(h.length)};
  return std::nullopt;
}

double event_horizon(const Horizon& h, double to_next_event) {
  const double to_next = std::min(to_next_event, h.max_length);
  if (h.policy == Horizon::Policy::Literal) return to_next > 0.0 ? to_next : h.length;
  return std::max(to_next, h.length);
}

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

std::vector<double> adaptive_horizons(const Matrix& A, const Matrix& B, const std::vector<std::vector<int>>& term_states,
                                      const std::vector<std::vector<int>>& actuator_sets, const Horizon& horizon) {
  check_linear_model(A, B, "adaptive_horizons");
  const int n = static_cast<int>(A.rows());
  if (term_states.size() != actuator_sets.size())
    throw std::invalid_argument("adaptive_horizons: one actuator set per objective needed");
  if (const auto problem = horizon_problem(horizon))
    throw std::invalid_argument("adaptive_horizons: " + problem->key + ": " + problem->problem);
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

}  // namespace qsscontrol
