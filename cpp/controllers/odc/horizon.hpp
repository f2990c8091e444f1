// The horizon tau over which objective directed control looks ahead: its settings and their
// one validator, the policies that choose tau at each calculation, and the adaptive policy's
// rule on the ladder of Gamma (gamma_ladder.hpp).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "plant.hpp"  // Matrix

namespace qsscontrol {

class GammaLadder;

struct Horizon {
  enum class Policy { Literal, Fixed, AtLeast, Adaptive };
  // [s], T when a horizon sets none, and the paper preset's (scenario.cpp). The example sweep
  // quantum_horizon.toml (README) holds the paper run's depth within 0.19 m at 300 s for
  // T = 1.7 and 1.8 s up to dQrel = 3e-3, and finds T >= 2.0 s oscillating.
  static constexpr double kDefaultLength = 1.8;
  Policy policy = Policy::Adaptive;
  // Fixed: tau = length. AtLeast: tau = max(time to next integrator event, length).
  // Adaptive: per actuator, from the local linear model (adaptive_multiples below): at least
  // `length`, long enough that the actuator's predicted effect on each persistent term of its
  // objective has its long-run sign, at most the largest length 2^j <= max_length.
  double length = kDefaultLength;
  // Caps the literal and at-least horizons when no integrator event is scheduled (or one is
  // very far), since Gamma grows without bound with tau.
  double max_length = 60.0;
  static constexpr double kLongest = 600.0;      // [s], bound on length
  static constexpr double kLongestCap = 3600.0;  // [s], bound on max_length
  // Adaptive: tau = max(length, kSettleMargin x the latest settling time of a sign): the
  // response has then recovered its initial wrong-way excursion (1.13 x at trim, 0.5-1.8 m/s).
  static constexpr double kSettleMargin = 1.125;
  static constexpr double kWidestGrid = 1099511627776.0;  // 2^40: bound on max_length / length (adaptive)
};
Horizon::Policy horizon_policy(const std::string& name);
const char* horizon_policy_name(Horizon::Policy policy);

// What is wrong with a horizon setting: the key as a scenario file spells it ("horizon.length",
// "horizon.max_length") and the problem, with the value.
struct HorizonProblem {
  std::string key;
  std::string problem;
};
// The one validator of horizon settings, which the scenario's validation and the controller
// both ask: the first problem (length, then max_length, then the adaptive grid between them),
// or none. Gamma is exact for any horizon; the bounds only catch settings that cannot be meant.
std::optional<HorizonProblem> horizon_problem(const Horizon& horizon);

// tau of the literal and at-least policies, from the time to the next integrator event.
double event_horizon(const Horizon& horizon, double to_next_event);

// The grid of the adaptive policy: step = length / 2^base_level in the Taylor range of A
// (row-major n x n), and `levels` doublings of the step up to the largest length 2^j <= max_length.
void adaptive_grid(const double* a_rows, int n, const Horizon& horizon, double& step, int& base_level, int& levels);

// The adaptive rule on a ladder built on that grid: multiples[i] = tau_i / step for every
// input i of every set, from the rows term_rows[k] of objective k and the columns of B
// (b_cols, n values each). row_scratch: n values.
void adaptive_multiples(const GammaLadder& ladder, int base_level, const double* b_cols, int n,
                        const std::vector<std::vector<int>>& term_rows, const std::vector<std::vector<int>>& sets,
                        std::vector<std::uint64_t>& multiples, double* row_scratch);

// The adaptive policy's tau per objective for the linear model (A, B), objectives given by
// their term states and actuator sets (the controller's rule, for tests and plots).
std::vector<double> adaptive_horizons(const Matrix& A, const Matrix& B, const std::vector<std::vector<int>>& term_states,
                                      const std::vector<std::vector<int>>& actuator_sets, const Horizon& horizon);

}  // namespace qsscontrol
