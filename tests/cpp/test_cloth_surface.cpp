// Geometric smoothing (4.3): particle normal control (eqs. 4.2–4.4), edge length control
// (eqs. 4.5–4.6), the tessellation's topology (18 triangles per coarse triangle, 1,944 for
// the skirt, one watertight mesh), and the PN-only comparison mode.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <memory>
#include <random>

#include "core/cloth/cloth_simulation.hpp"
#include "core/cloth/normal_control.hpp"
#include "core/cloth/skirt.hpp"
#include "core/common/error.hpp"
#include "test_helpers.hpp"

using namespace kinedyn;

namespace {

const ClothBodyFrame& standing() {
  static const ClothBodyFrame f = standing_body_frame(test::humanoid());
  return f;
}

ClothModel mesh_model(const std::vector<Vec3>& x, const std::vector<std::array<int, 3>>& faces) {
  ClothMeshInput mesh;
  mesh.positions = x;
  mesh.faces = faces;
  return build_cloth_model(mesh, test::humanoid(), standing(), {}, "test", "test");
}

void expect_near(const Vec3& a, const Vec3& b, double tol) {
  EXPECT_NEAR(a.x, b.x, tol);
  EXPECT_NEAR(a.y, b.y, tol);
  EXPECT_NEAR(a.z, b.z, tol);
}

double dense_length(const PnCurve& c) {
  double len = 0.0;
  Vec3 prev = curve_point(c, 0.0);
  for (int k = 1; k <= 2000; ++k) {
    const Vec3 p = curve_point(c, k / 2000.0);
    len += glm::length(p - prev);
    prev = p;
  }
  return len;
}

/// The length of the two controlled halves, measured densely (independently of the
/// control's quadrature).
double controlled_length(const Vec3& pa, const Vec3& na, const Vec3& pb, const Vec3& nb,
                         const EdgeControl& c) {
  return dense_length(pn_edge_curve(pa, na, c.midpoint, c.normal)) +
         dense_length(pn_edge_curve(c.midpoint, c.normal, pb, nb));
}

}  // namespace

TEST(NormalControl, WeightsFaceNormalsByTheirElasticForces) {
  // Particle 0 is shared by two faces folded along edge 0–2; edge 0–1 is stretched, so
  // face (0, 1, 2) pulls on particle 0 harder than face (0, 2, 3).
  const std::vector<Vec3> rest = {Vec3(0, 1, 0), Vec3(0.3, 1, 0), Vec3(0, 1.3, 0),
                                  Vec3(-0.3, 1, 0)};
  const ClothModel m = mesh_model(rest, {{0, 1, 2}, {0, 2, 3}});
  std::vector<Vec3> x = rest;
  x[1] = Vec3(0.45, 1.0, 0.05);   // edge 0–1 from 0.3 to ~0.45
  x[3] = Vec3(-0.28, 1.0, 0.12);  // face 2 folds up
  std::vector<Vec3> face_n(2), avg(4), out(4), edge_force(m.edge_count());
  face_normals(m, x, face_n);
  average_normals(m, face_n, avg);
  controlled_normals(m, x, face_n, avg, edge_force, out);
  // Eq. 4.1 by hand, the force on particle 0 along each edge; eq. 4.4 per face; eq. 4.3.
  const double k = m.material.k_elastic;
  auto f_on_0 = [&](int j) {
    const Vec3 d = x[j] - x[0];
    return d / glm::length(d) * (k * (glm::length(d) - glm::length(rest[j] - rest[0])));
  };
  const double w1 = glm::length(f_on_0(1) + f_on_0(2)), w2 = glm::length(f_on_0(2) + f_on_0(3));
  EXPECT_GT(w1, 5.0 * w2);
  const Vec3 expected = glm::normalize((face_n[0] * w1 + face_n[1] * w2) / (w1 + w2));
  expect_near(out[0], expected, 1e-9);
  // It leans towards face 1's normal, away from the plain average.
  EXPECT_GT(glm::dot(out[0], face_n[0]), glm::dot(avg[0], face_n[0]));
  // At rest every force vanishes and the weights are equal: the plain average.
  face_normals(m, rest, face_n);
  average_normals(m, face_n, avg);
  controlled_normals(m, rest, face_n, avg, edge_force, out);
  for (int i = 0; i < 4; ++i) expect_near(out[i], avg[i], 1e-12);
}

