// Body model: mass properties of simple solids against closed forms, the default humanoid's
// structure and its mass distribution against de Leva (1996), model-file errors.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <numbers>

#include "core/common/error.hpp"
#include "core/model/model.hpp"
#include "test_helpers.hpp"

using namespace kinedyn;

namespace {
constexpr double kPi = std::numbers::pi;

MassProperties props(const Shape& s, int res = 128) {
  return integrate_mass_properties(tessellate(s, res), 1000.0);
}
}  // namespace

TEST(MassProperties, BoxMatchesClosedForm) {
  Shape s;
  s.kind = ShapeKind::Box;
  s.center = Vec3(0.3, -0.2, 0.1);
  s.size = Vec3(0.1, 0.2, 0.3);  // half extents
  const auto mp = props(s);
  const double m = 1000.0 * 0.2 * 0.4 * 0.6;
  EXPECT_NEAR(mp.mass, m, 1e-12);
  EXPECT_NEAR(mp.com.x, 0.3, 1e-12);
  EXPECT_NEAR(mp.com.y, -0.2, 1e-12);
  EXPECT_NEAR(mp.com.z, 0.1, 1e-12);
  EXPECT_NEAR(at(mp.inertia, 0, 0), m / 12 * (0.4 * 0.4 + 0.6 * 0.6), 1e-10);
  EXPECT_NEAR(at(mp.inertia, 1, 1), m / 12 * (0.2 * 0.2 + 0.6 * 0.6), 1e-10);
  EXPECT_NEAR(at(mp.inertia, 2, 2), m / 12 * (0.2 * 0.2 + 0.4 * 0.4), 1e-10);
  EXPECT_NEAR(at(mp.inertia, 0, 1), 0.0, 1e-10);
  EXPECT_NEAR(at(mp.inertia, 1, 2), 0.0, 1e-10);
}

TEST(MassProperties, EllipsoidConvergesToClosedForm) {
  Shape s;
  s.kind = ShapeKind::Ellipsoid;
  s.center = Vec3(0, 0.5, 0);
  s.size = Vec3(0.1, 0.15, 0.2);
  const auto mp = props(s, 256);
  const double m = 1000.0 * 4.0 / 3.0 * kPi * 0.1 * 0.15 * 0.2;
  EXPECT_NEAR(mp.mass / m, 1.0, 1e-3);  // polyhedral approximation of a smooth solid
  EXPECT_NEAR(mp.com.y, 0.5, 1e-9);
  EXPECT_NEAR(at(mp.inertia, 0, 0) / (m / 5 * (0.15 * 0.15 + 0.2 * 0.2)), 1.0, 2e-3);
  EXPECT_NEAR(at(mp.inertia, 1, 1) / (m / 5 * (0.1 * 0.1 + 0.2 * 0.2)), 1.0, 2e-3);
  EXPECT_NEAR(at(mp.inertia, 2, 2) / (m / 5 * (0.1 * 0.1 + 0.15 * 0.15)), 1.0, 2e-3);
}

TEST(MassProperties, CylinderAndConeAsFrustum) {
  Shape cyl;
  cyl.kind = ShapeKind::Frustum;
  cyl.p0 = Vec3(0, 0, 0);
  cyl.p1 = Vec3(0, -0.4, 0);
  cyl.radius0 = cyl.radius1 = glm::dvec2(0.05, 0.05);
  const auto c = props(cyl, 512);
  const double m = 1000.0 * kPi * 0.05 * 0.05 * 0.4;
  EXPECT_NEAR(c.mass / m, 1.0, 1e-4);
  EXPECT_NEAR(c.com.y, -0.2, 1e-9);
  EXPECT_NEAR(at(c.inertia, 1, 1) / (0.5 * m * 0.05 * 0.05), 1.0, 1e-3);
  EXPECT_NEAR(at(c.inertia, 0, 0) / (m / 12 * (3 * 0.05 * 0.05 + 0.4 * 0.4)), 1.0, 1e-3);

  // A cone (radius 0 at p1): centre of mass a quarter of the height from the base.
  Shape cone = cyl;
  cone.radius1 = glm::dvec2(0.0, 0.0);
  const auto k = props(cone, 512);
  EXPECT_NEAR(k.mass / (m / 3), 1.0, 1e-4);
  EXPECT_NEAR(k.com.y, -0.1, 1e-6);
}

