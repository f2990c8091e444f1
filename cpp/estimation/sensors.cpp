#include "estimation/sensors.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace qsscontrol::estimation {

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

std::string join(const std::vector<std::string>& names) {
  std::string s;
  for (const std::string& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}

std::string number(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

// One value for all channels or one per channel.
Eigen::VectorXd per_channel(const std::vector<double>& values, int channels, const std::string& key) {
  if (values.size() != 1 && static_cast<int>(values.size()) != channels)
    throw std::invalid_argument(key + " must have 1 or " + std::to_string(channels) + " values, got " +
                                std::to_string(values.size()));
  Eigen::VectorXd out(channels);
  for (int i = 0; i < channels; ++i) {
    const double v = values.size() == 1 ? values[0] : values[i];
    if (!(v >= 0.0) || !std::isfinite(v))
      throw std::invalid_argument(key + (values.size() == 1 ? "" : "[" + std::to_string(i) + "]") +
                                  " must be finite and >= 0 (a standard deviation; its square is a variance), got " +
                                  number(v));
    out[i] = v;
  }
  return out;
}

// A seed per sensor from the suite's seed and the sensor's position, so that adding a sensor
// at the end leaves the others' sequences.
std::uint64_t sensor_seed(std::uint64_t seed, int index) {
  std::seed_seq seq{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32),
                    static_cast<std::uint32_t>(index), 0x5e45u};
  std::uint32_t words[2];
  seq.generate(words, words + 2);
  return (static_cast<std::uint64_t>(words[0]) << 32) | words[1];
}

}  // namespace

std::vector<std::string> sensor_kinds() { return {"depth", "ahrs", "gyro", "dvl", "usbl"}; }

SensorConfig default_sensor(const std::string& kind, const std::string& key) {
  SensorConfig c;
  c.kind = kind;
  if (kind == "depth") {
    c.states = {"z"};
    c.rate = 5.0;
    c.noise_std = {1e-4 * 300.0};      // 0.01 % of 300 m full scale = 0.03 m
    c.bias_walk = {1e-4};              // m/sqrt(s): drift of ~0.01 m over 3 h
  } else if (kind == "ahrs") {
    c.states = {"phi", "theta", "psi"};
    c.rate = 20.0;
    c.noise_std = {0.1 * kDeg, 0.1 * kDeg, 0.5 * kDeg};
    c.bias_walk = {0.0};
  } else if (kind == "gyro") {
    c.states = {"p", "q", "r"};
    c.rate = 20.0;
    // White noise of an angle random walk N sampled at f: N sqrt(f); 0.05 deg/sqrt(h).
    c.noise_std = {0.05 * kDeg / 60.0 * std::sqrt(20.0)};
    // Bias instability 0.5 deg/h as a random walk over ~100 s correlation: ~ b / sqrt(100 s).
    c.bias_walk = {0.5 * kDeg / 3600.0 / 10.0};
  } else if (kind == "dvl") {
    c.states = {"u", "v", "w"};
    c.rate = 5.0;
    c.noise_std = {0.003 * 1.5 + 0.001};  // 0.3 % of 1.5 m/s + 1 mm/s = 5.5 mm/s
    c.bias_walk = {0.0};
  } else if (kind == "usbl") {
    c.states = {"x", "y"};
    c.rate = 1.0;
    c.noise_std = {0.005 * 100.0};  // 0.5 % of 100 m slant range = 0.5 m
    c.bias_walk = {0.0};
  } else {
    throw std::invalid_argument((key.empty() ? "sensors." + kind : key) + ": unknown sensor '" + kind +
                                "'; known sensors: " + join(sensor_kinds()));
  }
  return c;
}

Eigen::VectorXd Measurement::h(const Eigen::VectorXd& x) const {
  Eigen::VectorXd out(size());
  for (int i = 0; i < size(); ++i) {
    out[i] = x[states[i]];
    if (!bias_states.empty() && bias_states[i] >= 0) out[i] += x[bias_states[i]];
  }
  return out;
}

Eigen::MatrixXd Measurement::H(int n_states) const {
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(size(), n_states);
  for (int i = 0; i < size(); ++i) {
    out(i, states[i]) = 1.0;
    if (!bias_states.empty() && bias_states[i] >= 0) out(i, bias_states[i]) = 1.0;
  }
  return out;
}

bool SensorSuite::Sensor::dropped(double t) const {
  for (const Interval& d : config.dropouts)
    if (d.contains(t)) return true;
  return false;
}

