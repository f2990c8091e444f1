// Bindings of the baseline control laws: the PID autopilots of SIMremus100.m and
// the sliding-mode autopilots of Healey and Lienard (1993), as sampled-data laws with numpy
// in and out. The closed-loop wrapping (period, zero-order hold) is the controller
// interface's job; these give Python the laws themselves, for tests and tuning scripts.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <optional>
#include <stdexcept>
#include <string>

#include "arrays.hpp"
#include "controllers/controller_registry.hpp"
#include "controllers/pid_autopilot.hpp"
#include "controllers/smc_autopilot.hpp"
#include "scenario.hpp"

namespace py = pybind11;

// Defined in bindings/controller.cpp.
namespace qsscontrol::bindings {
pybind11::dict scenario_result_to_python(ScenarioResult&& r);
}  // namespace qsscontrol::bindings

using namespace qsscontrol::baselines;

namespace {

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

void check_vector(const Array& a, int size, const char* what) {
  if (a.ndim() != 1 || a.shape(0) != size)
    throw std::invalid_argument(std::string(what) + " must be a 1-D array of " + std::to_string(size) +
                                " values");
}

// One step of a law: x in, the input vector out (a copy of `u` with the driven entries
// overwritten, or zeros elsewhere without `u`).
template <class Law>
py::array_t<double> step_law(Law& law, double t, const Array& x, const std::optional<Array>& u,
                             int n_states, int n_inputs) {
  check_vector(x, n_states, "x");
  py::array_t<double> out(n_inputs);
  double* o = out.mutable_data();
  if (u) {
    check_vector(*u, n_inputs, "u");
    for (int i = 0; i < n_inputs; ++i) o[i] = u->data()[i];
  } else {
    for (int i = 0; i < n_inputs; ++i) o[i] = 0.0;
  }
  law.step(t, x.data(), o);
  return out;
}

// A closed-loop scenario (`_core.Scenario`, as run_scenario takes) under the controller `kind` with
// `gains` over its defaults; the result dict gains "update_times" (wall time of each control
// calculation, s), "timed_updates" and "update_time_total".
py::dict run_with_controller(const qsscontrol::Scenario& scenario, const std::string& kind, const Gains& gains,
                             std::size_t memory_budget, bool timed) {
  auto times = std::make_shared<UpdateTimes>();
  // Untimed ODC is the scenario's own controller (reallocations need it).
  const qsscontrol::ControllerFactory factory =
      make_controller_factory(kind, gains, scenario.plant, timed ? times : nullptr, &scenario);
  // The kind asked for, whatever the scenario's own [controller] says (untimed ODC has an empty
  // factory, which would otherwise fly the scenario's kind).
  qsscontrol::Scenario chosen = scenario;
  chosen.controller = {kind, gains};
  qsscontrol::ScenarioRun runner(chosen, memory_budget, factory);
  {
    py::gil_scoped_release release;
    runner.advance(scenario.t_end, qsscontrol::bindings::check_python_signals);
  }
  py::dict out = qsscontrol::bindings::scenario_result_to_python(runner.take_result());
  std::vector<double> samples = times->samples();
  out["update_times"] = qsscontrol::bindings::take(std::move(samples));
  out["timed_updates"] = times->count();
  out["update_time_total"] = times->total();
  return out;
}

void bind_registry(py::module_& m) {
  m.def("controller_kinds", &controller_kinds,
        "The controller kinds a scenario can choose, in registration order: odc, pid, smc, mpc and any "
        "registered since.");
  m.def(
      "controller_gain_table",
      [](const std::string& kind) {
        py::list rows;
        for (const GainRow& g : controller_kind(kind).gains) {
          py::dict row;
          row["name"] = g.name;
          row["default"] = g.has_default ? py::object(py::float_(g.default_value)) : py::object(py::none());
          row["rule"] = gain_rule_name(g.rule);
          row["rule_text"] = gain_rule_text(g.rule);
          row["doc"] = g.doc;
          rows.append(row);
        }
        return rows;
      },
      py::arg("kind"),
      "The gain table of a controller kind: one dict per gain (name, default (None: the vehicle's tuned value or "
      "the scenario's), rule, rule_text as the messages say it, doc), in the table's order. ValueError for an "
      "unknown kind.");
  m.def(
      "controller_kind_info",
      [](const std::string& kind) {
        const ControllerKind k = controller_kind(kind);
        py::dict out;
        out["name"] = k.name;
        out["description"] = k.description;
        out["sampled"] = k.sampled;
        out["needs_python"] = k.needs_python;
        out["has_factory"] = static_cast<bool>(k.make);
        return out;
      },
      py::arg("kind"),
      "A controller kind's flags: name, description, sampled (a sampled-data law; False: the loop's own ODC), "
      "needs_python (its law is Python's, its settings Python's table), has_factory (it can run now).");
  m.def("controller_gain_names", &gain_names, py::arg("kind"), "The gain names of a controller kind.");
  m.def("controller_default_gains", &default_gains, py::arg("kind"), py::arg("plant_model"),
        "The tuned gains of a kind for a plant model (docs/baselines.md); ValueError without defaults.");
  m.def("simremus100_pid_gains", &simremus100_pid_gains,
        "SIMremus100.m's PID settings (PidAutopilotConfig.simremus100()) as pid gains.");
  m.def(
      "resolve_controller_gains",
      [](const std::string& kind, const Gains& gains, const std::string& model) {
        qsscontrol::PlantConfig plant;
        plant.model = model;
        return resolve_gains(kind, gains, plant);
      },
      py::arg("kind"), py::arg("gains"), py::arg("plant_model"),
      "The defaults with `gains` over them, checked (ValueError naming controller.<kind>.<gain>).");
  m.def("run_with_controller", &run_with_controller, py::arg("scenario"), py::arg("kind"),
        py::arg("gains") = Gains{}, py::arg("memory_budget") = 0, py::arg("timed") = true,
        "Runs a scenario dict under controller `kind` (odc, pid, smc) with gains over the defaults; the "
        "result dict also has update_times (s per control calculation), timed_updates, update_time_total. "
        "timed=False: no per-update timing (for odc: the scenario's own controller, which reallocations need).");
}

void bind_smc(py::module_& m) {
  using C = SlidingModeChannelConfig;
  py::class_<C>(m, "SlidingModeChannelConfig",
                "One plane of the sliding-mode autopilot: u = input_trim - k.x_tilde - (eta / s_dot_b) "
                "tanh(s.x_tilde / phi), clamped to +-limit.")
      .def(py::init<>())
      .def_readwrite("input", &C::input)
      .def_readwrite("states", &C::states)
      .def_readwrite("trim", &C::trim)
      .def_readwrite("k", &C::k)
      .def_readwrite("s", &C::s)
      .def_readwrite("wrap", &C::wrap)
      .def_readwrite("error_limit", &C::error_limit)
      .def_readwrite("reference_slot", &C::reference_slot)
      .def_readwrite("s_dot_b", &C::s_dot_b)
      .def_readwrite("eta", &C::eta)
      .def_readwrite("phi", &C::phi)
      .def_readwrite("input_trim", &C::input_trim)
      .def_readwrite("limit", &C::limit);

  py::class_<SmcAutopilotConfig>(m, "SmcAutopilotConfig", "Sliding-mode autopilot: steering, diving, speed.")
      .def(py::init<>())
      .def("check", &SmcAutopilotConfig::check, "ValueError naming the field for a bad value.")
      .def_readwrite("n_states", &SmcAutopilotConfig::n_states)
      .def_readwrite("n_inputs", &SmcAutopilotConfig::n_inputs)
      .def_readwrite("surge", &SmcAutopilotConfig::surge)
      .def_readwrite("propeller", &SmcAutopilotConfig::propeller)
      .def_readwrite("period", &SmcAutopilotConfig::period)
      .def_readwrite("steering", &SmcAutopilotConfig::steering)
      .def_readwrite("diving", &SmcAutopilotConfig::diving)
      .def_readwrite("speed", &SmcAutopilotConfig::speed)
      .def_readwrite("anti_windup", &SmcAutopilotConfig::anti_windup);

  py::class_<SmcAutopilot>(m, "SmcAutopilot", R"doc(
Sliding-mode autopilots after Healey and Lienard (1993): per plane, a linear state feedback that
places the linearised subsystem's poles (one at zero) and a boundary-layer switching term on the
sliding surface s (the left eigenvector of the zero pole). Sampled data: step() once per period.
)doc")
      .def(py::init<const SmcAutopilotConfig&>(), py::arg("config"))
      .def_property_readonly("config", &SmcAutopilot::config)
      .def("set_references", &SmcAutopilot::set_references, py::arg("depth"), py::arg("heading"),
           py::arg("speed") = 0.0)
      .def(
          "reset",
          [](SmcAutopilot& law, const Array& x) {
            check_vector(x, law.config().n_states, "x");
            law.reset(x.data());
          },
          py::arg("x"))
      .def(
          "step",
          [](SmcAutopilot& law, double t, const Array& x, const std::optional<Array>& u) {
            return step_law(law, t, x, u, law.config().n_states, law.config().n_inputs);
          },
          py::arg("t"), py::arg("x"), py::arg("u") = py::none(),
          "One sample: the input vector to hold for one period (u's other entries copied, or 0).")
      .def_property_readonly("steering_sigma", &SmcAutopilot::steering_sigma)
      .def_property_readonly("diving_sigma", &SmcAutopilot::diving_sigma)
      .def_property_readonly("propeller", &SmcAutopilot::propeller)
      .def_property_readonly("steps", &SmcAutopilot::steps);
}

}  // namespace