TEST(EdgeLengthControl, BringsAShortenedCurveWithinTwoPercentOfItsRestLength) {
  EdgeControlSettings st;
  struct Case {
    Vec3 pa, na, pb, nb;
    double rest;
  };
  const Case cases[] = {
      {Vec3(0), Vec3(0, 0, 1), Vec3(0.8, 0, 0), Vec3(0, 0, 1), 1.0},  // flat, 20% short
      {Vec3(0), glm::normalize(Vec3(-0.2, 0, 1)), Vec3(0.9, 0.1, 0),
       glm::normalize(Vec3(0.3, 0, 1)), 1.0},
      {Vec3(0.1, 1.0, 0.2), glm::normalize(Vec3(0, 1, 1)), Vec3(0.15, 0.9, 0.3),
       glm::normalize(Vec3(0, 1, 0.8)), 0.2},
      {Vec3(0), Vec3(0, 1, 0), Vec3(0.5, 0, 0), Vec3(0, 1, 0), 1.0},  // half its rest length
  };
  for (const Case& c : cases) {
    const double before = dense_length(pn_edge_curve(c.pa, c.na, c.pb, c.nb));
    ASSERT_LT(before, 0.99 * c.rest);
    const EdgeControl r = control_edge_length(c.pa, c.na, c.pb, c.nb, c.rest, st);
    EXPECT_TRUE(r.shortened);
    EXPECT_GT(r.h, 0.0);
    // Eq. 4.5: the midpoint moved along the original curve's midpoint normal.
    expect_near(r.midpoint, r.base + r.normal * r.h, 1e-15);
    EXPECT_NEAR(controlled_length(c.pa, c.na, c.pb, c.nb, r) / c.rest, 1.0, 0.02);
    EXPECT_NEAR(polyline_controlled_length(c.pa, c.na, c.pb, c.nb, r, 2000) / c.rest, 1.0, 0.02);
  }
  // A curve at (or above) its rest length is left alone (the dynamics handles elongation).
  const EdgeControl r =
      control_edge_length(Vec3(0), Vec3(0, 0, 1), Vec3(1, 0, 0), Vec3(0, 0, 1), 1.0, st);
  EXPECT_FALSE(r.shortened);
  EXPECT_EQ(r.h, 0.0);
  expect_near(r.midpoint, Vec3(0.5, 0, 0), 1e-15);
}

TEST(Tessellation, EighteenTrianglesPerFaceInOneWatertightMesh) {
  const ClothModel skirt = make_skirt(test::humanoid(), standing());
  const TessellationLayout layout = build_tessellation(skirt, {});
  EXPECT_EQ(layout.triangles_per_face, 18);
  ASSERT_EQ(layout.triangles.size(), 1944u);
  // Particles, one midpoint per edge, 7 points inside each face (4 centres, 3 inner midpoints).
  EXPECT_EQ(layout.samples.size(), 66u + 174u + 108u * 7u);
  std::map<std::pair<uint32_t, uint32_t>, int> directed;
  for (const auto& t : layout.triangles)
    for (int k = 0; k < 3; ++k) {
      ASSERT_LT(t[k], layout.samples.size());
      ++directed[{t[k], t[(k + 1) % 3]}];
    }
  int border = 0, undirected = 0;
  for (const auto& [e, count] : directed) {
    EXPECT_EQ(count, 1);  // consistently oriented: no edge twice in the same direction
    if (!directed.count({e.second, e.first})) ++border;
    if (e.first < e.second || !directed.count({e.second, e.first})) ++undirected;
  }
  EXPECT_EQ(border, 2 * 24);  // each coarse border edge becomes two chords
  // A tube: V - E + F = 0.
  EXPECT_EQ(static_cast<long>(layout.samples.size()) - undirected + 1944, 0);
  TessellationOptions grid;
  grid.scheme = TessellationScheme::Grid;
  grid.level = 2;
  EXPECT_EQ(build_tessellation(skirt, grid).triangles.size(), 108u * 16u);
  grid.level = 0;
  EXPECT_THROW(build_tessellation(skirt, grid), Error);
}

