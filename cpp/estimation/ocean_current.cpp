#include "estimation/ocean_current.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace qsscontrol::estimation {

namespace {

double one_step_factor(const GaussMarkovConfig& c, double step, OceanCurrentConfig::Discretisation d) {
  if (std::isinf(c.time_constant)) return 1.0;
  return d == OceanCurrentConfig::Discretisation::Exact ? std::exp(-step / c.time_constant)
                                                        : 1.0 - step / c.time_constant;
}

void check_channel(const GaussMarkovConfig& c, const std::string& key) {
  auto fail = [&](const std::string& field, const std::string& what) {
    throw std::invalid_argument(key + "." + field + " " + what);
  };
  if (!std::isfinite(c.initial)) fail("initial", "must be finite");
  if (!std::isfinite(c.mean)) fail("mean", "must be finite");
  if (!(c.time_constant > 0.0)) fail("time_constant", "must be > 0 (infinity: a random walk)");
  if (!(c.noise_std >= 0.0) || !std::isfinite(c.noise_std)) fail("noise_std", "must be finite and >= 0");
  if (!(c.lower <= c.upper)) fail("lower", "must be <= " + key + ".upper");
  if (c.initial < c.lower || c.initial > c.upper) fail("initial", "must lie within [lower, upper]");
}

}  // namespace

GaussMarkovStatistics stationary_statistics(const GaussMarkovConfig& c, double step,
                                            OceanCurrentConfig::Discretisation d) {
  const double a = one_step_factor(c, step, d);
  if (!(std::abs(a) < 1.0))
    throw std::invalid_argument("stationary_statistics: the process is not stationary (|a| >= 1)");
  return {a, c.noise_std * c.noise_std / (1.0 - a * a), -step / std::log(a)};
}

OceanCurrent::OceanCurrent(const OceanCurrentConfig& config, const std::string& key_prefix)
    : config_(config), rng_(config.seed) {
  if (!(config_.step > 0.0) || !std::isfinite(config_.step))
    throw std::invalid_argument(key_prefix + ".step must be finite and > 0");
  // A current speed is never negative: clip at 0 unless a tighter bound was given.
  config_.speed.lower = std::max(config_.speed.lower, 0.0);
  check_channel(config_.speed, key_prefix + ".speed");
  check_channel(config_.direction, key_prefix + ".direction");
  if (!std::isfinite(config_.vertical)) throw std::invalid_argument(key_prefix + ".vertical must be finite");
  if (config_.mode == OceanCurrentConfig::Mode::GaussMarkov) {
    a_speed_ = one_step_factor(config_.speed, config_.step, config_.discretisation);
    a_direction_ = one_step_factor(config_.direction, config_.step, config_.discretisation);
    // Euler with h > 2 T diverges; h > T already overshoots the mean.
    if (a_speed_ < 0.0)
      throw std::invalid_argument(key_prefix + ".step must be below " + key_prefix +
                                  ".speed.time_constant for the Euler discretisation");
    if (a_direction_ < 0.0)
      throw std::invalid_argument(key_prefix + ".step must be below " + key_prefix +
                                  ".direction.time_constant for the Euler discretisation");
  }
  speed_ = config_.speed.initial;
  direction_ = config_.direction.initial;
}

double OceanCurrent::step_channel(const GaussMarkovConfig& c, double a, double value) {
  // The two normal draws of a step are taken speed first, then direction, always (even when a
  // channel's sigma is 0), so that changing one channel's sigma leaves the other's sequence.
  const double n = normal_(rng_);
  const double next = a * value + (1.0 - a) * c.mean + c.noise_std * n;
  return std::clamp(next, c.lower, c.upper);
}

void OceanCurrent::step() {
  ++steps_;
  time_ = static_cast<double>(steps_) * config_.step;  // no accumulated rounding in the time
  if (config_.mode == OceanCurrentConfig::Mode::Constant) return;
  speed_ = step_channel(config_.speed, a_speed_, speed_);
  direction_ = step_channel(config_.direction, a_direction_, direction_);
}

void OceanCurrent::advance_to(double t) {
  while (time_ < t - 1e-9 * config_.step) step();
}

void OceanCurrent::ned_velocity(double* v) const {
  v[0] = speed_ * std::cos(direction_);
  v[1] = speed_ * std::sin(direction_);
  v[2] = config_.vertical;
}

}  // namespace qsscontrol::estimation
