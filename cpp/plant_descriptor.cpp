#include "plant_descriptor.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <mutex>
#include <sstream>
#include <stdexcept>

namespace qsscontrol {

// The built-in models, one line each (plants/registry.cpp).
std::vector<PlantModel> builtin_plant_models();

std::vector<std::string> PlantDescriptor::state_names() const {
  std::vector<std::string> names;
  for (const auto& s : states) names.push_back(s.name);
  return names;
}

std::vector<std::string> PlantDescriptor::input_names() const {
  std::vector<std::string> names;
  for (const auto& i : inputs) names.push_back(i.name);
  return names;
}

std::vector<ReferenceRange> depth_and_pitch_ranges(int depth, int pitch) {
  const double half_pi = 1.5707963267948966;
  return {
      {depth, 0.0, InputInfo::kUnbounded, "a depth >= 0 m (z points down; z < 0 is above the surface)"},
      {pitch, std::nextafter(-half_pi, 0.0), std::nextafter(half_pi, 0.0),
       "a pitch angle with |theta| < pi/2 rad (the Euler angles are singular there)"},
  };
}

const ReferenceRange* PlantDescriptor::reference_range(int state) const {
  for (const auto& range : reference_ranges)
    if (range.state == state) return &range;
  return nullptr;
}

namespace {

std::string joined(const std::vector<std::string>& names) {
  std::ostringstream out;
  for (std::size_t i = 0; i < names.size(); ++i) out << (i ? ", " : "") << names[i];
  return names.empty() ? std::string("none") : out.str();
}

// The registry: built-ins on first use, then whatever register_plant_model adds. A deque, so
// that the references plant_model returns stay valid when a model is added later.
struct Registry {
  std::mutex mutex;
  std::deque<PlantModel> models;
  Registry() {
    for (auto& model : builtin_plant_models()) models.push_back(std::move(model));
  }
};

Registry& registry() {
  static Registry r;
  return r;
}

}  // namespace

void register_plant_model(PlantModel model) {
  if (model.name.empty()) throw std::invalid_argument("register_plant_model: the model needs a name");
  if (!model.make || !model.describe)
    throw std::invalid_argument("register_plant_model: model '" + model.name + "' needs make and describe");
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  for (const auto& known : r.models)
    if (known.name == model.name)
      throw std::invalid_argument("register_plant_model: a model named '" + model.name + "' is registered already");
  r.models.push_back(std::move(model));
}

const PlantModel& plant_model(const std::string& name) {
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  for (const auto& model : r.models)
    if (model.name == name) return model;
  std::vector<std::string> names;
  for (const auto& model : r.models) names.push_back(model.name);
  throw std::invalid_argument("unknown plant model '" + name + "'; known: " + joined(names));
}

std::vector<std::string> plant_model_names() {
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  std::vector<std::string> names;
  for (const auto& model : r.models) names.push_back(model.name);
  return names;
}

namespace {

// The config with the model's defaults filled in, after checking its variant and parameters.
PlantConfig checked(const PlantConfig& config, const PlantModel& model) {
  PlantConfig out = config;
  if (model.variants.empty()) {
    if (!config.variant.empty())
      throw std::invalid_argument("plant model '" + model.name + "' has no variants, got '" + config.variant + "'");
  } else if (config.variant.empty()) {
    out.variant = model.variants.front();
  } else if (std::find(model.variants.begin(), model.variants.end(), config.variant) == model.variants.end()) {
    throw std::invalid_argument("plant model '" + model.name + "': unknown variant '" + config.variant +
                                "'; known: " + joined(model.variants));
  }
  std::vector<std::string> known;
  for (const auto& parameter : model.parameters) known.push_back(parameter.name);
  for (const auto& [name, value] : config.parameters) {
    if (std::find(known.begin(), known.end(), name) == known.end())
      throw std::invalid_argument("plant model '" + model.name + "': unknown parameter '" + name +
                                  "'; known: " + joined(known));
    if (!std::isfinite(value))
      throw std::invalid_argument("plant model '" + model.name + "': parameter '" + name + "' is not finite");
  }
  for (const auto& parameter : model.parameters) out.parameters.emplace(parameter.name, parameter.default_value);
  return out;
}

}  // namespace

std::shared_ptr<Plant> make_plant(const PlantConfig& config) {
  const PlantModel& model = plant_model(config.model);
  return model.make(checked(config, model));
}

PlantDescriptor describe_plant(const PlantConfig& config) {
  const PlantModel& model = plant_model(config.model);
  PlantDescriptor descriptor = model.describe(checked(config, model));
  descriptor.model = model.name;
  return descriptor;
}

}  // namespace qsscontrol
