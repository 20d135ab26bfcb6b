#pragma once
// A garment torn out of shape is put back on its body.  Explicit cloth (4.4, three Euler
// substeps a frame, two Provot passes) follows a body only as fast as its edges can pass the
// motion on; a figure flung at tens of m/s and spun at 100 rad/s by an impulse storm leaves its
// skirt behind, edges stretched tenfold, and such a mesh diverges (6e136 m in the long storm,
// docs/RELIABILITY.md).  No human motion comes near: a figure shoved over by 300 N·s stretches its
// skirt to 2.0× at most (tests/cpp/test_impulse_storm.cpp).  Past kTornStretch the garment is
// draped again at rest on the body's current pose, as when it was put on (make_cloth_state), in
// place.
#include "core/world/character.hpp"

namespace kinedyn::world {

/// Edge length over rest length past which a garment counts as torn.
inline constexpr double kTornStretch = 3.0;

/// If the garment's last frame ended with an edge past kTornStretch (or not finite), drapes it
/// at rest on `body` (the frame's body) and returns true; cloth.last_step still reports the
/// torn frame.  Allocates nothing.
bool recover_torn_garment(Garment& garment, const ClothBodyFrame& body);

}  // namespace kinedyn::world
