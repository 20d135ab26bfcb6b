#include "core/cloth/stretch_constraint.hpp"

#include <algorithm>
#include <cmath>

namespace kinedyn {

int constrain_elongated_edges(const ClothModel& model, double max_stretch, int iterations,
                              std::vector<Vec3>& x, std::vector<Vec3>& v) {
  // Raw pointers: the stores into x and v cannot then make the compiler reload the model's
  // arrays for every edge.
  const ClothEdge* edges = model.edges.data();
  const int edge_count = model.edge_count();
  const double* inv_mass = model.inv_mass.data();
  Vec3* xp = x.data();
  Vec3* vp = v.data();
  const double scale = 1.0 + max_stretch;
  int corrections = 0;
  for (int it = 0; it < iterations; ++it) {
    int this_pass = 0;
    for (int k = 0; k < edge_count; ++k) {
      const ClothEdge& e = edges[k];
      const int a = e.v[0], b = e.v[1];
      const Vec3 d = xp[b] - xp[a];
      const double len2 = glm::dot(d, d);
      const double limit = scale * e.rest_length;
      if (len2 <= limit * limit) continue;
      const double wa = inv_mass[a], wb = inv_mass[b];
      if (wa + wb == 0.0) continue;
      const double len = std::sqrt(len2);
      const Vec3 u = d / len;
      const double w = 1.0 / (wa + wb);
      xp[a] += u * ((len - limit) * wa * w);
      xp[b] -= u * ((len - limit) * wb * w);
      const double separating = glm::dot(vp[b] - vp[a], u);
      if (separating > 0.0) {
        vp[a] += u * (separating * wa * w);
        vp[b] -= u * (separating * wb * w);
      }
      ++this_pass;
    }
    corrections += this_pass;
    if (this_pass == 0) break;
  }
  return corrections;
}

double max_edge_stretch(const ClothModel& model, const std::vector<Vec3>& x) {
  double worst = 0.0;
  for (const ClothEdge& e : model.edges)
    worst = std::max(worst, glm::length(x[e.v[1]] - x[e.v[0]]) / e.rest_length);
  return worst;
}

}  // namespace kinedyn
