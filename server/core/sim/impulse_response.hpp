#pragma once
// An impulse on one figure from outside (a punch or a push arriving from the network, 2.3.3
// external input): the velocities change at once, Δv = M⁻¹ Jᵀ p, through the figure's inverse
// inertia — floating when unsupported, held at the supporting feet when supported
// (collision_inverse_inertia.hpp), the same operator as the collision response.
//
// Bad input is an error naming the field and the reason (kinedyn::Error), checked before the
// state is touched: a segment that does not exist, a NaN or Inf in the point or the impulse, an
// impulse beyond ImpulseLimits::max_impulse, a point farther than max_point_distance from the
// segment's capsule.  A large valid impulse gives large but finite velocities.
#include <array>
#include <string>

#include "core/sim/collision_inverse_inertia.hpp"
#include "core/sim/collision_settings.hpp"

namespace kinedyn {

struct ImpulseResult {
  Vec3 point_velocity_change{0.0};  // of the material point hit, world
  std::array<SupportImpulse, SupportingSegments::kMax> ground{};  // what the ground supplied
  int ground_count = 0;
};

/// Applies `impulse` (N·s, world) at world point `point` of `segment` to the state's root and
/// joint velocities.  `loads` (may be null) are the figure's carried loads; `joint_impedance`
/// as prepare_inverse_inertia's.  Needs no FK: the
/// workspace computes it for the state.
ImpulseResult apply_impulse(const Model& model, BodyState& state, const BodyLoads* loads,
                            int segment, const Vec3& point, const Vec3& impulse,
                            const SupportingSegments& support, const ImpulseLimits& limits,
                            InverseInertia& ws, double joint_impedance = 0.0);

/// The index of a segment by name; kinedyn::Error naming it when the model has none.
int segment_index_or_throw(const Model& model, const std::string& name);

}  // namespace kinedyn
