#include "core/cloth/cloth_workspace.hpp"

namespace kinedyn {

ClothWorkspace::ClothWorkspace(const ClothModel& model, int capsule_count) {
  const size_t n = model.particle_count();
  for (auto* v : {&x0, &v0, &xt, &vt, &acc, &sum_dx, &sum_dv, &force}) v->assign(n, Vec3(0.0));
  vertex_active.assign(n, 1);
  stretch.edges.reserve(model.edges.size());  // rebuilt in place, without allocating
  face_cross.assign(model.face_count(), FaceCross{});
  pin_begin.assign(model.attachments.size(), Vec3(0.0));
  pin_end.assign(model.attachments.size(), Vec3(0.0));
  reserve_capsules(capsule_count);
}

void ClothWorkspace::reserve_capsules(int capsule_count) {
  const size_t c = static_cast<size_t>(capsule_count);
  if (capsules.size() == c) return;
  capsules.assign(c, BodyCapsule{});
  capsule_v0.assign(c, Vec3(0.0));
  capsule_v1.assign(c, Vec3(0.0));
  candidates.assign(c, -1);
  candidate_lo.assign(c, Vec3(0.0));
  candidate_hi.assign(c, Vec3(0.0));
  candidate_count = 0;
}

}  // namespace kinedyn