void bind_baselines(py::module_& m) {
  py::class_<AutopilotIndices>(m, "AutopilotIndices",
                               "Where a baseline law reads the state and writes the inputs (-1: input not driven).")
      .def(py::init<>())
      .def_readwrite("n_states", &AutopilotIndices::n_states)
      .def_readwrite("n_inputs", &AutopilotIndices::n_inputs)
      .def_readwrite("surge", &AutopilotIndices::surge)
      .def_readwrite("heave", &AutopilotIndices::heave)
      .def_readwrite("pitch_rate", &AutopilotIndices::pitch_rate)
      .def_readwrite("yaw_rate", &AutopilotIndices::yaw_rate)
      .def_readwrite("depth", &AutopilotIndices::depth)
      .def_readwrite("pitch", &AutopilotIndices::pitch)
      .def_readwrite("heading", &AutopilotIndices::heading)
      .def_readwrite("rudder", &AutopilotIndices::rudder)
      .def_readwrite("stern", &AutopilotIndices::stern)
      .def_readwrite("propeller", &AutopilotIndices::propeller);

  py::class_<SpeedLoopConfig>(m, "SpeedLoopConfig",
                              "Propeller: rate-limited move towards feedforward + kp (u_ref - u) + ki int(u_ref - u).")
      .def(py::init<>())
      .def_readwrite("initial", &SpeedLoopConfig::initial)
      .def_readwrite("feedforward", &SpeedLoopConfig::feedforward)
      .def_readwrite("kp", &SpeedLoopConfig::kp)
      .def_readwrite("ki", &SpeedLoopConfig::ki)
      .def_readwrite("rate_per_step", &SpeedLoopConfig::rate_per_step)
      .def_readwrite("limit", &SpeedLoopConfig::limit)
      .def_readwrite("toolbox_dither", &SpeedLoopConfig::toolbox_dither);

  py::class_<PidAutopilotConfig>(m, "PidAutopilotConfig",
                                 "Gains and limits of the PID autopilots (defaults: SIMremus100.m's values, "
                                 "with conditional-integration anti-windup).")
      .def(py::init<>())
      .def_static("simremus100", &PidAutopilotConfig::simremus100,
                  "SIMremus100.m method 1 exactly: no anti-windup, the toolbox's dithering propeller ramp.")
      .def("check", &PidAutopilotConfig::check, "ValueError naming the field for a bad value.")
      .def_readwrite("indices", &PidAutopilotConfig::indices)
      .def_readwrite("period", &PidAutopilotConfig::period)
      .def_readwrite("heading_ref_omega", &PidAutopilotConfig::heading_ref_omega)
      .def_readwrite("heading_ref_zeta", &PidAutopilotConfig::heading_ref_zeta)
      .def_readwrite("heading_ref_rate_limit", &PidAutopilotConfig::heading_ref_rate_limit)
      .def_readwrite("heading_lambda", &PidAutopilotConfig::heading_lambda)
      .def_readwrite("heading_kd", &PidAutopilotConfig::heading_kd)
      .def_readwrite("nomoto_gain", &PidAutopilotConfig::nomoto_gain)
      .def_readwrite("nomoto_time", &PidAutopilotConfig::nomoto_time)
      .def_readwrite("rudder_limit", &PidAutopilotConfig::rudder_limit)
      .def_readwrite("rudder_sign", &PidAutopilotConfig::rudder_sign)
      .def_readwrite("depth_filter_omega", &PidAutopilotConfig::depth_filter_omega)
      .def_readwrite("depth_kp", &PidAutopilotConfig::depth_kp)
      .def_readwrite("depth_integral_time", &PidAutopilotConfig::depth_integral_time)
      .def_readwrite("depth_gradient_gain", &PidAutopilotConfig::depth_gradient_gain)
      .def_readwrite("steep_ratio", &PidAutopilotConfig::steep_ratio)
      .def_readwrite("pitch_command_limit", &PidAutopilotConfig::pitch_command_limit)
      .def_readwrite("pitch_kp", &PidAutopilotConfig::pitch_kp)
      .def_readwrite("pitch_kd", &PidAutopilotConfig::pitch_kd)
      .def_readwrite("pitch_ki", &PidAutopilotConfig::pitch_ki)
      .def_readwrite("stern_limit", &PidAutopilotConfig::stern_limit)
      .def_readwrite("stern_sign", &PidAutopilotConfig::stern_sign)
      .def_readwrite("speed", &PidAutopilotConfig::speed)
      .def_readwrite("anti_windup", &PidAutopilotConfig::anti_windup);

  py::class_<PidAutopilot>(m, "PidAutopilot", R"doc(
PID autopilots in the structure of the MSS toolbox's SIMremus100.m (method 1): heading reference
model and integral PID on the rudder, low-pass depth command, gradient pitch command and pitch PID
on the stern plane, rate-limited propeller. Sampled data: call step() once per config.period.
)doc")
      .def(py::init<const PidAutopilotConfig&>(), py::arg("config"))
      .def_property_readonly("config", &PidAutopilot::config)
      .def("set_references", &PidAutopilot::set_references, py::arg("depth"), py::arg("heading"),
           py::arg("speed") = 0.0, "Depth (m), heading (rad), surge speed (m/s, used by a speed PI).")
      .def(
          "reset",
          [](PidAutopilot& law, const Array& x) {
            check_vector(x, law.config().indices.n_states, "x");
            law.reset(x.data());
          },
          py::arg("x"), "Start from state x (heading reference at x's heading, integrators at 0).")
      .def(
          "step",
          [](PidAutopilot& law, double t, const Array& x, const std::optional<Array>& u) {
            const auto& ix = law.config().indices;
            return step_law(law, t, x, u, ix.n_states, ix.n_inputs);
          },
          py::arg("t"), py::arg("x"), py::arg("u") = py::none(),
          "One sample: the input vector to hold for one period (u's other entries copied, or 0).")
      .def_property_readonly("depth_command", &PidAutopilot::depth_command, "z_d used in the last step (m).")
      .def_property_readonly("pitch_command", &PidAutopilot::pitch_command, "theta_d after the last step (rad).")
      .def_property_readonly("heading_reference", &PidAutopilot::heading_reference, "psi_d after the last step.")
      .def_property_readonly("yaw_rate_reference", &PidAutopilot::yaw_rate_reference, "r_d after the last step.")
      .def_property_readonly("yaw_acceleration_reference", &PidAutopilot::yaw_acceleration_reference)
      .def_property_readonly("propeller", &PidAutopilot::propeller, "n after the last step (rpm).")
      .def_property_readonly("steps", &PidAutopilot::steps);

  m.def("ssa", &ssa, py::arg("angle"), "The toolbox's smallest signed angle, in [-pi, pi).");

  bind_smc(m);
  bind_registry(m);
}
