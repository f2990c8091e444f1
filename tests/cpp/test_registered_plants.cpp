// One suite for every plant model in the registry (the built-in vehicles and the test vehicle,
// tests/cpp/test_vehicle.cpp): what any vehicle must keep whatever its model.
//   - f against its Jacobian: central differences at several points;
//   - the declared dependency pattern is tight: an undeclared entry of df/dz is exactly zero at
//     every point, a declared one is nonzero at one of them at least;
//   - trim is an equilibrium: f(x_trim, trim(x_trim)) ~ 0 in every state but the positions;
//   - the safe envelope is declared, names real states and holds at trim.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "plant_descriptor.hpp"
#include "test_vehicle.hpp"

using namespace qsscontrol;

namespace {

// The registry's models when the suite is instantiated: the built-ins and the test vehicle.
std::vector<std::string> registered_plants() {
  qsscontrol::testing::register_test_vehicle();
  return plant_model_names();
}

struct Point {
  Vector x, u;
};

// Straight and level at speed on the descriptor's trim, at 10 m where the plant has a depth.
Point trim_point(const PlantDescriptor& d, double speed) {
  Point p{Vector::Zero(d.n_states()), Vector()};
  if (d.roles.surge >= 0) p.x[d.roles.surge] = speed;
  if (d.roles.depth >= 0) p.x[d.roles.depth] = 10.0;
  p.u = d.trim(p.x);
  return p;
}

// Points of a manoeuvre: trim plus every state moved by up to 5 % of its scale (angles by up to
// 0.1 rad), every input moved within its controller limits but off them (a clip's kink is no
// place for a central difference), the surge kept at the trim speed +- 20 %.
std::vector<Point> manoeuvre_points(const PlantDescriptor& d, int count) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::vector<Point> points;
  for (int k = 0; k < count; ++k) {
    Point p = trim_point(d, 1.2 + 0.3 * unit(rng));
    for (int i = 0; i < d.n_states(); ++i) {
      if (i == d.roles.surge) continue;
      const StateInfo& s = d.states[static_cast<std::size_t>(i)];
      p.x[i] += (s.angle ? 0.1 : 0.05 * s.scale) * unit(rng);
    }
    for (int i = 0; i < d.n_inputs(); ++i) {
      const InputInfo& in = d.inputs[static_cast<std::size_t>(i)];
      const double lower = std::max(in.lower, -1e3), upper = std::min(in.upper, 1e3 + std::abs(p.u[i]));
      const double half = 0.5 * (upper - lower);
      if (i == d.roles.thrust) p.u[i] = std::min(std::max(p.u[i] * (1.0 + 0.1 * unit(rng)), lower), upper);
      else p.u[i] = 0.5 * (lower + upper) + 0.7 * half * unit(rng);
    }
    points.push_back(p);
  }
  return points;
}

class RegisteredPlant : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    config_.model = GetParam();
    config_.variant.clear();
    plant_ = make_plant(config_);
    descriptor_ = describe_plant(config_);
  }
  PlantConfig config_;
  std::shared_ptr<Plant> plant_;
  PlantDescriptor descriptor_;
};

Vector f_of(const Plant& plant, const Vector& x, const Vector& u) {
  Vector f(plant.n_states());
  plant.derivatives(x.data(), u.data(), f.data());
  return f;
}

}  // namespace

TEST_P(RegisteredPlant, DescriptorMatchesThePlant) {
  EXPECT_EQ(descriptor_.n_states(), plant_->n_states());
  EXPECT_EQ(descriptor_.n_inputs(), plant_->n_inputs());
  EXPECT_EQ(descriptor_.state_names(), plant_->state_names());
  EXPECT_EQ(descriptor_.input_names(), plant_->input_names());
  for (int i = 0; i < plant_->n_states(); ++i)
    EXPECT_EQ(descriptor_.states[static_cast<std::size_t>(i)].angle, plant_->is_angle(i)) << i;
}

