#include "core/cloth/cloth_forces.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "core/cloth/cloth_workspace.hpp"
#include "core/common/cpu_dispatch.hpp"

namespace kinedyn {

bool bending_forces(double k_bend, double rest_bend, const Vec3& x1, const Vec3& x2, const Vec3& x3,
                    const Vec3& x4, Vec3& f1, Vec3& f2, Vec3& f3, Vec3& f4) {
  const Vec3 n1 = glm::cross(x1 - x3, x1 - x4), n2 = glm::cross(x2 - x4, x2 - x3);
  return bending_forces(k_bend, rest_bend, x1, x2, x3, x4, n1, glm::length(n1), n2, glm::length(n2),
                        f1, f2, f3, f4);
}

namespace {

/// Adds Bridson, Marino and Fedkiw's (2003) bending forces (4.4.2) on an interior edge x3–x4 with
/// tips x1, x2, from what the spring and the faces already computed: the edge vector
/// e = x4 - x3 with |e|², |e| and e / |e|, and per face its cross product c, 1 / |c| and
/// c / |c|² (a, b).  Bridson's normals are n1 = (x1 - x3) × (x1 - x4) = sign c1 and
/// n2 = (x2 - x4) × (x2 - x3) = sign c2: the sign cancels in the angle and only flips the
/// forces, so it is applied to the magnitude.
///  - sin(θ/2) is signed by (n1 × n2) · e = -|e|² (n1 · (x2 - x3)) (n1 = e × (x1 - x3),
///    n2 = (x2 - x3) × e and the vector triple product), the cheaper form;
///  - the modes are u1 = |e| a, u2 = |e| b, u3 = (α1 - |e|) a + (α2 - |e|) b and
///    u4 = -(α1 a + α2 b), with αk = (xk - x3) · e / |e|: they sum to zero.
/// bending_forces is this with sign 1 (the same values).  Always inlined: bending_forces
/// calls it too, and a call in the edge loop (sixteen arguments) costs a third more.
[[gnu::always_inline]] inline void add_bending(double k_bend, double rest_bend, double sign,
                                               const Vec3& x1, const Vec3& x2, const Vec3& x3,
                                               double e_2, double le, const Vec3& e_unit,
                                               const ClothWorkspace::FaceCross& face1,
                                               const ClothWorkspace::FaceCross& face2, Vec3& f1,
                                               Vec3& f2, Vec3& f3, Vec3& f4) {
  const double l1 = face1.length, l2 = face2.length;
  if (!(l1 > 1e-12) || !(l2 > 1e-12) || !(e_2 > 1e-24)) return;
  const Vec3 &c1 = face1.cross, &a = face1.scaled, &b = face2.scaled;
  const Vec3 q1 = x1 - x3, q2 = x2 - x3;
  const double cos_theta = glm::dot(c1, face2.cross) * (face1.inv_length * face2.inv_length);
  double sin_half = std::sqrt(std::max(0.0, 0.5 * (1.0 - cos_theta)));
  if (sign * glm::dot(c1, q2) > 0.0) sin_half = -sin_half;
  // With sin(θ/2) signed so, this drives it back towards its rest value.
  const double magnitude = k_bend * e_2 / (l1 + l2) * (sin_half - rest_bend) * sign;
  const double s1 = glm::dot(q1, e_unit) * magnitude, s2 = glm::dot(q2, e_unit) * magnitude;
  const double s0 = le * magnitude;
  f1 += a * s0;
  f2 += b * s0;
  f3 += a * (s1 - s0) + b * (s2 - s0);
  f4 -= a * s1 + b * s2;
}

}  // namespace

bool bending_forces(double k_bend, double rest_bend, const Vec3& x1, const Vec3& x2, const Vec3& x3,
                    const Vec3& x4, const Vec3& n1, double l1, const Vec3& n2, double l2, Vec3& f1,
                    Vec3& f2, Vec3& f3, Vec3& f4) {
  const Vec3 e = x4 - x3;
  const double e_2 = glm::dot(e, e);
  if (!(l1 > 1e-12) || !(l2 > 1e-12) || !(e_2 > 1e-24)) return false;
  const double le = std::sqrt(e_2);
  const double inv_l1 = 1.0 / l1, inv_l2 = 1.0 / l2;
  const ClothWorkspace::FaceCross face1{n1, l1, inv_l1, n1 * (inv_l1 * inv_l1)},
      face2{n2, l2, inv_l2, n2 * (inv_l2 * inv_l2)};
  f1 = f2 = f3 = f4 = Vec3(0.0);
  add_bending(k_bend, rest_bend, 1.0, x1, x2, x3, e_2, le, e * (1.0 / le), face1, face2, f1, f2, f3,
              f4);
  return true;
}

KINEDYN_FMA_CLONES void cloth_accelerations(const ClothModel& model,
                                            const ClothStepSettings& settings,
                                            const std::vector<Vec3>& x, const std::vector<Vec3>& v,
                                            const ClothState& contacts, ClothWorkspace& ws,
                                            std::vector<Vec3>& acc) {
  const ClothMaterial& mat = model.material;
  const int n = model.particle_count();
  const int face_count = model.face_count();
  // Raw pointers: stores through them cannot then make the compiler reload the vectors'
  // data pointers for every element.
  const Vec3* xp = x.data();
  const Vec3* vp = v.data();
  Vec3* force = ws.force.data();
  ClothWorkspace::FaceCross* cross = ws.face_cross.data();
  const std::array<int, 3>* faces = model.faces.data();
  for (int i = 0; i < n; ++i) force[i] = Vec3(0.0);

  // Face cross products, shared with the bending of the faces' edges below, and each face's
  // air drag: -c A (v_rel · n) n on the face's normal velocity relative to the wind, shared
  // by its corners.  cross = 2 A n, so A n (n · v) = cross (cross · v) / (2 |cross|).
  const bool drag_on = mat.air_drag > 0.0;
  const double drag_per_corner = -mat.air_drag / 6.0;  // / 2 (the cross) / 3 (the corners)
  const Vec3 wind = settings.wind;
  for (int f = 0; f < face_count; ++f) {
    const auto& t = faces[f];
    const Vec3 x0 = xp[t[0]];
    const Vec3 c = glm::cross(xp[t[1]] - x0, xp[t[2]] - x0);
    const double l = glm::length(c);
    const double inv = 1.0 / l;  // inf for a degenerate face: unused
    cross[f] = {c, l, inv, c * (inv * inv)};
    if (drag_on && l > 1e-300) {
      const Vec3 v_rel = (vp[t[0]] + vp[t[1]] + vp[t[2]]) * (1.0 / 3.0) - wind;
      const Vec3 fd = c * (glm::dot(c, v_rel) * inv * drag_per_corner);
      force[t[0]] += fd, force[t[1]] += fd, force[t[2]] += fd;
    }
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
                  xp[a], len2, len, u, cross[g], cross[h], force[e.opposite[0]],
                  force[e.opposite[1]], force[a], force[b]);
    }
  }

  const double* inv_mass = model.inv_mass.data();
  const unsigned char* in_contact = contacts.in_contact.data();
  const Vec3* contact_normal = contacts.contact_normal.data();
  const Vec3 gravity = settings.gravity;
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
