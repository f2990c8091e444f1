// Ocean current as the MSS toolbox's SIMremus100.m generates it (its "Ocean current dynamics"
// section): speed Vc and direction betaVc each follow a first-order Gauss-Markov process,
// stepped once per sample h, plus a constant vertical speed w_c. See docs/estimation.md.
//
//   toolbox (exact) discretisation: V_{k+1} = a V_k + (1 - a) V_mean + sigma n_k,  a = exp(-h/T)
//   Euler discretisation:           V_{k+1} = V_k + h (V_mean - V_k)/T + sigma n_k, a = 1 - h/T
//
// n_k ~ N(0, 1) from the process's own std::mt19937_64 seeded by `seed`; then V is clipped to
// [lower, upper]. T = infinity gives a = 1 (the toolbox's random walk before its t > 800 s
// switch). The sequences are bit-identical for one seed on one platform (compiler and standard
// library: std::normal_distribution is not specified to the bit across libraries).
#pragma once

#include <cstdint>
#include <limits>
#include <random>
#include <string>

namespace qsscontrol::estimation {

struct GaussMarkovConfig {
  double initial = 0.0;
  double mean = 0.0;  // the value the process relaxes to
  double time_constant = std::numeric_limits<double>::infinity();  // T = 1/mu (s), > 0
  double noise_std = 0.0;  // sigma: std of the white increment added each step, >= 0
  double lower = -std::numeric_limits<double>::infinity();
  double upper = std::numeric_limits<double>::infinity();
};

struct OceanCurrentConfig {
  enum class Mode { Constant, GaussMarkov };
  enum class Discretisation { Exact, Euler };
  Mode mode = Mode::Constant;
  Discretisation discretisation = Discretisation::Exact;  // Exact is SIMremus100.m's exp(-h w)
  double step = 0.02;            // h (s): SIMremus100.m's sample time
  GaussMarkovConfig speed;       // Vc (m/s); bounds default to [0, inf) in validate()
  GaussMarkovConfig direction;   // betaVc (rad), the NED direction the current flows towards
  double vertical = 0.0;         // w_c (m/s, positive down), constant
  std::uint64_t seed = 0;
};

// Stationary moments of the unbounded discretised process (for tests and documentation).
struct GaussMarkovStatistics {
  double a;            // the one-step factor
  double variance;     // sigma^2 / (1 - a^2)
  double correlation_time;  // -h / ln(a): lag at which the autocorrelation is 1/e
};
GaussMarkovStatistics stationary_statistics(const GaussMarkovConfig& c, double step,
                                            OceanCurrentConfig::Discretisation d);

class OceanCurrent {
 public:
  // Validates the configuration; std::invalid_argument naming the key under `key_prefix`
  // (e.g. "current.speed.noise_std") otherwise.
  explicit OceanCurrent(const OceanCurrentConfig& config, const std::string& key_prefix = "current");

  // One step of h: the values at time() + h.
  void step();
  // Steps until time() >= t - 1e-9 h (whole steps only; never backwards).
  void advance_to(double t);

  double time() const { return time_; }
  double speed() const { return speed_; }
  double direction() const { return direction_; }
  double vertical() const { return config_.vertical; }
  // [north, east, down] velocity of the water (m/s).
  void ned_velocity(double* v) const;
  const OceanCurrentConfig& config() const { return config_; }

 private:
  double step_channel(const GaussMarkovConfig& c, double a, double value);

  OceanCurrentConfig config_;
  double a_speed_ = 1.0, a_direction_ = 1.0;
  double speed_ = 0.0, direction_ = 0.0, time_ = 0.0;
  std::int64_t steps_ = 0;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
};

}  // namespace qsscontrol::estimation