TEST(Smoothing, FlatRestMeshStaysFlatInBothModes) {
  const std::vector<Vec3> x = {Vec3(0, 1, 0), Vec3(0.3, 1, 0), Vec3(0.3, 1.3, 0), Vec3(0, 1.3, 0)};
  const ClothModel m = mesh_model(x, {{0, 1, 2}, {0, 2, 3}});
  for (auto scheme : {TessellationScheme::Fan18, TessellationScheme::Grid}) {
    TessellationOptions to;
    to.scheme = scheme;
    const TessellationLayout layout = build_tessellation(m, to);
    for (SmoothingMode mode : {SmoothingMode::Proposed, SmoothingMode::PnOnly}) {
      SmoothingSettings st;
      st.mode = mode;
      SmoothingWorkspace ws(m);
      ClothSurface surface = make_surface(layout);
      smooth_cloth(m, layout, st, x, ws, surface);
      for (size_t k = 0; k < surface.positions.size(); ++k) {
        EXPECT_NEAR(surface.positions[k].z, 0.0, 1e-15);
        expect_near(surface.normals[k], Vec3(0, 0, 1), 1e-15);
      }
    }
  }
}

TEST(Smoothing, PnOnlyEvaluatesTheCoarsePatchesAndProposedKeepsParticlesAndMidpoints) {
  const Model& body = test::humanoid();
  auto skirt = std::make_shared<const ClothModel>(make_skirt(body, standing()));
  ClothSimulation sim(skirt, {}, {}, {}, standing());
  for (int k = 0; k < 45; ++k) advance_cloth(sim, standing());  // hang and fold
  const std::vector<Vec3>& x = sim.state.x;
  const SmoothingWorkspace& ws = sim.smoothing_workspace;
  int shortened = 0;
  for (const EdgeControl& e : ws.edge) shortened += e.shortened ? 1 : 0;
  EXPECT_GT(shortened, 0);  // a hanging skirt folds: some borders are short
  for (size_t k = 0; k < sim.layout.samples.size(); ++k) {
    const SurfaceSample& s = sim.layout.samples[k];
    if (s.kind == SurfaceSample::Kind::Particle) {
      EXPECT_EQ(sim.surface.positions[k], x[s.index]);
      EXPECT_EQ(sim.surface.normals[k], ws.controlled_normal[s.index]);
    } else if (s.kind == SurfaceSample::Kind::EdgeMidpoint) {
      EXPECT_EQ(sim.surface.positions[k], ws.edge[s.index].midpoint);
    }
    EXPECT_NEAR(glm::length(sim.surface.normals[k]), 1.0, 1e-12);
  }
  // PN-only: every point is its coarse patch, built from the averaged normals.
  sim.smoothing.mode = SmoothingMode::PnOnly;
  resmooth_cloth(sim);
  for (size_t k = 0; k < sim.layout.samples.size(); ++k) {
    const SurfaceSample& s = sim.layout.samples[k];
    const auto& t = skirt->faces[s.face];
    const std::vector<Vec3>& n = ws.average_normal;
    PnPatch patch;
    build_pn_patch(x[t[0]], x[t[1]], x[t[2]], n[t[0]], n[t[1]], n[t[2]], patch);
    expect_near(sim.surface.positions[k], pn_point(patch, s.coarse), 1e-12);
    expect_near(sim.surface.normals[k], pn_normal(patch, s.coarse), 1e-12);
  }
}

TEST(Smoothing, Fan18PointsAreTheirRebuiltSubpatchesEvaluated) {
  // Fan18 evaluates its interior points straight from the sub-patch borders; they must be
  // the four PN sub-patches of 4.3.3 (Figure 4.4) evaluated at those points.
  const Model& body = test::humanoid();
  auto skirt = std::make_shared<const ClothModel>(make_skirt(body, standing()));
  ClothSimulation sim(skirt, {}, {}, {}, standing());
  for (int k = 0; k < 45; ++k) advance_cloth(sim, standing());  // hang and fold
  ASSERT_FALSE(sim.layout.fan_points.empty());
  SmoothingWorkspace& ws = sim.smoothing_workspace;
  build_subpatches(*skirt, sim.state.x, ws.controlled_normal, ws);
  int checked = 0;
  for (size_t k = 0; k < sim.layout.samples.size(); ++k) {
    const SurfaceSample& s = sim.layout.samples[k];
    if (s.kind != SurfaceSample::Kind::Patch) continue;
    const PnPatch& patch = ws.sub[s.face][s.subpatch];
    expect_near(sim.surface.positions[k], pn_point(patch, s.sub), 1e-14);
    expect_near(sim.surface.normals[k], pn_normal(patch, s.sub), 1e-14);
    ++checked;
  }
  EXPECT_EQ(checked, 108 * 7);
}
