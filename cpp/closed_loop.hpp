// The closed loop of a scenario, assembled in one place from its components:
//
//   plant (registry) -> Integrator ([quantum] method) --events--> ControllerDriver -> OdcController
//        ^                   |  x, x_bar, x_dot            (ClosedLoopController)
//        |                   v                                   |
//        |              TrueState (StateSource) ----------------+ slopes
//        |                                                      v
//        +----- input trajectories <----------------------- Actuators (limits, stops, faults)
//
//   Guidance (reference source, time events) -> controller.set_reference / set_preset
//   TimeEvents (reference changes, faults, reallocations), ScenarioSampler, EnvelopeMonitor.
//
// Everything above the integrator knows the plant only through its descriptor.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "actuators.hpp"
#include "control.hpp"
#include "controllers/odc/odc_controller.hpp"
#include "guidance.hpp"
#include "plant_descriptor.hpp"
#include "scenario.hpp"
#include "simulation.hpp"
#include "state_source.hpp"

namespace qsscontrol {

class EnvelopeMonitor;
class ScenarioSampler;
namespace estimation {
class EstimatedLoop;
}

// A scenario whose plant-dependent values are left out takes them from the descriptor: the
// inputs start at trim(x0), u_f = trim(x0 with every reference in its state), limits, rate
// limits and penalties are the descriptor's, dq_min is 0.3 dq_rel scale. Checks the sizes.
Scenario complete_scenario(const Scenario& scenario, const PlantDescriptor& plant);

struct ClosedLoop {
  // make_controller empty: objective directed control (OdcController).
  ClosedLoop(const Scenario& scenario, std::size_t memory_budget, const ControllerFactory& make_controller = {});
  ~ClosedLoop();
  ClosedLoop(const ClosedLoop&) = delete;
  ClosedLoop& operator=(const ClosedLoop&) = delete;

  Scenario scenario;  // completed (complete_scenario)
  PlantDescriptor descriptor;
  std::shared_ptr<Plant> plant;
  Executor executor;
  std::unique_ptr<Integrator> qss;  // made by make_integrator (qss/methods.hpp)
  Profile profile;
  std::unique_ptr<Actuators> actuators;
  std::unique_ptr<TrueState> source;
  std::vector<std::shared_ptr<QuadraticObjective>> quadratic;
  std::map<std::string, int> objective_index;
  std::unique_ptr<ClosedLoopController> controller;
  OdcController* odc = nullptr;  // the controller when it is ODC (horizons, reallocations)
  std::unique_ptr<ControllerDriver> driver;
  // The truth apart from the model, when the scenario has estimation tables (else null).
  std::unique_ptr<estimation::EstimatedLoop> estimated;
  TimeEvents time_events;
  std::unique_ptr<Guidance> guidance;
  ScenarioResult result;
  std::unique_ptr<ScenarioSampler> sampler;
  std::unique_ptr<EnvelopeMonitor> envelope;
  double wall_time = 0.0;
  bool taken = false;

 private:
  void add_scenario_events();
  int objective_named(const std::string& name) const;
  // u_f of the thrust input for a new surge speed reference: the plant's trim there.
  double thrust_preset(double speed, double time) const;
};

}  // namespace qsscontrol
