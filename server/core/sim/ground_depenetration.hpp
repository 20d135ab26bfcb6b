#pragma once
// Taking a free figure out of the floor through its own inverse inertia (2.3.3, collision
// response), instead of lifting the whole figure.
//
// A fallen figure's deepest ground contact is often a limb its muscles drive into the floor (a
// forearm 3–4 cm deep every tick while it lies, the fall's final posture having the hands on the
// ground where the body does not lie).  Translating the whole figure up by that depth
// (collision_position_correction.hpp) is work nobody does: it raised the body's potential
// energy by ~25 J a tick, which the next step turned into a 3 cm drop of the whole body, the
// contacts into rolling — the figure never came to rest (docs/reactions.md, session 8).
//
// Instead the penetration is removed as the contact impulses remove closing velocity, but on
// positions (a "split impulse"): position impulses Λ_k >= 0 along the floor's normal at the
// ground contacts, through the same M⁻¹Jᵀ of the figure (collision_solver.hpp), so that every
// contact's normal displacement  nᵀ J Δx  reaches its depth,
//     Δx = Σ_k K_k n Λ_k,   nᵀ J_k Δx >= depth_k,   Λ_k >= 0,
// by projected Gauss–Seidel sweeps (a contact within the margin, depth < 0, may sink by its
// gap).  The generalized displacement Δx moves the root and the joints (a light forearm is
// turned out of the floor by its elbow and shoulder, the heavy trunk hardly moves); velocities
// are not changed, so the correction adds no kinetic energy, and the potential energy it adds
// is that of the body the floor actually carries.  Linearized: the translation of the
// positional correction that follows takes what is left (millimetres).
#include <Eigen/Core>
#include <span>

#include "core/model/model.hpp"
#include "core/model/state.hpp"
#include "core/sim/collision_contact.hpp"
#include "core/sim/collision_solver.hpp"

namespace kinedyn {

/// The generalized displacement Δx (6 + n, generalized_coordinates layout: root linear, root
/// angular (world), joints) that takes `figure` out of the floor at its ground contacts
/// `indices` (into contacts and rows: those with figure_b == kGround and figure_a == figure,
/// their rows prepared by the contact solver for this figure's side a).  `iterations` sweeps.
/// Returns false (dx zero) when no contact is deep.  No allocation (dx has the figure's size).
/// Joints are held within their limits and within 0.3 rad of where they are (projected sweeps).
bool ground_depenetration(const Model& model, const BodyState& state,
                          std::span<const Contact> contacts, std::span<ContactRow> rows,
                          std::span<const int> indices, int figure, int iterations,
                          Eigen::VectorXd& dx);

/// Moves the state by Δx: the root's origin and orientation (a world rotation vector about
/// the origin, as integrate_euler turns it) and the joint angles, held to the joints' limits.
void displace_state(const Model& model, const Eigen::VectorXd& dx, BodyState& state);

}  // namespace kinedyn
