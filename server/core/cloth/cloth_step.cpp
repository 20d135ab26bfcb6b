#include "core/cloth/cloth_step.hpp"

#include <algorithm>
#include <cmath>
#include <ctime>

#include "core/cloth/cloth_integrator.hpp"
#include "core/cloth/stretch_constraint.hpp"
#include "core/common/error.hpp"

namespace kinedyn {

namespace {

/// This thread's CPU time, s: stage timings that a busy machine's preemptions do not inflate.
double thread_seconds() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

}  // namespace

namespace {

double particle_omega2(const ClothModel& model, int i) {
  if (model.inv_mass[i] == 0.0) return 0.0;
  int springs = 0;
  for (int k = model.particle_face_start[i]; k < model.particle_face_start[i + 1]; ++k) {
    const int f = model.particle_faces[k];
    for (int e : model.face_edges[f]) {
      const ClothEdge& edge = model.edges[e];
      // Each edge at i is seen from each of its faces: count it once, from face[0].
      if ((edge.v[0] == i || edge.v[1] == i) && edge.face[0] == f) ++springs;
    }
  }
  return springs * model.material.k_elastic * model.inv_mass[i];
}

}  // namespace

double stability_number(const ClothModel& model, const ClothStepSettings& st) {
  double worst = 0.0;
  for (int i = 0; i < model.particle_count(); ++i)
    worst = std::max(worst, particle_omega2(model, i));
  return std::sqrt(worst) * st.frame_dt / st.substeps;
}

void check_stability(const ClothModel& model, const ClothStepSettings& st) {
  const double limit = st.integrator == ClothIntegrator::Euler ? 2.0 : 2.8;
  for (int i = 0; i < model.particle_count(); ++i) {
    const double number = std::sqrt(particle_omega2(model, i)) * st.frame_dt / st.substeps;
    if (number > limit)
      throw Error("cloth '" + model.name + "': particle " + std::to_string(i + 1) + " (mass " +
                  std::to_string(model.mass[i] * 1000.0) + " g) is too light for k_elastic " +
                  std::to_string(model.material.k_elastic) + " N/m with " +
                  std::to_string(st.substeps) + " " + integrator_name(st.integrator) +
                  " substeps per frame (ω h = " + std::to_string(number) + " > " +
                  std::to_string(limit) +
                  "): use more substeps, a smaller k_elastic or a larger areal_density");
  }
}

double cloth_thread_seconds() { return thread_seconds(); }

void step_cloth(const ClothModel& model, const ClothStepSettings& st, const ClothBodyFrame& begin,
                const ClothBodyFrame& end, ClothState& s, ClothWorkspace& ws,
                ClothStepReport* report, bool timed) {
  if (begin.capsules.size() != end.capsules.size() || begin.segments.size() != end.segments.size())
    throw Error("cloth '" + model.name +
                "': the body frames at the frame's start and end differ in size");
  for (const ClothAttachment& a : model.attachments)
    if (a.segment >= static_cast<int>(end.segments.size()))
      throw Error("cloth '" + model.name + "' is pinned to segment " + std::to_string(a.segment) +
                  ", which the body frame does not have");
  ws.reserve_capsules(static_cast<int>(end.capsules.size()));
  if (ws.stretch.max_stretch != st.max_stretch)
    build_stretch_limits(model, st.max_stretch, ws.stretch);

  ClothStepReport local;
  ClothStepReport& r = report ? *report : local;
  r = ClothStepReport{};
  for (size_t k = 0; k < model.attachments.size(); ++k) {
    ws.pin_begin[k] = attachment_target(model.attachments[k], begin);
    ws.pin_end[k] = attachment_target(model.attachments[k], end);
  }
  const double inv_dt = 1.0 / st.frame_dt;
  for (size_t c = 0; c < end.capsules.size(); ++c) {
    ws.capsule_v0[c] = (end.capsules[c].p0 - begin.capsules[c].p0) * inv_dt;
    ws.capsule_v1[c] = (end.capsules[c].p1 - begin.capsules[c].p1) * inv_dt;
  }

  for (int k = 0; k < st.substeps; ++k) {
    const double s0 = static_cast<double>(k) / st.substeps;
    const double s1 = static_cast<double>(k + 1) / st.substeps;
    const double t0 = timed ? thread_seconds() : 0.0;
    integrate_substep(model, st, s0, s1, s, ws);
    r.stretch_corrections +=
        constrain_elongated_edges(model, ws.stretch, st.stretch_iterations, s.x, s.v);
    const double t1 = timed ? thread_seconds() : 0.0;
    if (timed) r.integration_seconds += t1 - t0;

    for (size_t c = 0; c < end.capsules.size(); ++c)
      ws.capsules[c] = lerp_capsule(begin.capsules[c], end.capsules[c], s1);
    CollisionReport cr;
    collide_cloth(model, st, s, ws, cr, st.face_collision_every_substep || k + 1 == st.substeps);
    r.vertex_corrections += cr.vertex_corrections;
    r.face_corrections += cr.face_corrections;
    r.max_penetration = std::max(r.max_penetration, cr.max_penetration);
    if (timed) r.collision_seconds += thread_seconds() - t1;
  }
  s.time += st.frame_dt;
  r.max_stretch = max_edge_stretch(model, s.x);
}

}  // namespace kinedyn
