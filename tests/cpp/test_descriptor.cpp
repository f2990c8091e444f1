// The plant registry and the built-in descriptors against their sources: the paper's values
// (section 4), npsauv.m's limits and trim, remus100.m's surge equilibrium.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "plant_descriptor.hpp"
#include "plants/npsauv.hpp"
#include "plants/remus100.hpp"

using namespace qsscontrol;

namespace {
std::string error_of(const std::function<void()>& call) {
  try {
    call();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(Registry, BuiltInModelsAreRegistered) {
  const auto names = plant_model_names();
  EXPECT_NE(std::find(names.begin(), names.end(), "npsauv"), names.end());
  EXPECT_NE(std::find(names.begin(), names.end(), "remus100"), names.end());
  EXPECT_EQ(plant_model("npsauv").variants, (std::vector<std::string>{"toolbox", "corrected_crossflow"}));
  ASSERT_EQ(plant_model("remus100").parameters.size(), 3u);
  EXPECT_EQ(plant_model("remus100").parameters[0].name, "current_speed");
  EXPECT_EQ(plant_model("remus100").parameters[1].name, "current_direction");
  EXPECT_EQ(plant_model("remus100").parameters[2].name, "current_vertical");
}

TEST(Registry, UnknownModelVariantOrParameterListsWhatIsKnown) {
  const std::string model = error_of([] { make_plant({"nps", "", {}}); });
  EXPECT_NE(model.find("unknown plant model 'nps'"), std::string::npos) << model;
  EXPECT_NE(model.find("npsauv"), std::string::npos) << model;
  EXPECT_NE(model.find("remus100"), std::string::npos) << model;
  const std::string variant = error_of([] { describe_plant({"npsauv", "tolbox", {}}); });
  EXPECT_NE(variant.find("unknown variant 'tolbox'; known: toolbox, corrected_crossflow"), std::string::npos) << variant;
  const std::string parameter = error_of([] { make_plant({"remus100", "", {{"current", 0.5}}}); });
  EXPECT_NE(parameter.find("unknown parameter 'current'; known: current_speed, current_direction, current_vertical"),
            std::string::npos)
      << parameter;
  EXPECT_NE(error_of([] { make_plant({"remus100", "toolbox", {}}); }).find("has no variants"), std::string::npos);
}

TEST(Registry, MakesTheConfiguredPlant) {
  const auto nps = make_plant({"npsauv", "corrected_crossflow", {}});
  ASSERT_NE(dynamic_cast<const NpsAuv*>(nps.get()), nullptr);
  EXPECT_EQ(dynamic_cast<const NpsAuv&>(*nps).variant(), NpsAuv::Variant::CorrectedCrossFlow);
  EXPECT_EQ(dynamic_cast<const NpsAuv&>(*make_plant({"npsauv", "", {}})).variant(), NpsAuv::Variant::Toolbox);
  const auto remus = make_plant({"remus100", "", {{"current_speed", 0.5}, {"current_direction", 0.52}}});
  const auto& r = dynamic_cast<const Remus100&>(*remus);
  EXPECT_EQ(r.current_speed(), 0.5);
  EXPECT_EQ(r.current_direction(), 0.52);
  EXPECT_EQ(r.current_vertical(), 0.0);  // the default
}

TEST(NpsAuvDescriptor, ThePapersValues) {
  const PlantDescriptor d = describe_plant({"npsauv", "", {}});
  EXPECT_EQ(d.model, "npsauv");
  ASSERT_EQ(d.n_states(), 12);
  ASSERT_EQ(d.n_inputs(), 6);
  const NpsAuv plant;
  EXPECT_EQ(d.state_names(), plant.state_names());
  EXPECT_EQ(d.input_names(), plant.input_names());
  // Section 4 of the paper: rate limits and the diagonal of P.
  const double rates[6] = {0.2, 0.4, 0.2, 0.4, 0.4, 1.2}, penalties[6] = {0.2, 0.1, 0.2, 0.1, 0.1, 0.001};
  for (int i = 0; i < 6; ++i) {
    EXPECT_EQ(d.inputs[i].rate_limit, rates[i]);
    EXPECT_EQ(d.inputs[i].penalty, penalties[i]);
    EXPECT_EQ(d.inputs[i].lower, NpsAuv::input_lower()[i]);
    EXPECT_EQ(d.inputs[i].upper, NpsAuv::input_upper()[i]);
  }
  EXPECT_EQ(d.inputs[5].upper, 1500.0);
  EXPECT_EQ(d.inputs[0].upper, 20.0 * M_PI / 180.0);
  for (int i = 0; i < 12; ++i) {
    EXPECT_EQ(d.states[i].scale, NpsAuv::state_scales()[i]);
    EXPECT_EQ(d.states[i].angle, plant.is_angle(i));
  }
  // Trim: n = 2500 u / pi (eta = 1 in npsauv.m), planes at 0.
  Vector x = Vector::Zero(12);
  x[NpsAuv::kU] = 1.5;
  const Vector u = d.trim(x);
  EXPECT_EQ(u[NpsAuv::kShaftSpeed], 2500.0 * 1.5 / M_PI);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(u[i], 0.0);
  // The speed range: what 1500 rpm sustain, 1500 pi / 2500 = 1.885 m/s.
  const ReferenceRange* range = d.reference_range(NpsAuv::kU);
  ASSERT_NE(range, nullptr);
  EXPECT_NEAR(range->upper, 0.6 * M_PI, 1e-15);
  // Depth at or below the surface, pitch short of the Euler singularity.
  ASSERT_NE(d.reference_range(NpsAuv::kZ), nullptr);
  EXPECT_EQ(d.reference_range(NpsAuv::kZ)->lower, 0.0);
  ASSERT_NE(d.reference_range(NpsAuv::kTheta), nullptr);
  EXPECT_LT(d.reference_range(NpsAuv::kTheta)->upper, M_PI / 2);
  EXPECT_EQ(d.reference_range(NpsAuv::kPsi), nullptr);
  // The controller's limits lie within where the model clips (n: 0..1500 within +-1500).
  for (int i = 0; i < 6; ++i) {
    EXPECT_LE(d.inputs[i].model_lower, d.inputs[i].lower);
    EXPECT_GE(d.inputs[i].model_upper, d.inputs[i].upper);
  }
  EXPECT_EQ(d.inputs[NpsAuv::kShaftSpeed].model_lower, -1500.0);
  EXPECT_EQ(d.safe_envelope.size(), plant.safe_envelope().size());
  EXPECT_EQ(d.roles.surge, NpsAuv::kU);
  EXPECT_EQ(d.roles.heading, NpsAuv::kPsi);
  EXPECT_EQ(d.roles.north, NpsAuv::kX);
  EXPECT_EQ(d.roles.east, NpsAuv::kY);
  EXPECT_EQ(d.roles.depth, NpsAuv::kZ);
  EXPECT_EQ(d.roles.thrust, NpsAuv::kShaftSpeed);
}

TEST(Remus100Descriptor, ToolboxLimitsAndRoles) {
  const PlantDescriptor d = describe_plant({"remus100", "", {}});
  ASSERT_EQ(d.n_states(), 12);
  ASSERT_EQ(d.input_names(), (std::vector<std::string>{"delta_r", "delta_s", "n"}));
  EXPECT_EQ(d.inputs[0].upper, 20.0 * M_PI / 180.0);  // remus100.m: deg2rad(20)
  EXPECT_EQ(d.inputs[1].lower, -20.0 * M_PI / 180.0);
  EXPECT_EQ(d.inputs[2].upper, 1525.0);  // remus100.m: n_max = 1525 rpm
  EXPECT_EQ(d.inputs[2].lower, 0.0);
  EXPECT_TRUE(d.states[Remus100::kPsi].angle);
  EXPECT_FALSE(d.states[Remus100::kZ].angle);
  EXPECT_EQ(d.roles.thrust, Remus100::kShaftSpeed);
  EXPECT_EQ(d.roles.depth, Remus100::kZ);
}

TEST(Remus100Descriptor, TrimIsTheSurgeEquilibrium) {
  const Remus100 plant;
  const PlantDescriptor d = plant.descriptor();
  for (double speed : {0.5, 1.0, 1.5, 2.0, 2.5}) {
    Vector x = Vector::Zero(12);
    x[Remus100::kU] = speed;
    const Vector u = d.trim(x);
    EXPECT_EQ(u[0], 0.0);
    EXPECT_EQ(u[1], 0.0);
    // udot changes sign within one ulp of the trim rpm: at the trim it is >= 0, one ulp
    // below it < 0 (the bisection's invariant), i.e. the model's own equilibrium.
    double xdot[12];
    const double at[3] = {0.0, 0.0, u[2]};
    plant.derivatives(x.data(), at, xdot);
    EXPECT_GE(xdot[Remus100::kU], 0.0) << speed;
    const double below[3] = {0.0, 0.0, std::nextafter(u[2], 0.0)};
    plant.derivatives(x.data(), below, xdot);
    EXPECT_LT(xdot[Remus100::kU], 0.0) << speed;
  }
  // docs/remus100.md: at 1525 rpm without current the toolbox's vehicle settles at 2.54 m/s.
  EXPECT_NEAR(plant.top_speed(), 2.54, 0.005);
  EXPECT_NEAR(d.reference_range(Remus100::kU)->upper, plant.top_speed(), 0.0);
}
