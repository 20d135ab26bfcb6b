#pragma once
// A clip sample as the generalized state of a figure: the tracking target, the first state of
// a run, the terminal posture of a reaction all start from a sampled clip.
#include "core/model/state.hpp"
#include "core/motion/clip.hpp"

namespace kinedyn {

/// Copies the sample's root and joint coordinates (positions and rates) into `b`.  Allocates
/// nothing when b's q and q̇ already have the sample's size.
void assign_state(const ClipSample& s, BodyState& b);

}  // namespace kinedyn
