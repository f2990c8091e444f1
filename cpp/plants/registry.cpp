// The built-in plant models, one registration each. A new model adds its line here (or
// registers itself at run time with register_plant_model, as the tests' plant does).
#include "plant_descriptor.hpp"
#include "plants/npsauv.hpp"
#include "plants/remus100.hpp"

namespace qsscontrol {

std::vector<PlantModel> builtin_plant_models();  // read by the registry (plant_descriptor.cpp)

namespace {
double parameter(const PlantConfig& config, const char* name) { return config.parameters.at(name); }
Remus100 remus100(const PlantConfig& c) {
  return Remus100(parameter(c, "current_speed"), parameter(c, "current_direction"), parameter(c, "current_vertical"));
}
NpsAuv npsauv(const PlantConfig& c) {
  return NpsAuv(c.variant, parameter(c, "current_speed"), parameter(c, "current_direction"),
                parameter(c, "current_vertical"));
}
}  // namespace

std::vector<PlantModel> builtin_plant_models() {
  return {
      {"npsauv", "NPS AUV II (Healey and Lienard 1993) as the MSS toolbox's npsauv.m, optionally in a current",
       NpsAuv::variant_names(),
       {{"current_speed", "m/s", "speed Vc of the ocean current (>= 0); forces from nu - nu_c", 0.0},
        {"current_direction", "rad", "direction betaVc the current flows towards (NED)", 0.0},
        {"current_vertical", "m/s", "vertical speed w_c of the current (positive down)", 0.0}},
       [](const PlantConfig& c) { return std::make_shared<NpsAuv>(npsauv(c)); },
       [](const PlantConfig& c) { return npsauv(c).descriptor(); }},
      {"remus100", "REMUS 100 (Allen et al. 2000) as the MSS toolbox's remus100.m, with its ocean current", {},
       {{"current_speed", "m/s", "speed Vc of the ocean current (>= 0)", 0.0},
        {"current_direction", "rad", "direction betaVc the current flows towards (NED)", 0.0},
        {"current_vertical", "m/s", "vertical speed w_c of the current (positive down)", 0.0}},
       [](const PlantConfig& c) { return std::make_shared<Remus100>(remus100(c)); },
       [](const PlantConfig& c) { return remus100(c).descriptor(); }},
  };
}

}  // namespace qsscontrol