SensorSuite::SensorSuite(const SensorSuiteConfig& config, const std::vector<std::string>& state_names,
                         const std::vector<bool>& angle_states, const std::string& key)
    : n_states_(static_cast<int>(state_names.size())) {
  if (angle_states.size() != state_names.size())
    throw std::invalid_argument("SensorSuite: one angle flag per state needed");
  int index = 0;
  for (const SensorConfig& given : config.sensors) {
    Sensor s;
    s.config = given;
    if (s.config.name.empty()) s.config.name = s.config.kind;
    const std::string k = key + "." + s.config.name;
    // The kind must be known even when everything else is given.
    const SensorConfig defaults = default_sensor(s.config.kind, k);
    if (s.config.states.empty()) s.config.states = defaults.states;
    if (s.config.noise_std.empty()) s.config.noise_std = defaults.noise_std;
    if (s.config.bias_walk.empty()) s.config.bias_walk = defaults.bias_walk;
    if (!(s.config.rate > 0.0) || !std::isfinite(s.config.rate))
      throw std::invalid_argument(k + ".rate must be finite and > 0 Hz, got " + number(s.config.rate));
    if (!(s.config.offset >= 0.0) || !std::isfinite(s.config.offset))
      throw std::invalid_argument(k + ".offset must be finite and >= 0 s, got " + number(s.config.offset));
    for (const std::string& name : s.config.states) {
      const auto it = std::find(state_names.begin(), state_names.end(), name);
      if (it == state_names.end())
        throw std::invalid_argument(k + ".states: the plant has no state '" + name + "' (its states: " +
                                    join(state_names) + ")");
      const int i = static_cast<int>(it - state_names.begin());
      s.states.push_back(i);
      s.angle.push_back(angle_states[i] ? 1 : 0);
    }
    const int channels = static_cast<int>(s.states.size());
    s.noise_std = per_channel(s.config.noise_std, channels, k + ".noise_std");
    s.bias_walk = per_channel(s.config.bias_walk, channels, k + ".bias_walk");
    for (std::size_t d = 0; d < s.config.dropouts.size(); ++d) {
      const Interval& iv = s.config.dropouts[d];
      if (!(iv.begin < iv.end) || !std::isfinite(iv.begin))
        throw std::invalid_argument(k + ".dropouts[" + std::to_string(d) + "] needs begin < end, got [" +
                                    number(iv.begin) + ", " + number(iv.end) + ")");
    }
    s.bias = Eigen::VectorXd::Zero(channels);
    s.bias_states.assign(channels, -1);
    s.rng.seed(sensor_seed(config.seed, index));
    sensors_.push_back(std::move(s));
    ++index;
  }
  for (int i = 0; i < n_sensors(); ++i)
    for (int j = 0; j < i; ++j)
      if (sensors_[i].config.name == sensors_[j].config.name)
        throw std::invalid_argument(key + "." + sensors_[i].config.name + ": two sensors of that name");
  for (Sensor& s : sensors_) skip_dropped(s);
}

void SensorSuite::draw(Sensor& s, Eigen::VectorXd* noise) {
  const double dt = 1.0 / s.config.rate;
  for (int i = 0; i < s.noise_std.size(); ++i) {
    const double n = normal_(s.rng);
    const double b = normal_(s.rng);
    if (noise) (*noise)[i] = s.noise_std[i] * n;
    s.bias[i] += s.bias_walk[i] * std::sqrt(dt) * b;
  }
}

void SensorSuite::skip_dropped(Sensor& s) {
  while (s.dropped(s.time())) {
    draw(s, nullptr);
    ++s.k;
  }
}

double SensorSuite::next_time() const {
  double t = std::numeric_limits<double>::infinity();
  for (const Sensor& s : sensors_) t = std::min(t, s.time());
  return t;
}

Measurement SensorSuite::sample(const double* x_true) {
  Measurement m;
  m.time = next_time();
  int size = 0;
  for (const Sensor& s : sensors_)
    if (s.time() == m.time) size += static_cast<int>(s.states.size());
  m.y.resize(size);
  m.r.resize(size);
  Eigen::VectorXd noise;
  int row = 0;
  for (int i = 0; i < n_sensors(); ++i) {
    Sensor& s = sensors_[i];
    if (s.time() != m.time) continue;
    noise.resize(static_cast<int>(s.states.size()));
    draw(s, &noise);
    for (std::size_t c = 0; c < s.states.size(); ++c, ++row) {
      const int ci = static_cast<int>(c);
      m.y[row] = x_true[s.states[c]] + s.bias[ci] + noise[ci];
      m.r[row] = s.noise_std[ci] * s.noise_std[ci];
      m.states.push_back(s.states[c]);
      m.bias_states.push_back(s.bias_states[c]);
      m.angle.push_back(s.angle[c]);
    }
    m.sensors.push_back(i);
    ++s.k;
    skip_dropped(s);
  }
  return m;
}

Eigen::VectorXd SensorSuite::estimate_biases(int first_state, const std::vector<std::string>& state_names,
                                             std::vector<std::string>* names) {
  std::vector<double> q;
  int next = first_state;
  for (Sensor& s : sensors_)
    for (std::size_t c = 0; c < s.states.size(); ++c) {
      const int ci = static_cast<int>(c);
      if (s.bias_walk[ci] > 0.0) {
        s.bias_states[c] = next++;
        q.push_back(s.bias_walk[ci] * s.bias_walk[ci]);
        if (names) names->push_back("bias." + s.config.name + "." + state_names.at(s.states[c]));
      } else {
        s.bias_states[c] = -1;
      }
    }
  return Eigen::Map<const Eigen::VectorXd>(q.data(), static_cast<Eigen::Index>(q.size()));
}

Eigen::VectorXd SensorSuite::estimated_bias_values() const {
  std::vector<double> b;
  for (const Sensor& s : sensors_)
    for (std::size_t c = 0; c < s.states.size(); ++c)
      if (s.bias_states[c] >= 0) b.push_back(s.bias[static_cast<int>(c)]);
  return Eigen::Map<const Eigen::VectorXd>(b.data(), static_cast<Eigen::Index>(b.size()));
}

std::vector<std::string> SensorSuite::sensor_names() const {
  std::vector<std::string> names;
  for (const Sensor& s : sensors_) names.push_back(s.config.name);
  return names;
}

}  // namespace qsscontrol::estimation
