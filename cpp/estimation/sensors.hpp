// Sensors that sample a plant's true state at their own rates: white noise, a bias random walk
// and dropout intervals, each seeded. The measurement models are selections of states,
// h(x) = x[states], so H is a 0/1 selection matrix; R = diag(noise_std^2). See
// docs/estimation.md for the data-sheet classes the defaults assume.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

namespace qsscontrol::estimation {

struct Interval {
  double begin, end;  // [begin, end) in s
  bool contains(double t) const { return t >= begin && t < end; }
};

struct SensorConfig {
  std::string kind;                 // "depth", "ahrs", "gyro", "dvl", "usbl"
  std::string name;                 // the scenario key under sensors.; empty: the kind
  std::vector<std::string> states;  // measured states by name; empty: the kind's default
  double rate = 1.0;                // Hz, > 0
  double offset = 0.0;              // s, time of the first sample (>= 0)
  std::vector<double> noise_std;    // white noise std, one for all channels or one per channel
  std::vector<double> bias_walk;    // bias random-walk density (unit/sqrt(s)), 1 or per channel
  std::vector<Interval> dropouts;   // no samples inside these (e.g. DVL bottom-lock loss)
};

// The kinds and their data-sheet defaults (docs/estimation.md, "Sensors"):
//   depth: Paroscientific Digiquartz / Keller 33X class, 0.01 % of a 300 m full scale
//   ahrs:  tactical-grade AHRS, roll and pitch 0.1 deg, heading 0.5 deg
//   gyro:  tactical-grade FOG, angle random walk 0.05 deg/sqrt(h), bias instability 0.5 deg/h
//   dvl:   Teledyne RDI Workhorse / Nortek DVL1000 class, 0.3 % of 1.5 m/s +- 1 mm/s
//   usbl:  0.5 % of a 100 m slant range, horizontal position
std::vector<std::string> sensor_kinds();
// std::invalid_argument naming `key` ("sensors.<name>") for an unknown kind.
SensorConfig default_sensor(const std::string& kind, const std::string& key = "");

struct SensorSuiteConfig {
  std::vector<SensorConfig> sensors;
  std::uint64_t seed = 0;
};

// Everything measured at one instant, stacked over the sensors due then.
struct Measurement {
  double time = 0.0;
  std::vector<int> sensors;  // indices into SensorSuite::sensor_names()
  Eigen::VectorXd y;         // the measured values
  std::vector<int> states;   // h(x)_i = x[states[i]] (+ x[bias_states[i]] when that is >= 0)
  std::vector<int> bias_states;  // the row's bias as an estimated state, -1: none
  std::vector<char> angle;   // 1 where the state is an angle (the innovation is wrapped)
  Eigen::VectorXd r;         // diagonal of R
  int size() const { return static_cast<int>(y.size()); }
  Eigen::VectorXd h(const Eigen::VectorXd& x) const;
  Eigen::MatrixXd H(int n_states) const;
  Eigen::MatrixXd R() const { return r.asDiagonal(); }
};

class SensorSuite {
 public:
  // Validates every sensor against the plant's state names (errors name "<key>.<name>.<field>").
  SensorSuite(const SensorSuiteConfig& config, const std::vector<std::string>& state_names,
              const std::vector<bool>& angle_states, const std::string& key = "sensors");

  // The earliest next sample time over all sensors (dropped samples are skipped).
  double next_time() const;
  // The measurement of every sensor due at next_time() from the true state there; advances them.
  Measurement sample(const double* x_true);

  std::vector<std::string> sensor_names() const;
  int n_sensors() const { return static_cast<int>(sensors_.size()); }
  // The states a sensor measures (its rows in a Measurement, in this order).
  const std::vector<int>& sensor_states(int sensor) const { return sensors_.at(sensor).states; }
  // A sensor's current bias (for tests and plots).
  const Eigen::VectorXd& bias(int sensor) const { return sensors_.at(sensor).bias; }

  // Bias estimation: every channel with a bias walk > 0 becomes an estimated state, numbered
  // from first_state on (sensor order, then channel); its measurements then read
  // h = x[state] + x[bias state]. Returns the channels' random-walk intensities (the filter's
  // Q for those states, unit^2/s) and fills `names` ("bias.<sensor>.<state>").
  Eigen::VectorXd estimate_biases(int first_state, const std::vector<std::string>& state_names,
                                  std::vector<std::string>* names = nullptr);
  // The true values of the estimated biases, in the order of estimate_biases.
  Eigen::VectorXd estimated_bias_values() const;

 private:
  struct Sensor {
    SensorConfig config;
    std::vector<int> states;
    std::vector<char> angle;
    std::vector<int> bias_states;  // per channel, -1: not estimated
    Eigen::VectorXd noise_std, bias_walk, bias;
    std::int64_t k = 0;  // index of the next sample
    std::mt19937_64 rng;
    double time() const { return config.offset + static_cast<double>(k) / config.rate; }
    bool dropped(double t) const;
  };
  // Draws the sample's noise and advances the bias (dropped samples draw too, so that a
  // dropout does not shift the sequence of the later samples).
  void draw(Sensor& s, Eigen::VectorXd* noise);
  void skip_dropped(Sensor& s);

  int n_states_;
  std::vector<Sensor> sensors_;
  std::normal_distribution<double> normal_{0.0, 1.0};
};

}  // namespace qsscontrol::estimation
