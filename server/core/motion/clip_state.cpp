#include "core/motion/clip_state.hpp"

namespace kinedyn {

void assign_state(const ClipSample& s, BodyState& b) {
  b.root_position = s.root_position;
  b.root_orientation = s.root_orientation;
  b.root_linear_velocity = s.root_linear_velocity;
  b.root_angular_velocity = s.root_angular_velocity;
  b.q = s.q;
  b.qd = s.qd;
}

}  // namespace kinedyn
