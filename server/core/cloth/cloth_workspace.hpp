#pragma once
// Scratch memory for stepping one garment, sized once (ozz-style: the per-tick path does not
// allocate).  Capsule buffers are sized by the first body frame the garment meets.
#include <vector>

#include "core/cloth/cloth_model.hpp"
#include "core/cloth/stretch_constraint.hpp"

namespace kinedyn {

struct ClothWorkspace {
  explicit ClothWorkspace(const ClothModel& model, int capsule_count = 0);
  void reserve_capsules(int capsule_count);

  // The frame's inputs, resolved once per frame.
  std::vector<Vec3> pin_begin, pin_end;          // attachment targets at the frame's two ends
  std::vector<BodyCapsule> capsules;             // at the current substep's end
  std::vector<Vec3> capsule_v0, capsule_v1;      // endpoint velocities over the frame
  std::vector<int> candidates;                   // capsules near the cloth (broad phase)
  std::vector<Vec3> candidate_lo, candidate_hi;  // their boxes, grown by the contact reach
  int candidate_count = 0;
  // Per particle: whether the next vertex pass must look at it (cloth_collision.cpp).
  std::vector<unsigned char> vertex_active;

  StretchLimits stretch;  // the Provot constraint's edges, built for the step's max_stretch

  // Integrator stages (RK4 uses all of them, Euler only acc).
  std::vector<Vec3> x0, v0, xt, vt, acc, sum_dx, sum_dv;
  std::vector<Vec3> force;
  // Per face, what the air drag and the bending of its edges share (one record per face:
  // the bending of an edge reads both of its faces').
  struct FaceCross {
    Vec3 cross{0.0};          // (x1 - x0) × (x2 - x0), twice the area normal
    double length = 0.0;      // |cross|
    double inv_length = 0.0;  // 1 / |cross|
    Vec3 scaled{0.0};         // cross / |cross|² (Bridson's N / |N|²)
  };
  std::vector<FaceCross> face_cross;
};

}  // namespace kinedyn
