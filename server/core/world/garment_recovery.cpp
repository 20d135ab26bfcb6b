#include "core/world/garment_recovery.hpp"

#include <algorithm>
#include <cmath>

namespace kinedyn::world {

bool recover_torn_garment(Garment& garment, const ClothBodyFrame& body) {
  ClothSimulation& cloth = *garment.cloth;
  const double stretch = cloth.last_step.max_stretch;
  if (stretch <= kTornStretch && std::isfinite(stretch)) return false;
  // make_cloth_state, into the vectors the garment has (same sizes: no allocation).
  const ClothModel& m = *cloth.model;
  ClothState& s = cloth.state;
  std::copy(m.rest_positions.begin(), m.rest_positions.end(), s.x.begin());
  if (m.carrier_segment >= 0) {
    const SegmentPose& ref = m.carrier_reference;
    const SegmentPose& now = body.segments[m.carrier_segment];
    const Mat3 r = now.rotation * glm::transpose(ref.rotation);
    for (Vec3& p : s.x) p = now.origin + r * (p - ref.origin);
  }
  for (const ClothAttachment& a : m.attachments) s.x[a.particle] = attachment_target(a, body);
  std::fill(s.v.begin(), s.v.end(), Vec3(0.0));
  std::fill(s.in_contact.begin(), s.in_contact.end(), 0);
  std::fill(s.contact_normal.begin(), s.contact_normal.end(), Vec3(0.0));
  std::fill(s.contact_velocity.begin(), s.contact_velocity.end(), Vec3(0.0));
  resmooth_cloth(cloth);
  return true;
}

}  // namespace kinedyn::world
