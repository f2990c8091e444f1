// TEMPORARY (branch i11-scenario only): a minimal registry with the descriptors of the NPS AUV
// II and REMUS 100, so that scenario validation builds and runs before the i11-core branch's
// implementation (cpp/plant_descriptor.cpp, cpp/plants/registry.cpp) lands. At the merge, take
// theirs and drop this file. What validation reads from a descriptor: names, the inputs'
// lower/upper as the model's clip range, reference ranges (closed bounds: an open bound is
// given as the next double inside), roles.surge/heading/north/east/depth.
#include "plant_descriptor.hpp"

#include <cmath>
#include <limits>
#include <mutex>
#include <sstream>
#include <stdexcept>

#include "plants/npsauv.hpp"
#include "plants/remus100.hpp"

namespace qsscontrol {

std::vector<std::string> PlantDescriptor::state_names() const {
  std::vector<std::string> names;
  for (const auto& s : states) names.push_back(s.name);
  return names;
}
std::vector<std::string> PlantDescriptor::input_names() const {
  std::vector<std::string> names;
  for (const auto& u : inputs) names.push_back(u.name);
  return names;
}
const ReferenceRange* PlantDescriptor::reference_range(int state) const {
  for (const auto& range : reference_ranges)
    if (range.state == state) return &range;
  return nullptr;
}

namespace {

constexpr double kHalfPi = 1.5707963267948966;
const double kInf = std::numeric_limits<double>::infinity();

template <class P>
void add_states(PlantDescriptor& d, const P& plant, const std::vector<double>& scales) {
  const auto names = plant.state_names();
  const auto units = plant.state_units();
  for (std::size_t i = 0; i < names.size(); ++i)
    d.states.push_back({names[i], units[i], scales[i], plant.is_angle(static_cast<int>(i))});
}

std::vector<ReferenceRange> auv_ranges(double max_speed, const std::string& sustains) {
  return {
      {0, std::nextafter(0.0, 1.0), max_speed, "a surge speed in (0, " + sustains},
      {8, 0.0, kInf, "a depth >= 0 m (z points down; z < 0 is above the surface)"},
      {10, std::nextafter(-kHalfPi, 0.0), std::nextafter(kHalfPi, 0.0),
       "a pitch angle with |theta| < pi/2 rad (the Euler angles are singular there)"},
  };
}

PlantDescriptor describe_npsauv(const PlantConfig& config) {
  const NpsAuv plant(config.variant.empty() ? std::string("toolbox") : config.variant);
  PlantDescriptor d;
  d.model = "npsauv";
  add_states(d, plant, {1, 1, 1, 0.1, 0.1, 0.1, 10, 10, 10, 1, 1, 1});
  const auto names = plant.input_names();
  const auto units = plant.input_units();
  const auto lower = NpsAuv::saturation_lower(), upper = NpsAuv::saturation_upper();
  const double rate[] = {0.2, 0.4, 0.2, 0.4, 0.4, 1.2}, penalty[] = {0.2, 0.1, 0.2, 0.1, 0.1, 0.001};
  for (int k = 0; k < NpsAuv::kInputs; ++k) d.inputs.push_back({names[k], units[k], lower[k], upper[k], rate[k], penalty[k]});
  const double max_speed = NpsAuv::kShaftSpeedLimit / NpsAuv::kTrimRpmPerSpeed;
  char text[96];
  std::snprintf(text, sizeof text, "%.3f] m/s (1500 rpm sustains %.3f m/s)", max_speed, max_speed);
  d.reference_ranges = auv_ranges(max_speed, text);
  d.safe_envelope = plant.safe_envelope();
  d.roles = {NpsAuv::kU, NpsAuv::kPsi, NpsAuv::kX, NpsAuv::kY, NpsAuv::kZ, NpsAuv::kShaftSpeed};
  d.trim = [](const Vector& x) {
    Vector u = Vector::Zero(NpsAuv::kInputs);
    u[NpsAuv::kShaftSpeed] = NpsAuv::trim_rpm(x[NpsAuv::kU]);
    return u;
  };
  return d;
}

PlantDescriptor describe_remus100(const PlantConfig& config) {
  const auto parameter = [&](const char* name) {
    const auto found = config.parameters.find(name);
    return found == config.parameters.end() ? 0.0 : found->second;
  };
  const Remus100 plant(parameter("current_speed"), parameter("current_direction"), parameter("current_vertical"));
  PlantDescriptor d;
  d.model = "remus100";
  const auto state_names = plant.state_names();
  const auto state_units = plant.state_units();
  const double scales[] = {1, 1, 1, 0.1, 0.1, 0.1, 10, 10, 10, 1, 1, 1};
  for (int i = 0; i < Remus100::kStates; ++i)
    d.states.push_back({state_names[i], state_units[i], scales[i], i >= Remus100::kPhi});
  const auto names = plant.input_names();
  const auto units = plant.input_units();
  const auto lower = Remus100::saturation_lower(), upper = Remus100::saturation_upper();
  const double rate[] = {0.4, 0.4, 100.0}, penalty[] = {0.1, 0.1, 1e-6};
  for (int k = 0; k < Remus100::kInputs; ++k)
    d.inputs.push_back({names[k], units[k], lower[k], upper[k], rate[k], penalty[k]});
  d.reference_ranges = auv_ranges(kInf, "inf) m/s");
  d.roles = {Remus100::kU, Remus100::kPsi, Remus100::kX, Remus100::kY, Remus100::kZ, Remus100::kShaftSpeed};
  d.trim = [](const Vector&) { return Vector::Zero(Remus100::kInputs); };
  return d;
}

std::vector<PlantModel>& registry() {
  static std::vector<PlantModel> models = [] {
    std::vector<PlantModel> m;
    m.push_back({"npsauv", "NPS AUV II (npsauv.m)", NpsAuv::variant_names(), {},
                 [](const PlantConfig& c) {
                   return std::make_shared<NpsAuv>(c.variant.empty() ? std::string("toolbox") : c.variant);
                 },
                 describe_npsauv});
    m.push_back({"remus100", "REMUS 100 (remus100.m)", {},
                 {{"current_speed", "m/s", "ocean current speed Vc", 0.0},
                  {"current_direction", "rad", "direction of the current in NED, betaVc", 0.0},
                  {"current_vertical", "m/s", "vertical current speed wc", 0.0}},
                 [](const PlantConfig& c) {
                   const auto p = [&](const char* name) {
                     const auto found = c.parameters.find(name);
                     return found == c.parameters.end() ? 0.0 : found->second;
                   };
                   return std::make_shared<Remus100>(p("current_speed"), p("current_direction"),
                                                     p("current_vertical"));
                 },
                 describe_remus100});
    return m;
  }();
  return models;
}

std::mutex& registry_mutex() {
  static std::mutex mutex;
  return mutex;
}

}  // namespace

void register_plant_model(PlantModel model) {
  const std::lock_guard<std::mutex> lock(registry_mutex());
  for (auto& existing : registry())
    if (existing.name == model.name) {
      existing = std::move(model);
      return;
    }
  registry().push_back(std::move(model));
}

const PlantModel& plant_model(const std::string& name) {
  const std::lock_guard<std::mutex> lock(registry_mutex());
  for (const auto& model : registry())
    if (model.name == name) return model;
  std::ostringstream msg;
  msg << "unknown plant model '" << name << "'; known:";
  for (const auto& model : registry()) msg << " " << model.name;
  throw std::invalid_argument(msg.str());
}

std::vector<std::string> plant_model_names() {
  const std::lock_guard<std::mutex> lock(registry_mutex());
  std::vector<std::string> names;
  for (const auto& model : registry()) names.push_back(model.name);
  return names;
}

std::shared_ptr<Plant> make_plant(const PlantConfig& config) { return plant_model(config.model).make(config); }
PlantDescriptor describe_plant(const PlantConfig& config) { return plant_model(config.model).describe(config); }

}  // namespace qsscontrol
