#pragma once
// What the cloth sees of a body at one instant (4.4.4): its collision capsules in world
// coordinates and the world pose of every segment (attachments follow segments).  The cloth
// step takes two of these, the body at the start and at the end of the frame, so that cloth
// depends on no controller: any code that can pose a body can drive a garment.
#include <vector>

#include "core/math/types.hpp"

namespace kinedyn {

struct Model;
struct Kinematics;

/// A capsule of the body in world coordinates: the segment p0–p1 swept by a sphere of `radius`
/// (named apart from the collision stage's WorldCapsule, collision_shapes.hpp, which has no
/// segment).
struct BodyCapsule {
  Vec3 p0{0.0}, p1{0.0};
  double radius = 0.0;
  int segment = -1;  // the body segment it belongs to (-1: not a body part; always collided)
};

/// A segment frame in the world: x_world = origin + rotation * x_local.
struct SegmentPose {
  Mat3 rotation{1.0};
  Vec3 origin{0.0};
};

struct ClothBodyFrame {
  std::vector<BodyCapsule> capsules;  // every shape the cloth collides with
  std::vector<SegmentPose> segments;  // indexed by the body model's segment index
};

/// Fills `out` from forward kinematics (positions pass): one capsule per segment that has one
/// (radius > 0), every segment's pose.  Allocates only when `out` does not yet have the sizes.
void capture_body_frame(const Model& model, const Kinematics& kin, ClothBodyFrame& out);

/// The body standing at rest (BodyState::standing): the reference pose garments are
/// modelled in.  Allocates; for building cloth models, not for the per-tick path.
ClothBodyFrame standing_body_frame(const Model& model);

/// The capsule a fraction `s` of the way from `a` to `b` (substeps within a frame).
inline BodyCapsule lerp_capsule(const BodyCapsule& a, const BodyCapsule& b, double s) {
  return {a.p0 + (b.p0 - a.p0) * s, a.p1 + (b.p1 - a.p1) * s, a.radius + (b.radius - a.radius) * s,
          b.segment};
}

}  // namespace kinedyn
