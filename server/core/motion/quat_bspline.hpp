#pragma once
// A C2 unit-quaternion curve through given orientations: the cumulative cubic B-spline on
// SO(3) (Kim, Kim & Shin, "A general construction scheme for unit quaternion curves with
// simple high order derivatives", SIGGRAPH 1995), with control points found so that the
// curve passes through every frame.  On knot interval i, with u ∈ [0, 1],
//   q(u) = c_{i−1} · exp(B̃1(u) ω_i) · exp(B̃2(u) ω_{i+1}) · exp(B̃3(u) ω_{i+2}),
//   ω_k = log(c_{k−1}⁻¹ c_k),  B̃1 = (5 + 3u − 3u² + u³)/6, B̃2 = (1 + 3u + 3u² − 2u³)/6,
//   B̃3 = u³/6.
// Angular velocity and acceleration follow exactly from the product rule, one factor at a
// time (body frame): ω_j = A_jᵀ ω_{j−1} + B̃j' ω, α_j = A_jᵀ α_{j−1} + B̃j'' ω + B̃j' ω_j × ω.
#include <vector>

#include "core/math/types.hpp"

namespace kinedyn {

/// Control points (frames.size() + 2, the outer two mirrored so the curve has zero angular
/// acceleration at its ends, as a natural spline) and increments (increment[k] =
/// log(control[k−1]⁻¹ control[k]), increment[0] = 0) of the curve through `frames`
/// (hemisphere-continuous, at least 2).  Iterates to an interpolation error below 1e-12 rad.
void quat_bspline_controls(const std::vector<Quat>& frames, std::vector<Quat>& control,
                           std::vector<Vec3>& increment);
/// The same with the per-frame error in `error` (scratch): no allocation when the three have
/// room (frames.size() + 2 controls and increments, frames.size() errors).
void quat_bspline_controls(const std::vector<Quat>& frames, std::vector<Quat>& control,
                           std::vector<Vec3>& increment, std::vector<Vec3>& error);

/// The curve on interval i at u ∈ [0, 1] with knot spacing dt: orientation, world angular
/// velocity and acceleration.
void quat_bspline_evaluate(const Quat* control, const Vec3* increment, int interval, double u,
                           double dt, Quat& q, Vec3& angular_velocity, Vec3& angular_acceleration);

}  // namespace kinedyn