// Central differences, step h_k = 1e-6 max(1, |z_k|): the truncation error is h^2 f''' / 6,
// about 1e-12 of an entry for these smooth models, the rounding error about eps |f_i| / h_k
// (1e-10 of the row's size per unit of z_k). Each entry must agree within 1e-6 of its own size
// plus 1e-6 of the row's size in z_k's unit: four orders above both errors, and tight enough that
// a missing term, a wrong sign or a wrong factor in an entry fails.
TEST_P(RegisteredPlant, JacobianIsTheCentralDifferenceOfF) {
  ASSERT_TRUE(plant_->has_jacobian());
  const int n = plant_->n_states(), m = plant_->n_inputs();
  for (const Point& p : manoeuvre_points(descriptor_, 8)) {
    const Vector f = f_of(*plant_, p.x, p.u);
    Eigen::MatrixXd J(n, n + m), D(n, n + m);
    Vector scale(n + m);
    for (int k = 0; k < n + m; ++k) {
      plant_->jacobian_column(p.x.data(), p.u.data(), k, J.col(k).data());
      const double zk = k < n ? p.x[k] : p.u[k - n];
      scale[k] = std::max(1.0, std::abs(zk));
      const double h = 1e-6 * scale[k];
      Vector xp = p.x, xm = p.x, up = p.u, um = p.u;
      (k < n ? xp[k] : up[k - n]) += h;
      (k < n ? xm[k] : um[k - n]) -= h;
      D.col(k) = (f_of(*plant_, xp, up) - f_of(*plant_, xm, um)) / (2.0 * h);
    }
    for (int i = 0; i < n; ++i) {
      double row = std::abs(f[i]);
      for (int k = 0; k < n + m; ++k) row = std::max(row, std::abs(J(i, k)) * scale[k]);
      for (int k = 0; k < n + m; ++k) {
        const double tolerance = 1e-6 * (std::abs(J(i, k)) + (1.0 + row) / scale[k]);
        const std::string& by = k < n ? descriptor_.states[k].name : descriptor_.inputs[k - n].name;
        EXPECT_NEAR(J(i, k), D(i, k), tolerance) << GetParam() << " d" << descriptor_.states[i].name << "/d" << by;
      }
    }
  }
}

TEST_P(RegisteredPlant, DependencyPatternIsTight) {
  const DependencyPattern pattern = plant_->dependency_pattern();
  const int n = plant_->n_states(), m = plant_->n_inputs();
  ASSERT_EQ(pattern.rows(), n) << "no dependency pattern declared";
  ASSERT_EQ(pattern.cols(), n + m);
  DependencyPattern seen = DependencyPattern::Constant(n, n + m, false);
  Vector column(n);
  for (const Point& p : manoeuvre_points(descriptor_, 20)) {
    for (int k = 0; k < n + m; ++k) {
      plant_->jacobian_column(p.x.data(), p.u.data(), k, column.data());
      for (int i = 0; i < n; ++i) {
        if (column[i] != 0.0) seen(i, k) = true;
        if (!pattern(i, k)) {
          EXPECT_EQ(column[i], 0.0) << GetParam() << ": undeclared d" << descriptor_.states[i].name << "/dz" << k;
        }
      }
    }
  }
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < n + m; ++k)
      if (pattern(i, k)) {
        EXPECT_TRUE(seen(i, k)) << GetParam() << ": declared d" << descriptor_.states[i].name << "/dz" << k
                                << " is zero at every point";
      }
}

// The trimmed states' rates (the descriptor's trimmed_states; by default all but the positions,
// whose rates are the velocities) vanish at trim, at speeds across the surge reference range,
// within the rounding of the forces (1e-9 of the state's scale per second).
TEST_P(RegisteredPlant, TrimIsAnEquilibrium) {
  ASSERT_TRUE(static_cast<bool>(descriptor_.trim));
  const PlantRoles& roles = descriptor_.roles;
  std::vector<int> trimmed = descriptor_.trimmed_states;
  if (trimmed.empty())
    for (int i = 0; i < plant_->n_states(); ++i)
      if (i != roles.north && i != roles.east && i != roles.depth) trimmed.push_back(i);
  std::vector<double> speeds = {1.0, 1.5};
  if (const ReferenceRange* range = descriptor_.reference_range(roles.surge)) speeds.push_back(0.95 * range->upper);
  for (double speed : speeds) {
    const Point p = trim_point(descriptor_, speed);
    const Vector f = f_of(*plant_, p.x, p.u);
    for (int i : trimmed) {
      EXPECT_NEAR(f[i], 0.0, 1e-9 * descriptor_.states[static_cast<std::size_t>(i)].scale)
          << GetParam() << " at " << speed << " m/s: " << descriptor_.states[i].name << "dot";
    }
  }
}

TEST_P(RegisteredPlant, SafeEnvelopeIsDeclaredAndHoldsAtTrim) {
  const auto& envelope = descriptor_.safe_envelope;
  ASSERT_FALSE(envelope.empty());
  EXPECT_EQ(plant_->safe_envelope().size(), envelope.size());
  const Point p = trim_point(descriptor_, 1.5);
  for (const EnvelopeRule& rule : envelope) {
    ASSERT_GE(rule.state, 0);
    ASSERT_LT(rule.state, plant_->n_states());
    EXPECT_LE(rule.lower, rule.upper);
    EXPECT_FALSE(rule.description.empty());
    EXPECT_GE(p.x[rule.state], rule.lower) << rule.description;
    EXPECT_LE(p.x[rule.state], rule.upper) << rule.description;
  }
}

INSTANTIATE_TEST_SUITE_P(Registry, RegisteredPlant, ::testing::ValuesIn(registered_plants()),
                         [](const ::testing::TestParamInfo<std::string>& info) { return info.param; });
