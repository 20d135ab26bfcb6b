#include "core/cloth/stretch_constraint.hpp"

#include <algorithm>
#include <cmath>

#include "core/common/cpu_dispatch.hpp"

namespace kinedyn {

void build_stretch_limits(const ClothModel& model, double max_stretch, StretchLimits& out) {
  out.edges.clear();
  const double scale = 1.0 + max_stretch;
  for (const ClothEdge& e : model.edges) {
    if (model.inv_mass[e.v[0]] + model.inv_mass[e.v[1]] == 0.0) continue;  // both ends pinned
    const double limit = scale * e.rest_length;
    const double wa = model.inv_mass[e.v[0]], wb = model.inv_mass[e.v[1]];
    out.edges.push_back({e.v[0], e.v[1], limit, limit * limit, wa / (wa + wb), wb / (wa + wb)});
  }
  out.max_stretch = max_stretch;
}

// The model is not read: `limits` were built from it (build_stretch_limits) and carry each
// edge's ends, limit and inverse-mass shares.
KINEDYN_FMA_CLONES int constrain_elongated_edges(const ClothModel& /*model*/,
                                                 const StretchLimits& limits, int iterations,
                                                 std::vector<Vec3>& x, std::vector<Vec3>& v) {
  // Raw pointers: the stores into x and v cannot then make the compiler reload the model's
  // arrays for every edge.
  const StretchLimits::Edge* edges = limits.edges.data();
  const int edge_count = static_cast<int>(limits.edges.size());
  Vec3* xp = x.data();
  Vec3* vp = v.data();
  int corrections = 0;
  for (int it = 0; it < iterations; ++it) {
    int this_pass = 0;
    for (int k = 0; k < edge_count; ++k) {
      const StretchLimits::Edge& e = edges[k];
      const int a = e.a, b = e.b;
      const Vec3 d = xp[b] - xp[a];
      const double len2 = glm::dot(d, d);
      if (len2 <= e.limit2) continue;
      // 1 / |d| as |d| / |d|²: the division no longer waits for the square root (the two
      // overlap; a pass is a chain of corrections through shared particles), at rounding level.
      const double inv_len2 = 1.0 / len2;
      const double len = std::sqrt(len2);
      const Vec3 u = d * (len * inv_len2);
      xp[a] += u * ((len - e.limit) * e.share_a);
      xp[b] -= u * ((len - e.limit) * e.share_b);
      const double separating = glm::dot(vp[b] - vp[a], u);
      if (separating > 0.0) {
        vp[a] += u * (separating * e.share_a);
        vp[b] -= u * (separating * e.share_b);
      }
      ++this_pass;
    }
    corrections += this_pass;
    if (this_pass == 0) break;
  }
  return corrections;
}

int constrain_elongated_edges(const ClothModel& model, double max_stretch, int iterations,
                              std::vector<Vec3>& x, std::vector<Vec3>& v) {
  StretchLimits limits;
  build_stretch_limits(model, max_stretch, limits);
  return constrain_elongated_edges(model, limits, iterations, x, v);
}

KINEDYN_FMA_CLONES double max_edge_stretch(const ClothModel& model, const std::vector<Vec3>& x) {
  // The largest |d|² / L² found by comparing cross products (|d|² L_best² > |d_best|² L²),
  // one square root and division at the end instead of one per edge: the divider is what
  // the frame waits for (docs/cloth.md, sixth pass).
  double best_len2 = 0.0, best_rest2 = 1.0;
  const ClothEdge* edges = model.edges.data();
  const Vec3* xp = x.data();
  for (int k = 0; k < model.edge_count(); ++k) {
    const Vec3 d = xp[edges[k].v[1]] - xp[edges[k].v[0]];
    const double len2 = glm::dot(d, d), rest2 = edges[k].rest_length * edges[k].rest_length;
    if (len2 * best_rest2 > best_len2 * rest2) best_len2 = len2, best_rest2 = rest2;
  }
  return std::sqrt(best_len2 / best_rest2);
}

}  // namespace kinedyn
