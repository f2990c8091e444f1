// A sampled-data controller whose law is a callback: the same sampling, rate limit and
// zero-order hold as the PID and SMC adapters (it is SampledBaseline with a CallbackLaw), so a
// law written elsewhere (a Python MPC, a test's PD law) runs in the QSS2 closed loop exactly as
// the C++ baselines do. Each sample reads the state from the StateSource and the held inputs
// from the Actuators and calls
//   step(t, x, u_held, u_cmd)
// with u_cmd pre-filled with u_held: the law overwrites the inputs it drives (the others are
// ignored). References (depth, heading, surge, through the plant's roles), the thrust preset
// and the start state reach the law through the other callbacks. The callbacks run on the
// executor's thread; a callback that throws ends the run with its exception.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "controllers/baseline_controllers.hpp"
#include "plant_descriptor.hpp"
#include "scenario.hpp"

namespace qsscontrol::baselines {

struct CallbackLawConfig {
  double period = 0.1;  // [s]
};

class CallbackLaw {
 public:
  struct Callbacks {
    // Required: one sample. u_cmd holds u_held on entry.
    std::function<void(double t, const double* x, const double* u_held, double* u_cmd)> step;
    // Optional: the references changed (also called once at construction).
    std::function<void(double depth, double heading, double speed)> references;
    // Optional: the run starts from state x.
    std::function<void(const double* x)> reset;
    // Optional: the thrust input's preset (the trim rpm of a new speed).
    std::function<void(double rpm)> speed_feedforward;
  };

  // n_inputs: the size of u (the scratch copy of the held inputs is allocated here, once).
  CallbackLaw(double period, int n_inputs, Callbacks callbacks);

  const CallbackLawConfig& config() const { return config_; }
  void set_references(double depth, double heading, double speed);
  void set_speed_feedforward(double rpm);
  void reset(const double* x);
  // u: in, the held inputs; out, the commands.
  void step(double t, const double* x, double* u);

 private:
  CallbackLawConfig config_;
  Callbacks callbacks_;
  std::vector<double> held_;
};

using CallbackController = SampledBaseline<CallbackLaw>;
extern template class SampledBaseline<CallbackLaw>;

// The inputs the PID and SMC adapters drive: delta_r and delta_s where the plant has them, and
// its thrust input.
std::vector<int> default_driven_inputs(const PlantDescriptor& d);

// Makes the law's callbacks for one run; called once per run, when the loop is built, with the
// number of states and inputs of the plant.
using CallbackLawMaker = std::function<CallbackLaw::Callbacks(int n_states, int n_inputs)>;

// The factory of a ScenarioRun that flies the scenario under a callback law sampled every
// `period` s, driving the inputs `driven` (indices; empty: the plant's rudder, stern plane and
// thrust roles, as the PID and SMC adapters). Its initial references are the scenario's
// objective terms in depth, heading and surge (else the state at the start), and the thrust
// preset is the scenario's u_f, as for the adapters. `times`: each sample's wall time.
ControllerFactory make_callback_factory(const std::string& name, double period, CallbackLawMaker make_law,
                                        const PlantConfig& plant, std::vector<int> driven = {},
                                        std::shared_ptr<UpdateTimes> times = nullptr);

}  // namespace qsscontrol::baselines