TEST(MassProperties, CombineUsesParallelAxes) {
  const auto a = point_mass(2.0, Vec3(1, 0, 0));
  const auto b = point_mass(2.0, Vec3(-1, 0, 0));
  const auto c = combine(a, b);
  EXPECT_DOUBLE_EQ(c.mass, 4.0);
  EXPECT_NEAR(c.com.x, 0.0, 1e-15);
  EXPECT_NEAR(at(c.inertia, 1, 1), 4.0, 1e-12);  // Σ m r²
  EXPECT_NEAR(at(c.inertia, 0, 0), 0.0, 1e-12);
}

TEST(Humanoid, StructureMatchesDissertation) {
  const Model& m = test::humanoid();
  EXPECT_EQ(m.segment_count(), 18);  // 2.3.1: 18 segments, 39 joints
  EXPECT_EQ(m.dof_count(), 39);
  EXPECT_NEAR(m.height, 1.75, 1e-12);
  double total = 0;
  for (const auto& s : m.segments) total += s.body.mass;
  EXPECT_NEAR(total, 70.0, 1e-9);
  for (const auto& limb : m.limbs) {
    EXPECT_EQ(m.segments[limb.segments[0]].dof_count, 3);
    EXPECT_EQ(m.segments[limb.segments[1]].dof_count, 1);
    EXPECT_EQ(m.segments[limb.segments[2]].dof_count, 3);
  }
  EXPECT_EQ(m.dofs[m.back_dofs[0]].name, "waist_z");
  EXPECT_NEAR(m.standing_root_height, 0.94, 1e-9);
  // Inertia tensors are symmetric positive definite.
  for (const auto& s : m.segments) {
    const Mat3& I = s.body.inertia;
    EXPECT_GT(at(I, 0, 0), 0);
    EXPECT_GT(at(I, 0, 0) + at(I, 1, 1), at(I, 2, 2));  // triangle inequality
  }
}

TEST(Humanoid, MassFractionsWithin25PercentOfDeLeva) {
  // de Leva (1996) Table 4, males: mass as % of body mass.
  const std::map<std::string, double> de_leva = {
      {"pelvis", 11.17}, {"abdomen", 16.33}, {"chest", 15.96}, {"head", 6.94},  {"upper_arm", 2.71},
      {"forearm", 1.62}, {"hand", 0.61},     {"thigh", 14.16}, {"shank", 4.33}, {"foot", 1.37}};
  const Model& m = test::humanoid();
  auto pct = [&](const std::string& n) {
    return 100.0 * m.segments[m.find_segment(n)].body.mass / m.mass;
  };
  for (const auto& [name, ref] : de_leva) {
    double ours;
    if (name == "foot")  // de Leva's foot includes the toes
      ours = pct("r_foot") + pct("r_toes");
    else if (m.find_segment(name) >= 0)
      ours = pct(name);
    else
      ours = pct("r_" + name);
    EXPECT_NEAR(ours / ref, 1.0, 0.25) << name << ": " << ours << "% vs de Leva " << ref << "%";
  }
}

TEST(Humanoid, HeightAndMassAreParameters) {
  const Model m = load_model_file(test::source_path("data/models/humanoid.json"), 1.90, 90.0);
  EXPECT_NEAR(m.standing_root_height, 0.94 * 1.90 / 1.75, 1e-9);
  double total = 0;
  for (const auto& s : m.segments) total += s.body.mass;
  EXPECT_NEAR(total, 90.0, 1e-9);
}

TEST(Humanoid, StrengthModelShape) {
  const Model& m = test::humanoid();
  const Dof& knee = m.dofs[m.find_dof("r_knee_x")];
  // Isometric strength at a mid-range angle is near the peaks; shortening weakens it.
  EXPECT_GT(max_torque(knee.strength, 0.7, 0.0), 100.0);
  EXPECT_LT(min_torque(knee.strength, 1.0, 0.0), -150.0);
  EXPECT_LT(max_torque(knee.strength, 0.7, 5.0), max_torque(knee.strength, 0.7, 0.0));
  EXPECT_GT(max_torque(knee.strength, 0.7, -5.0), max_torque(knee.strength, 0.7, 0.0));
  EXPECT_DOUBLE_EQ(max_torque(knee.strength, 0.7, 100.0), 0.0);
}

TEST(ModelFile, ErrorsNameTheField) {
  auto expect_error = [](const std::string& text, const std::string& fragment) {
    try {
      parse_model_json(text, "bad.json");
      FAIL() << "no error for " << text;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  };
  expect_error("{", "bad.json:1: invalid JSON");
  expect_error("[]", "expected an object");
  expect_error(R"({"format":"other"})", "unsupported format");
  expect_error(R"({"format":"kinedyn-model/1","name":"x","reference_height":1.75,
                  "reference_mass":-1,"segments":[]})",
               "must be finite and > 0");
}
