#include "core/cloth/normal_control.hpp"

#include <cmath>

#include "core/cloth/cloth_forces.hpp"
#include "core/common/cpu_dispatch.hpp"

namespace kinedyn {

KINEDYN_FMA_CLONES void face_normals(const ClothModel& model, const std::vector<Vec3>& x,
                                     std::vector<Vec3>& out) {
  for (int f = 0; f < model.face_count(); ++f) {
    const auto& t = model.faces[f];
    const Vec3 c = glm::cross(x[t[1]] - x[t[0]], x[t[2]] - x[t[0]]);
    const double l = glm::length(c);
    out[f] = l > 0.0 ? c * (1.0 / l) : Vec3(0.0);  // a collapsed face has no direction to offer
  }
}

KINEDYN_FMA_CLONES void average_normals(const ClothModel& model,
                                        const std::vector<Vec3>& face_normal,
                                        std::vector<Vec3>& out) {
  for (int i = 0; i < model.particle_count(); ++i) {
    Vec3 sum(0.0);
    for (int k = model.particle_face_start[i]; k < model.particle_face_start[i + 1]; ++k)
      sum += face_normal[model.particle_faces[k]];
    const double l = glm::length(sum);
    out[i] =
        l > 0.0 ? sum * (1.0 / l) : face_normal[model.particle_faces[model.particle_face_start[i]]];
  }
}

KINEDYN_FMA_CLONES void controlled_normals(const ClothModel& model, const std::vector<Vec3>& x,
                                           const std::vector<Vec3>& face_normal,
                                           const std::vector<Vec3>& average,
                                           std::vector<Vec3>& edge_force, std::vector<Vec3>& out) {
  for (int e = 0; e < model.edge_count(); ++e)
    edge_force[e] = edge_elastic_force(model, model.edges[e], x);  // eq. 4.1, on v[0]
  // A floor far below any real force (N): keeps the weights defined, and equal, at rest.
  constexpr double kFloor = 1e-12;
  // Accumulated face by face (each particle still sums its faces in ascending order, as
  // the particle's face list runs): per corner k of face f, f_i^j from its edges k→k+1 and
  // k+2→k, each edge's force signed for the end it acts on (eq. 4.4).
  Vec3* sum = out.data();
  const Vec3* force = edge_force.data();
  const ClothEdge* edges = model.edges.data();
  for (int i = 0; i < model.particle_count(); ++i) sum[i] = Vec3(0.0);
  for (int f = 0; f < model.face_count(); ++f) {
    const auto& t = model.faces[f];
    const auto& fe = model.face_edges[f];
    auto on = [&](int e, int i) { return edges[e].v[0] == i ? force[e] : -force[e]; };
    const Vec3 nf = face_normal[f];
    for (int corner = 0; corner < 3; ++corner) {
      const int i = t[corner];
      const Vec3 fij = on(fe[corner], i) + on(fe[(corner + 2) % 3], i);
      sum[i] += nf * (glm::length(fij) + kFloor);
    }
  }
  for (int i = 0; i < model.particle_count(); ++i) {
    // Dividing by Σ|f| does not change the direction; only the normalisation matters.
    const double l = glm::length(out[i]);
    out[i] = l > 1e-300 ? out[i] * (1.0 / l) : average[i];
  }
}

}  // namespace kinedyn
