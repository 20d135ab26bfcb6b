#include "core/cloth/cloth_collision.hpp"

#include <algorithm>
#include <cmath>

#include "core/cloth/capsule_geometry.hpp"
#include "core/common/cpu_dispatch.hpp"

namespace kinedyn {

namespace {

/// A unit vector perpendicular to `axis` (any, for a particle exactly on a capsule's axis).
Vec3 any_perpendicular(const Vec3& axis) {
  const Vec3 t = std::abs(axis.x) < 0.9 ? Vec3(1, 0, 0) : Vec3(0, 1, 0);
  const Vec3 p = glm::cross(axis, t);
  const double l = glm::length(p);
  return l > 0.0 ? p / l : Vec3(0, 0, 1);
}

/// Broad phase: the capsules whose boxes overlap the cloth's box (grown by `pad`).
void find_candidates(const ClothModel& model, const std::vector<Vec3>& x, double pad,
                     ClothWorkspace& ws) {
  Vec3 lo(1e300), hi(-1e300);
  for (const Vec3& p : x) lo = glm::min(lo, p), hi = glm::max(hi, p);
  ws.candidate_count = 0;
  for (int c = 0; c < static_cast<int>(ws.capsules.size()); ++c) {
    const BodyCapsule& k = ws.capsules[c];
    if (!model.collides(k.segment)) continue;
    const Vec3 r(k.radius + pad);
    const Vec3 clo = glm::min(k.p0, k.p1) - r, chi = glm::max(k.p0, k.p1) + r;
    if (clo.x <= hi.x && chi.x >= lo.x && clo.y <= hi.y && chi.y >= lo.y && clo.z <= hi.z &&
        chi.z >= lo.z) {
      ws.candidate_lo[ws.candidate_count] = clo;
      ws.candidate_hi[ws.candidate_count] = chi;
      ws.candidates[ws.candidate_count++] = c;
    }
  }
}

inline bool in_box(const Vec3& p, const Vec3& lo, const Vec3& hi) {
  return p.x >= lo.x && p.x <= hi.x && p.y >= lo.y && p.y <= hi.y && p.z >= lo.z && p.z <= hi.z;
}

/// Keeps only the non-approaching part of the velocity relative to the surface, with
/// Coulomb friction on the removed normal velocity; records the contact.
void respond(int i, const Vec3& normal, const Vec3& surface_velocity, double friction,
             ClothState& s) {
  const Vec3 rel = s.v[i] - surface_velocity;
  const double vn = glm::dot(rel, normal);
  if (vn < 0.0) {
    Vec3 tangential = rel - normal * vn;
    const double vt = glm::length(tangential);
    if (vt > 0.0) tangential *= std::max(0.0, 1.0 - friction * (-vn) / vt);
    s.v[i] = surface_velocity + tangential;
  }
  s.in_contact[i] = 1;
  s.contact_normal[i] = normal;
  s.contact_velocity[i] = surface_velocity;
}

/// One pass of (a, c) over the particles marked in ws.vertex_active.  A particle that this
/// pass neither moves nor finds within a capsule's contact band is unmarked: the next pass
/// (same capsules, same candidates, the particle where it was) would do nothing to it either,
/// so skipping it changes no result.  A particle that was moved or touched stays marked.
int vertex_pass(const ClothModel& model, const ClothStepSettings& st, ClothState& s,
                ClothWorkspace& ws) {
  int corrections = 0;
  const int n = model.particle_count();
  const double* inv_mass = model.inv_mass.data();
  unsigned char* active = ws.vertex_active.data();
  const int* candidates = ws.candidates.data();
  const Vec3* box_lo = ws.candidate_lo.data();
  const Vec3* box_hi = ws.candidate_hi.data();
  const int count = ws.candidate_count;
  for (int i = 0; i < n; ++i) {
    if (!active[i] || inv_mass[i] == 0.0) continue;
    bool touched = false;
    for (int k = 0; k < count; ++k) {
      if (!in_box(s.x[i], box_lo[k], box_hi[k])) continue;
      const int c = candidates[k];
      const BodyCapsule& cap = ws.capsules[c];
      const double reach = cap.radius + st.collision_margin;
      const double t = closest_on_segment(cap.p0, cap.p1, s.x[i]);
      const Vec3 axis_point = cap.p0 + (cap.p1 - cap.p0) * t;
      const Vec3 d = s.x[i] - axis_point;
      const double dist2 = glm::dot(d, d);
      const double band = reach + st.contact_distance;
      if (dist2 >= band * band) continue;
      const double dist = std::sqrt(dist2);
      const Vec3 normal = dist > 1e-12 ? d * (1.0 / dist) : any_perpendicular(cap.p1 - cap.p0);
      if (dist < reach * (1.0 - 1e-12)) {
        s.x[i] = axis_point + normal * reach;  // (c): the nearest surface point
        ++corrections;
      }
      touched = true;
      respond(i, normal, ws.capsule_v0[c] + (ws.capsule_v1[c] - ws.capsule_v0[c]) * t, st.friction,
              s);
    }
    active[i] = touched ? 1 : 0;
  }
  return corrections;
}

int face_pass(const ClothModel& model, const ClothStepSettings& st, ClothState& s,
              ClothWorkspace& ws) {
  int corrections = 0;
  for (const auto& tri : model.faces) {
    const double w0 = model.inv_mass[tri[0]], w1 = model.inv_mass[tri[1]],
                 w2 = model.inv_mass[tri[2]];
    if (w0 + w1 + w2 == 0.0) continue;
    const Vec3 &a = s.x[tri[0]], &b = s.x[tri[1]], &e = s.x[tri[2]];
    // The face's box, and its bounding sphere (centroid, radius) once a capsule's box
    // overlaps it: both recomputed only when a correction below has moved its corners.
    Vec3 lo = glm::min(a, glm::min(b, e)), hi = glm::max(a, glm::max(b, e));
    Vec3 centroid(0.0);
    double rho = -1.0;  // < 0: not computed yet
    for (int k = 0; k < ws.candidate_count; ++k) {
      const Vec3 &clo = ws.candidate_lo[k], &chi = ws.candidate_hi[k];
      if (clo.x > hi.x || chi.x < lo.x || clo.y > hi.y || chi.y < lo.y || clo.z > hi.z ||
          chi.z < lo.z)
        continue;
      const int c = ws.candidates[k];
      const BodyCapsule& cap = ws.capsules[c];
      // Bounding-sphere reject before the exact segment–triangle query.
      if (rho < 0.0) {
        centroid = (a + b + e) * (1.0 / 3.0);
        rho = std::sqrt(
            std::max({glm::dot(a - centroid, a - centroid), glm::dot(b - centroid, b - centroid),
                      glm::dot(e - centroid, e - centroid)}));
      }
      const double tc = closest_on_segment(cap.p0, cap.p1, centroid);
      const Vec3 dc = centroid - (cap.p0 + (cap.p1 - cap.p0) * tc);
      const double reach_c = cap.radius + rho;
      if (glm::dot(dc, dc) >= reach_c * reach_c) continue;
      const double band = cap.radius + st.collision_margin + st.contact_distance;
      // Exact reject before the segment–triangle query: both axis ends on one side of the
      // face's plane, farther from it than the band (no point of the face is nearer).
      const Vec3 fn = glm::cross(b - a, e - a);
      const double dp = glm::dot(cap.p0 - a, fn), dq = glm::dot(cap.p1 - a, fn);
      const double d_min = std::min(std::abs(dp), std::abs(dq));
      if (dp * dq > 0.0 && d_min * d_min >= band * band * glm::dot(fn, fn)) continue;
      Vec3 on_axis, on_face;
      const double dist2 = closest_segment_triangle(cap.p0, cap.p1, a, b, e, on_axis, on_face);
      if (dist2 >= band * band) continue;  // the face neither enters nor touches the solid
      const double dist = std::sqrt(dist2);
      Vec3 normal;
      double push = 0.0;
      if (dist >= cap.radius) {
        // Touching, not intersecting: a flat face resting on a curved capsule dips towards
        // it between its corners.  Its corners are held (contact) rather than pushed, or
        // they would hop off the surface and fall back every substep.
        normal = (on_face - on_axis) * (1.0 / dist);
      } else if (dist > 1e-9) {
        normal = (on_face - on_axis) * (1.0 / dist);
        push = cap.radius + st.collision_margin - dist;
      } else {
        // The axis pierces the face: push it out sideways, towards where its centre is.
        const Vec3 axis = cap.p1 - cap.p0;
        const double al2 = glm::dot(axis, axis);
        Vec3 side = centroid - on_axis;
        if (al2 > 0.0) side -= axis * (glm::dot(side, axis) / al2);
        const double sl = glm::length(side);
        normal = sl > 1e-12 ? side * (1.0 / sl) : any_perpendicular(axis);
        push = cap.radius + st.collision_margin;
      }
      const double t = closest_on_segment(cap.p0, cap.p1, on_axis);
      const Vec3 surface_velocity = ws.capsule_v0[c] + (ws.capsule_v1[c] - ws.capsule_v0[c]) * t;
      for (int corner = 0; corner < 3; ++corner) {  // (d): the face moves with its vertices
        const int i = tri[corner];
        if (model.inv_mass[i] == 0.0) continue;
        s.x[i] += normal * push;
        respond(i, normal, surface_velocity, st.friction, s);
      }
      if (push > 0.0) {
        ++corrections;
        lo = glm::min(a, glm::min(b, e)), hi = glm::max(a, glm::max(b, e));
        rho = -1.0;
      }
    }
  }
  return corrections;
}

/// Signed distance of p outside the capsule grown by `margin` (negative inside).
double outside(const BodyCapsule& cap, double margin, const Vec3& p) {
  const double t = closest_on_segment(cap.p0, cap.p1, p);
  return glm::length(p - (cap.p0 + (cap.p1 - cap.p0) * t)) - cap.radius - margin;
}

/// Last resort for a particle the projections left inside (capsules overlap, e.g. at the
/// hips): march it along one fixed direction until it is outside every capsule.  A ray
/// leaves each convex capsule exactly once, so this ends after at most one exit per
/// capsule.  Returns the number of particles moved.
int exit_overlaps(const ClothModel& model, const ClothStepSettings& st, ClothState& s,
                  ClothWorkspace& ws) {
  int moved = 0;
  for (int i = 0; i < model.particle_count(); ++i) {
    if (model.inv_mass[i] == 0.0) continue;
    Vec3 dir(0.0);
    int inside_of = -1;
    for (int round = 0; round <= ws.candidate_count; ++round) {
      inside_of = -1;
      for (int k = 0; k < ws.candidate_count && inside_of < 0; ++k)
        if (outside(ws.capsules[ws.candidates[k]], 0.0, s.x[i]) < 0.0) inside_of = ws.candidates[k];
      if (inside_of < 0) break;
      const BodyCapsule& cap = ws.capsules[inside_of];
      if (round == 0) {
        const double t = closest_on_segment(cap.p0, cap.p1, s.x[i]);
        const Vec3 d = s.x[i] - (cap.p0 + (cap.p1 - cap.p0) * t);
        const double l = glm::length(d);
        dir = l > 1e-12 ? d * (1.0 / l) : any_perpendicular(cap.p1 - cap.p0);
      }
      // The exit of the convex capsule (grown by the margin) along dir: f(a) = outside(x + a
      // dir) is convex with f(0) < 0 and slope <= 1, so the root is bracketed by doubling.
      const double f0 = -outside(cap, st.collision_margin, s.x[i]);
      double lo = 0.0, hi = std::max(f0, 1e-6);
      while (outside(cap, st.collision_margin, s.x[i] + dir * hi) < 0.0) lo = hi, hi *= 2.0;
      for (int it = 0; it < 40; ++it) {
        const double mid = 0.5 * (lo + hi);
        (outside(cap, st.collision_margin, s.x[i] + dir * mid) < 0.0 ? lo : hi) = mid;
      }
      s.x[i] += dir * hi;
      const double t = closest_on_segment(cap.p0, cap.p1, s.x[i]);
      respond(i, dir,
              ws.capsule_v0[inside_of] + (ws.capsule_v1[inside_of] - ws.capsule_v0[inside_of]) * t,
              st.friction, s);
      if (round == 0) ++moved;
    }
  }
  return moved;
}

}  // namespace

double max_penetration(const ClothModel& model, const std::vector<Vec3>& x,
                       const std::vector<BodyCapsule>& capsules) {
  double worst = 0.0;
  for (int i = 0; i < model.particle_count(); ++i) {
    if (model.inv_mass[i] == 0.0) continue;
    for (const BodyCapsule& cap : capsules) {
      if (!model.collides(cap.segment)) continue;
      const double t = closest_on_segment(cap.p0, cap.p1, x[i]);
      const double depth = cap.radius - glm::length(x[i] - (cap.p0 + (cap.p1 - cap.p0) * t));
      worst = std::max(worst, depth);
    }
  }
  return worst;
}

KINEDYN_FMA_CLONES void collide_cloth(const ClothModel& model, const ClothStepSettings& st,
                                      ClothState& s, ClothWorkspace& ws, CollisionReport& report,
                                      bool faces) {
  std::fill(s.in_contact.begin(), s.in_contact.end(), 0);
  const double pad = st.collision_margin + st.contact_distance;
  find_candidates(model, s.x, pad, ws);
  report = CollisionReport{};
  if (ws.candidate_count == 0) return;
  // Vertices first (a), so that the face pass sees faces whose corners are outside (b);
  // then vertices again, since moving a face can push a corner into another capsule.  A
  // vertex pass that moves nothing proves every particle outside every capsule.
  auto vertex_passes = [&] {
    std::fill(ws.vertex_active.begin(), ws.vertex_active.end(), 1);
    for (int it = 0; it < st.vertex_iterations; ++it) {
      const int c = vertex_pass(model, st, s, ws);
      report.vertex_corrections += c;
      if (c == 0) return true;
    }
    return false;
  };
  bool outside_all = vertex_passes();
  if (st.face_collision && faces) {
    report.face_corrections = face_pass(model, st, s, ws);
    if (report.face_corrections > 0) {
      // Corrections moved particles: the broad phase is redone so that none can end up in
      // a capsule it did not consider.
      find_candidates(model, s.x, pad, ws);
      outside_all = vertex_passes();
    }
  }
  if (outside_all) return;
  find_candidates(model, s.x, pad, ws);
  report.vertex_corrections += exit_overlaps(model, st, s, ws);
  find_candidates(model, s.x, pad, ws);
  double worst = 0.0;
  for (int i = 0; i < model.particle_count(); ++i) {
    if (model.inv_mass[i] == 0.0) continue;
    for (int k = 0; k < ws.candidate_count; ++k)
      worst = std::max(worst, -outside(ws.capsules[ws.candidates[k]], 0.0, s.x[i]));
  }
  report.max_penetration = worst;
}

}  // namespace kinedyn
