// What a plant says about itself: names, units, limits, default penalties and quanta, trim,
// reference ranges, safe envelope and the roles of its states. The scenario, guidance,
// validation, bindings and Python layers read this instead of knowing the vehicle, so adding a
// plant is its model file, its descriptor and one line in the registry (plants/registry.cpp).
// What the controllers and the estimation's truth model need of a vehicle (its tuned baseline
// gains, its rigid-body data) is here too, written in the vehicle's own files.
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "plant.hpp"

namespace qsscontrol {

struct StateInfo {
  std::string name, unit;
  // The state's typical magnitude in a manoeuvre: the default minimum quantum is
  // 0.3 dq_rel scale, so that every state is resolved to the same relative accuracy.
  double scale = 1.0;
  bool angle = false;  // x and x + 2 pi are the same attitude
};

struct InputInfo {
  std::string name, unit;
  double lower = -kUnbounded, upper = kUnbounded;  // saturation the controller keeps to (default)
  double rate_limit = kUnbounded;                  // |u_dot| <= rate_limit, > 0
  double penalty = 0.0;                            // default diagonal of P
  // Where the model itself clips the input (npsauv.m's +-1500 rpm): a scenario's limits must
  // lie within, since beyond it a slope would move nothing.
  double model_lower = -kUnbounded, model_upper = kUnbounded;
  static constexpr double kUnbounded = 1e300;
};

// The values a reference of a state may take (e.g. a speed the propeller can sustain).
struct ReferenceRange {
  int state;
  double lower, upper;
  std::string reason;  // "what 0..1500 rpm sustain"
};

// Which state plays which part, for guidance and the speed feed-forward (-1: the plant has
// no such state). Positions are NED; heading is the yaw angle.
struct PlantRoles {
  int surge = -1, heading = -1, north = -1, east = -1, depth = -1;
  int thrust = -1;  // the input whose preset u_f follows the surge speed reference
};

// The reference ranges of a vehicle whose state holds a depth (z down, NED) and a pitch angle
// (Euler angles): a depth at or below the surface, a pitch short of the singularity at
// |theta| = pi/2.
std::vector<ReferenceRange> depth_and_pitch_ranges(int depth, int pitch);

// A 6-DOF vehicle's rigid-body data, for a truth model that adds a force (ballast) or scales
// the damping (estimation/estimated_loop.hpp).
struct RigidBodyInfo {
  // The state indices of u v w p q r x y z phi theta psi (body velocities, NED position, Euler
  // angles) in that order; empty: the plant is not a 6-DOF vehicle.
  std::vector<int> six_dof_states;
  // The inverse of the mass matrix (rigid body plus added mass, 6x6 in the order of the body
  // velocities); empty: not known.
  Eigen::MatrixXd inverse_mass;
  static constexpr int kSixDofStates = 12;
  bool six_dof() const { return static_cast<int>(six_dof_states.size()) == kSixDofStates; }
};

struct PlantDescriptor {
  std::string model;  // registry name, e.g. "npsauv"
  std::vector<StateInfo> states;
  std::vector<InputInfo> inputs;
  std::vector<ReferenceRange> reference_ranges;
  std::vector<EnvelopeRule> safe_envelope;
  PlantRoles roles;
  // The inputs that hold steady straight and level motion at the state x (for the AUVs: the
  // propeller's trim speed for x's surge speed, planes at 0). A scenario that leaves the inputs
  // out starts them at trim(x0) and takes u_f = trim(x0 with each reference put in its state).
  std::function<Vector(const Vector& x)> trim;
  // The states whose rates trim(x) holds at zero (straight and level at a speed within the surge
  // reference range); empty: every state but the positions (north, east, depth).
  std::vector<int> trimmed_states;
  // The vehicle's tuned gains per controller kind (kind -> gain name -> value), over the law's
  // own defaults (controllers/controller_registry.hpp); a kind without an entry has no tuned set.
  std::map<std::string, std::map<std::string, double>> baseline_gains;
  RigidBodyInfo rigid_body;

  int n_states() const { return static_cast<int>(states.size()); }
  int n_inputs() const { return static_cast<int>(inputs.size()); }
  std::vector<std::string> state_names() const;
  std::vector<std::string> input_names() const;
  // The reference range of a state, or nullptr.
  const ReferenceRange* reference_range(int state) const;
};

// A plant model's parameters as a scenario gives them ([plant] table): the model's name, its
// variant (if it has several) and named numeric parameters (e.g. REMUS 100's current).
struct PlantConfig {
  std::string model = "npsauv";
  std::string variant;  // empty: the model's default
  std::map<std::string, double> parameters;
};

struct PlantParameter {
  std::string name, unit, help;
  double default_value = 0.0;
};

// One registered plant model.
struct PlantModel {
  std::string name, description;
  std::vector<std::string> variants;  // first is the default; empty when it has none
  std::vector<PlantParameter> parameters;
  std::function<std::shared_ptr<Plant>(const PlantConfig&)> make;
  std::function<PlantDescriptor(const PlantConfig&)> describe;
};

// The registry. The built-in models are registered on first use; register_plant_model adds
// one at run time (a test plant, a user's model in a C++ program). Errors name what is known.
void register_plant_model(PlantModel model);
const PlantModel& plant_model(const std::string& name);
std::vector<std::string> plant_model_names();
// Checks the config against the model (known variant, known parameter names) and builds it.
std::shared_ptr<Plant> make_plant(const PlantConfig& config);
PlantDescriptor describe_plant(const PlantConfig& config);

}  // namespace qsscontrol
