#include "controllers/callback_controller.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "controllers/controller_registry.hpp"
#include "plant_descriptor.hpp"

namespace qsscontrol::baselines {

CallbackLaw::CallbackLaw(double period, int n_inputs, Callbacks callbacks)
    : callbacks_(std::move(callbacks)), held_(static_cast<std::size_t>(std::max(n_inputs, 0)), 0.0) {
  if (!(std::isfinite(period) && period > 0.0))
    throw std::invalid_argument("callback controller: period must be > 0, got " + std::to_string(period));
  if (!callbacks_.step) throw std::invalid_argument("callback controller: no step callback");
  config_.period = period;
}

void CallbackLaw::set_references(double depth, double heading, double speed) {
  if (callbacks_.references) callbacks_.references(depth, heading, speed);
}

void CallbackLaw::set_speed_feedforward(double rpm) {
  if (callbacks_.speed_feedforward) callbacks_.speed_feedforward(rpm);
}

void CallbackLaw::reset(const double* x) {
  if (callbacks_.reset) callbacks_.reset(x);
}

void CallbackLaw::step(double t, const double* x, double* u) {
  // The law sees the held inputs unchanged whatever it writes into u_cmd.
  std::copy(u, u + held_.size(), held_.begin());
  callbacks_.step(t, x, held_.data(), u);
}

std::vector<int> default_driven_inputs(const PlantDescriptor& d) {
  std::vector<int> driven;
  const std::vector<std::string> names = d.input_names();
  for (const char* plane : {"delta_r", "delta_s"}) {
    const auto it = std::find(names.begin(), names.end(), plane);
    if (it != names.end()) driven.push_back(static_cast<int>(it - names.begin()));
  }
  if (d.roles.thrust >= 0) driven.push_back(d.roles.thrust);
  return driven;
}

ControllerFactory make_callback_factory(const std::string& name, double period, CallbackLawMaker make_law,
                                        const PlantConfig& plant, std::vector<int> driven,
                                        std::shared_ptr<UpdateTimes> times) {
  if (!make_law) throw std::invalid_argument(name + ": no law");
  if (!(std::isfinite(period) && period > 0.0))
    throw std::invalid_argument(name + ": period must be > 0, got " + std::to_string(period));
  const PlantDescriptor d = describe_plant(plant);
  if (driven.empty()) driven = default_driven_inputs(d);
  for (int i : driven)
    if (i < 0 || i >= d.n_inputs())
      throw std::invalid_argument(name + ": driven input " + std::to_string(i) + " out of range (the plant has " +
                                  std::to_string(d.n_inputs()) + " inputs)");
  return [name, period, make_law, d, driven, times](Integrator& integrator, Actuators& actuators,
                                                    const StateSource& source,
                                                    const ControllerConfig& config) -> std::unique_ptr<ClosedLoopController> {
    double depth = 0.0, heading = 0.0, speed = 0.0;
    initial_references(config, d.roles, integrator, depth, heading, speed);
    CallbackLaw law(period, actuators.n_inputs(), make_law(source.n_states(), actuators.n_inputs()));
    auto controller = std::make_unique<CallbackController>(name, std::move(law), integrator, actuators, source,
                                                           d.roles, driven, depth, heading, speed, times);
    // As the PID and SMC: the references the law follows are written into the objectives, which
    // the loop records (guided and changed references included).
    controller->mirror_references(config.objectives);
    const int thrust = d.roles.thrust;
    if (thrust >= 0) {
      const double now = integrator.executor().now();
      const double initial_rpm = integrator.input(thrust, now);
      controller->set_preset(thrust, config.u_f.size() > thrust ? config.u_f[thrust] : initial_rpm);
    }
    return controller;
  };
}

}  // namespace qsscontrol::baselines
