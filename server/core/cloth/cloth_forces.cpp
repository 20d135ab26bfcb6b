#include "core/cloth/cloth_forces.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "core/cloth/cloth_workspace.hpp"

namespace kinedyn {

bool bending_forces(double k_bend, double rest_bend, const Vec3& x1, const Vec3& x2, const Vec3& x3,
                    const Vec3& x4, Vec3& f1, Vec3& f2, Vec3& f3, Vec3& f4) {
  const Vec3 n1 = glm::cross(x1 - x3, x1 - x4), n2 = glm::cross(x2 - x4, x2 - x3);
  return bending_forces(k_bend, rest_bend, x1, x2, x3, x4, n1, glm::length(n1), n2, glm::length(n2),
                        f1, f2, f3, f4);
}

bool bending_forces(double k_bend, double rest_bend, const Vec3& x1, const Vec3& x2, const Vec3& x3,
                    const Vec3& x4, const Vec3& n1, double l1, const Vec3& n2, double l2, Vec3& f1,
                    Vec3& f2, Vec3& f3, Vec3& f4) {
  const Vec3 e = x4 - x3;
  const double e_2 = glm::dot(e, e);
  if (!(l1 > 1e-12) || !(l2 > 1e-12) || !(e_2 > 1e-24)) return false;
  const double le = std::sqrt(e_2);
  const double inv_l1 = 1.0 / l1, inv_l2 = 1.0 / l2;  // multiplications, not divisions, below
  const double cos_theta = glm::dot(n1, n2) * (inv_l1 * inv_l2);
  double sin_half = std::sqrt(std::max(0.0, 0.5 * (1.0 - cos_theta)));
  if (glm::dot(glm::cross(n1, n2), e) < 0.0) sin_half = -sin_half;
  // With sin(θ/2) signed by (n1 × n2) · e, this drives it back towards its rest value.
  const double magnitude = k_bend * e_2 / (l1 + l2) * (sin_half - rest_bend);
  const Vec3 a = n1 * (inv_l1 * inv_l1), b = n2 * (inv_l2 * inv_l2);  // N / |N|²
  const Vec3 e_unit = e * (1.0 / le);
  const Vec3 u1 = a * le, u2 = b * le;
  const Vec3 u3 = a * glm::dot(x1 - x4, e_unit) + b * glm::dot(x2 - x4, e_unit);
  const Vec3 u4 = -(u1 + u2 + u3);  // the four modes sum to zero
  f1 = u1 * magnitude, f2 = u2 * magnitude, f3 = u3 * magnitude, f4 = u4 * magnitude;
  return true;
}

namespace {

/// bending_forces for an interior edge from what the spring and the faces already computed:
/// the edge vector e = x4 - x3 with |e|², |e| and e / |e|, and per face its cross product c,
/// 1 / |c| and c / |c|², unsigned.  Bridson's normals are sign · c for both faces, so the
/// sign cancels in the angle and only flips the four forces: applying it to the magnitude
/// gives the same values as bending_forces, bit for bit (negation is exact).
inline void add_bending(double k_bend, double rest_bend, double sign, const Vec3& x1,
                        const Vec3& x2, const Vec3& x4, const Vec3& e, double e_2, double le,
                        const Vec3& e_unit, const Vec3& c1, double l1, double inv_l1, const Vec3& a,
                        const Vec3& c2, double l2, double inv_l2, const Vec3& b, Vec3& f1, Vec3& f2,
                        Vec3& f3, Vec3& f4) {
  if (!(l1 > 1e-12) || !(l2 > 1e-12) || !(e_2 > 1e-24)) return;
  const double cos_theta = glm::dot(c1, c2) * (inv_l1 * inv_l2);
  double sin_half = std::sqrt(std::max(0.0, 0.5 * (1.0 - cos_theta)));
  if (glm::dot(glm::cross(c1, c2), e) < 0.0) sin_half = -sin_half;
  const double magnitude = k_bend * e_2 / (l1 + l2) * (sin_half - rest_bend) * sign;
  const Vec3 u1 = a * le, u2 = b * le;
  const Vec3 u3 = a * glm::dot(x1 - x4, e_unit) + b * glm::dot(x2 - x4, e_unit);
  const Vec3 u4 = -(u1 + u2 + u3);
  f1 += u1 * magnitude, f2 += u2 * magnitude, f3 += u3 * magnitude, f4 += u4 * magnitude;
}

}  // namespace

void cloth_accelerations(const ClothModel& model, const ClothStepSettings& settings,
                         const std::vector<Vec3>& x, const std::vector<Vec3>& v,
                         const ClothState& contacts, ClothWorkspace& ws, std::vector<Vec3>& acc) {
  const ClothMaterial& mat = model.material;
  const int n = model.particle_count();
  const int face_count = model.face_count();
  // Raw pointers: stores through them cannot then make the compiler reload the vectors'
  // data pointers for every element.
  const Vec3* xp = x.data();
  const Vec3* vp = v.data();
  Vec3* force = ws.force.data();
  Vec3* cross = ws.face_cross.data();
  double* cross_length = ws.face_cross_length.data();
  double* inv_length = ws.face_inv_length.data();
  Vec3* scaled_cross = ws.face_scaled_cross.data();
  const std::array<int, 3>* faces = model.faces.data();
  for (int i = 0; i < n; ++i) force[i] = Vec3(0.0);

  // Face cross products, shared by the air drag and the bending of the faces' edges.
  for (int f = 0; f < face_count; ++f) {
    const auto& t = faces[f];
    const Vec3 x0 = xp[t[0]];
    const Vec3 c = glm::cross(xp[t[1]] - x0, xp[t[2]] - x0);
    const double l = glm::length(c);
    const double inv = 1.0 / l;  // inf for a degenerate face: unused
    cross[f] = c;
    cross_length[f] = l;
    inv_length[f] = inv;
    scaled_cross[f] = c * (inv * inv);
  }

  const double k_elastic = mat.k_elastic, edge_damping = mat.edge_damping, k_bend = mat.k_bend;
  const ClothEdge* edges = model.edges.data();
  const int edge_count = model.edge_count();
  for (int k = 0; k < edge_count; ++k) {
    const ClothEdge& e = edges[k];
    const int a = e.v[0], b = e.v[1];
    const Vec3 d = xp[b] - xp[a];
    const double len2 = glm::dot(d, d);
    const double len = std::sqrt(len2);  // glm::length, whose unit vector bending reuses
    const Vec3 u = d * (1.0 / len);
    if (len > 1e-300) {
      // Eq. 4.1 plus damping of the edge's rate of stretch.
      const double f =
          k_elastic * (len - e.rest_length) + edge_damping * glm::dot(vp[b] - vp[a], u);
      force[a] += u * f;
      force[b] -= u * f;
    }
    if (e.face[1] >= 0 && k_bend > 0.0) {
      // Bridson's n1 = (x1 - x3) × (x1 - x4) is face[0]'s cross product when that face runs
      // from v[0] to v[1], and n2 likewise face[1]'s; negated otherwise.
      const int g = e.face[0], h = e.face[1];
      add_bending(k_bend, e.rest_bend, e.forward ? 1.0 : -1.0, xp[e.opposite[0]], xp[e.opposite[1]],
                  xp[b], d, len2, len, u, cross[g], cross_length[g], inv_length[g], scaled_cross[g],
                  cross[h], cross_length[h], inv_length[h], scaled_cross[h], force[e.opposite[0]],
                  force[e.opposite[1]], force[a], force[b]);
    }
  }

  if (mat.air_drag > 0.0) {
    const Vec3 wind = settings.wind;
    const double drag = -mat.air_drag;
    for (int fi = 0; fi < face_count; ++fi) {
      const auto& t = faces[fi];
      // Drag of the face's normal velocity relative to the air: -c A (v_rel · n) n, shared
      // by its corners.  cross = 2 A n, so A n (n · v) = cross (cross · v) / (2 |cross|).
      const Vec3& c = cross[fi];
      const double c_len = cross_length[fi];
      if (!(c_len > 1e-300)) continue;
      const Vec3 v_rel = (vp[t[0]] + vp[t[1]] + vp[t[2]]) * (1.0 / 3.0) - wind;
      const Vec3 f = c * (drag * glm::dot(c, v_rel) / (2.0 * c_len) / 3.0);
      force[t[0]] += f, force[t[1]] += f, force[t[2]] += f;
    }
  }

  const double* inv_mass = model.inv_mass.data();
  const unsigned char* in_contact = contacts.in_contact.data();
  const Vec3* contact_normal = contacts.contact_normal.data();
  const Vec3 gravity = settings.gravity, wind = settings.wind;
  const double air_friction = mat.air_friction;
  Vec3* out = acc.data();
  for (int i = 0; i < n; ++i) {
    if (inv_mass[i] == 0.0) {
      out[i] = Vec3(0.0);
      continue;
    }
    Vec3 a = force[i] * inv_mass[i] + gravity - (vp[i] - wind) * air_friction;
    if (in_contact[i]) {
      // 4.4.4: the body's surface moves linearly within a frame (no acceleration), so keeping
      // the relative velocity tangential means removing the acceleration into the surface.
      const double an = glm::dot(a, contact_normal[i]);
      if (an < 0.0) a -= contact_normal[i] * an;
    }
    out[i] = a;
  }
}

}  // namespace kinedyn
