// Python binding of the estimation building blocks: the ocean current, the sensors, the
// continuous-discrete EKF and the C++ truth-plus-filter run the consistency tests drive.
#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <memory>
#include <utility>
#include <vector>

#include "arrays.hpp"
#include "estimation/ekf.hpp"
#include "estimation/estimation_config.hpp"
#include "scenario.hpp"
#include "estimation/ocean_current.hpp"
#include "estimation/sensors.hpp"
#include "plants/npsauv.hpp"

namespace py = pybind11;
using namespace qsscontrol::estimation;
using qsscontrol::bindings::take;
using qsscontrol::bindings::take_rows;

void bind_estimation(py::module_& m) {
  py::class_<GaussMarkovConfig>(m, "GaussMarkovConfig",
                                "One channel of the ocean current: V_{k+1} = a V_k + (1 - a) mean + "
                                "noise_std n_k, clipped to [lower, upper].")
      .def(py::init([](double initial, double mean, double time_constant, double noise_std, double lower,
                       double upper) {
             return GaussMarkovConfig{initial, mean, time_constant, noise_std, lower, upper};
           }),
           py::arg("initial") = 0.0, py::arg("mean") = 0.0,
           py::arg("time_constant") = std::numeric_limits<double>::infinity(), py::arg("noise_std") = 0.0,
           py::arg("lower") = -std::numeric_limits<double>::infinity(),
           py::arg("upper") = std::numeric_limits<double>::infinity())
      .def_readwrite("initial", &GaussMarkovConfig::initial)
      .def_readwrite("mean", &GaussMarkovConfig::mean)
      .def_readwrite("time_constant", &GaussMarkovConfig::time_constant)
      .def_readwrite("noise_std", &GaussMarkovConfig::noise_std)
      .def_readwrite("lower", &GaussMarkovConfig::lower)
      .def_readwrite("upper", &GaussMarkovConfig::upper);

  py::class_<OceanCurrentConfig> occ(m, "OceanCurrentConfig", "Ocean current as SIMremus100.m generates it.");
  py::enum_<OceanCurrentConfig::Mode>(occ, "Mode")
      .value("CONSTANT", OceanCurrentConfig::Mode::Constant)
      .value("GAUSS_MARKOV", OceanCurrentConfig::Mode::GaussMarkov);
  py::enum_<OceanCurrentConfig::Discretisation>(occ, "Discretisation")
      .value("EXACT", OceanCurrentConfig::Discretisation::Exact)
      .value("EULER", OceanCurrentConfig::Discretisation::Euler);
  occ.def(py::init<>())
      .def_readwrite("mode", &OceanCurrentConfig::mode)
      .def_readwrite("discretisation", &OceanCurrentConfig::discretisation)
      .def_readwrite("step", &OceanCurrentConfig::step)
      .def_readwrite("speed", &OceanCurrentConfig::speed)
      .def_readwrite("direction", &OceanCurrentConfig::direction)
      .def_readwrite("vertical", &OceanCurrentConfig::vertical)
      .def_readwrite("seed", &OceanCurrentConfig::seed);

  py::class_<OceanCurrent>(m, "OceanCurrent")
      .def(py::init<const OceanCurrentConfig&, const std::string&>(), py::arg("config"),
           py::arg("key_prefix") = "current", "ValueError naming the key for a bad configuration.")
      .def("step", &OceanCurrent::step)
      .def("advance_to", &OceanCurrent::advance_to, py::arg("t"))
      .def_property_readonly("time", &OceanCurrent::time)
      .def_property_readonly("speed", &OceanCurrent::speed)
      .def_property_readonly("direction", &OceanCurrent::direction)
      .def_property_readonly("vertical", &OceanCurrent::vertical)
      .def(
          "sequence",
          [](OceanCurrent& c, int steps) {
            Eigen::MatrixXd out(steps, 2);
            for (int k = 0; k < steps; ++k) {
              c.step();
              out(k, 0) = c.speed();
              out(k, 1) = c.direction();
            }
            return out;
          },
          py::arg("steps"), "The next `steps` values as a (steps, 2) array of [speed, direction].");

  py::class_<SensorConfig>(m, "SensorConfig")
      .def(py::init<>())
      .def_readwrite("kind", &SensorConfig::kind)
      .def_readwrite("name", &SensorConfig::name)
      .def_readwrite("states", &SensorConfig::states)
      .def_readwrite("rate", &SensorConfig::rate)
      .def_readwrite("offset", &SensorConfig::offset)
      .def_readwrite("noise_std", &SensorConfig::noise_std)
      .def_readwrite("bias_walk", &SensorConfig::bias_walk)
      .def_property(
          "dropouts",
          [](const SensorConfig& c) {
            std::vector<std::pair<double, double>> out;
            for (const Interval& i : c.dropouts) out.emplace_back(i.begin, i.end);
            return out;
          },
          [](SensorConfig& c, const std::vector<std::pair<double, double>>& v) {
            c.dropouts.clear();
            for (const auto& [b, e] : v) c.dropouts.push_back({b, e});
          },
          "[(begin, end), ...] in s: no samples in [begin, end).");
  m.def("default_sensor", &default_sensor, py::arg("kind"), py::arg("key") = "",
        "The data-sheet defaults of a sensor kind (docs/estimation.md).");
  m.def("sensor_kinds", &sensor_kinds);

  py::class_<SensorSuiteConfig>(m, "SensorSuiteConfig")
      .def(py::init([](std::vector<SensorConfig> sensors, std::uint64_t seed) {
             return SensorSuiteConfig{std::move(sensors), seed};
           }),
           py::arg("sensors") = std::vector<SensorConfig>{}, py::arg("seed") = 0)
      .def_readwrite("sensors", &SensorSuiteConfig::sensors)
      .def_readwrite("seed", &SensorSuiteConfig::seed);

  py::class_<Measurement>(m, "Measurement")
      .def_readonly("time", &Measurement::time)
      .def_readonly("sensors", &Measurement::sensors)
      .def_readonly("y", &Measurement::y)
      .def_readonly("states", &Measurement::states)
      .def_readonly("bias_states", &Measurement::bias_states)
      .def_readonly("r", &Measurement::r)
      .def("H", &Measurement::H, py::arg("n_states"))
      .def("R", &Measurement::R);

  py::class_<SensorSuite>(m, "SensorSuite")
      .def(py::init<const SensorSuiteConfig&, const std::vector<std::string>&, const std::vector<bool>&,
                    const std::string&>(),
           py::arg("config"), py::arg("state_names"), py::arg("angle_states"), py::arg("key") = "sensors")
      .def("next_time", &SensorSuite::next_time)
      .def(
          "sample",
          [](SensorSuite& s, const Eigen::VectorXd& x) { return s.sample(x.data()); }, py::arg("x_true"))
      .def("sensor_names", &SensorSuite::sensor_names);

  py::class_<EkfConfig>(m, "EkfConfig")
      .def(py::init<>())
      .def_readwrite("x0", &EkfConfig::x0)
      .def_readwrite("P0_diagonal", &EkfConfig::P0_diagonal)
      .def_readwrite("Q_diagonal", &EkfConfig::Q_diagonal)
      .def_readwrite("max_step", &EkfConfig::max_step);

  py::class_<Innovation>(m, "Innovation")
      .def_readonly("time", &Innovation::time)
      .def_readonly("nu", &Innovation::nu)
      .def_readonly("S_diagonal", &Innovation::S_diagonal)
      .def_readonly("nis", &Innovation::nis)
      .def_readonly("dimension", &Innovation::dimension);

  py::class_<Ekf>(m, "Ekf", "Continuous-discrete EKF on the plant's exact Jacobian (docs/estimation.md).")
      .def(py::init<std::shared_ptr<const qsscontrol::Plant>, const EkfConfig&, double, const std::string&>(),
           py::arg("plant"), py::arg("config"), py::arg("t0") = 0.0, py::arg("key") = "estimator")
      .def("predict", &Ekf::predict, py::arg("t"), py::arg("u"))
      .def("update", &Ekf::update, py::arg("measurement"), py::return_value_policy::copy)
      .def_property_readonly("time", &Ekf::time)
      .def_property_readonly("state", &Ekf::state)
      .def_property_readonly("covariance", &Ekf::covariance)
      .def("nees", &Ekf::nees, py::arg("x_true"));

  py::class_<FilterRunConfig>(m, "FilterRunConfig")
      .def(py::init<>())
      .def_readwrite("x0", &FilterRunConfig::x0)
      .def_readwrite("u", &FilterRunConfig::u)
      .def_readwrite("ekf", &FilterRunConfig::ekf)
      .def_readwrite("sensors", &FilterRunConfig::sensors)
      .def_readwrite("duration", &FilterRunConfig::duration)
      .def_readwrite("truth_step", &FilterRunConfig::truth_step)
      .def_readwrite("output_step", &FilterRunConfig::output_step)
      .def_readwrite("seed", &FilterRunConfig::seed)
      .def_readwrite("estimate_biases", &FilterRunConfig::estimate_biases)
      .def_readwrite("bias_P0", &FilterRunConfig::bias_P0);

  py::class_<FilterRunResult>(m, "FilterRunResult")
      .def_readonly("state_dimension", &FilterRunResult::state_dimension)
      .def_readonly("state_names", &FilterRunResult::state_names)
      .def_readonly("times", &FilterRunResult::times)
      .def_readonly("nees", &FilterRunResult::nees)
      .def_readonly("errors", &FilterRunResult::errors)
      .def_readonly("sigmas", &FilterRunResult::sigmas)
      .def_readonly("update_times", &FilterRunResult::update_times)
      .def_readonly("nis", &FilterRunResult::nis)
      .def_readonly("nis_dimension", &FilterRunResult::nis_dimension);

  m.def(
      "npsauv_in_current",
      [](double speed, double direction, double vertical, const std::string& variant) {
        return std::make_shared<qsscontrol::NpsAuv>(variant, speed, direction, vertical);
      },
      py::arg("current_speed"), py::arg("current_direction") = 0.0, py::arg("current_vertical") = 0.0,
      py::arg("variant") = "toolbox",
      "The NPS AUV II in a current constant in NED: npsauv.m's forces at nu - nu_c "
      "(docs/estimation.md); a zero current is npsauv.m exactly.");

  m.def("run_filter", &run_filter, py::arg("plant"), py::arg("config"), py::call_guard<py::gil_scoped_release>(),
        "A truth run (RK4 with process noise), the sensors and the EKF on it, all in C++.");

  // The estimation tables of a scenario (Scenario.estimation) and the loop's record.
  py::class_<TruthConfig>(m, "TruthConfig", "How the truth differs from the controller's model ([truth]).")
      .def(py::init<>())
      .def_readwrite("damping_scale", &TruthConfig::damping_scale)
      .def_readwrite("ballast", &TruthConfig::ballast)
      .def_property(
          "ballast_position", [](const TruthConfig& c) { return std::vector<double>{c.ballast_position[0], c.ballast_position[1], c.ballast_position[2]}; },
          [](TruthConfig& c, const std::vector<double>& v) {
            if (v.size() != 3) throw py::value_error("truth.ballast_position needs 3 values [x, y, z] (m)");
            c.ballast_position = Eigen::Vector3d(v[0], v[1], v[2]);
          })
      .def_readwrite("input_bias", &TruthConfig::input_bias)
      .def_readwrite("step", &TruthConfig::step);
  py::class_<EstimatorConfig>(m, "EstimatorConfig", "The [estimator] table: the state source and the EKF.")
      .def(py::init<>())
      .def_readwrite("source", &EstimatorConfig::source)
      .def_readwrite("P0", &EstimatorConfig::P0)
      .def_readwrite("Q", &EstimatorConfig::Q)
      .def_readwrite("max_step", &EstimatorConfig::max_step)
      .def_readwrite("true_period", &EstimatorConfig::true_period)
      .def_readwrite("injection", &EstimatorConfig::injection);
  py::class_<EstimationSettings>(m, "EstimationSettings",
                                 "[truth], [current], [sensors.<name>] and [estimator] of a scenario.")
      .def(py::init<>())
      .def_readwrite("has_truth", &EstimationSettings::has_truth)
      .def_readwrite("has_current", &EstimationSettings::has_current)
      .def_readwrite("has_estimator", &EstimationSettings::has_estimator)
      .def_readwrite("truth", &EstimationSettings::truth)
      .def_readwrite("current", &EstimationSettings::current)
      .def_readwrite("sensors", &EstimationSettings::sensors)
      .def_readwrite("estimator", &EstimationSettings::estimator)
      .def("enabled", &EstimationSettings::enabled);
  // Scenario.estimation, on the class bind_controller registered (bound here, after the
  // settings' own class, so that its signature names the Python type).
  auto scenario = py::reinterpret_borrow<py::class_<qsscontrol::Scenario>>(m.attr("Scenario"));
  scenario.def_readwrite("estimation", &qsscontrol::Scenario::estimation,
                         "[truth], [current], [sensors.<name>], [estimator] (none: the paper's loop).");
}

// The record of a run with a separate truth, for the result dict (bindings/controller.cpp).
py::dict estimation_record_to_dict(EstimationRecord&& r) {
  py::dict out;
  out["source"] = r.source;
  const auto n = static_cast<py::ssize_t>(r.n_states);
  if (r.source.empty()) return out;
  out["x_model"] = take_rows(std::move(r.x_model), n);
  out["sigma"] = r.sigma.empty() ? take_rows(std::vector<double>{}, n) : take_rows(std::move(r.sigma), n);
  out["sensor_names"] = r.sensor_names;
  out["measurement_times"] = take(std::move(r.measurement_times));
  out["measurement_sensors"] = take(std::move(r.measurement_sensors));
  out["measurement_states"] = take(std::move(r.measurement_states));
  out["measurement_values"] = take(std::move(r.measurement_values));
  out["innovations"] = take(std::move(r.innovations));
  out["innovation_variances"] = take(std::move(r.innovation_variances));
  out["update_times"] = take(std::move(r.update_times));
  out["nis"] = take(std::move(r.nis));
  out["nis_dimension"] = take(std::move(r.nis_dimension));
  out["truth_steps"] = r.truth_steps;
  out["injections"] = r.injections;
  out["requantised"] = r.requantised;
  return out;
}
