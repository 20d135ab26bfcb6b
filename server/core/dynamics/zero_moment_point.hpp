#pragma once
// The zero moment point (dissertation eqs. 2.11–2.12, ref. [37]) and its derivatives with
// respect to each generalized acceleration through the augmented body (eqs. 2.13–2.14,
// Figure 2.5).
//
// The ground (y = 0) has to supply the force F = Σ m_i (c̈_i − g) and the moment T(P) about a
// ground point P; the ZMP is the P where T's horizontal components vanish.  With the segments
// as point masses at their centres of mass this is exactly eqs. 2.11–2.12:
//   ZMPx = (Σ m x (ÿ − g) − Σ m y ẍ) / Σ m (ÿ − g),  ZMPz likewise with z.
// (With g = −9.81 the denominators are Σ m (ÿ + 9.81).)  Two generalisations, both reducing to
// 2.11–2.12: external forces are subtracted (the ground supplies only what they do not), and
// ZmpModel::RigidBody adds each segment's I α + ω × I ω to T.
//
// Derivatives.  F and T are affine in the accelerations: a unit acceleration of coordinate k
// moves k's augmented body (the subtree below the joint) with the unit twist of k, so
// ∂F/∂a_k = L_k and ∂T(Q)/∂a_k = K_k(Q), that body's linear and angular momentum for the unit
// rate (composite_inertia.hpp).  Then, with D = F_y and ZMP relative to Q,
//   ∂ZMPx/∂a_k = (∂T_z − ZMPx ∂F_y) / D,   ∂ZMPz/∂a_k = (−∂T_x − ZMPz ∂F_y) / D.
// For a joint with axis r, augmented-body mass M, centre of mass p, l = p − o_joint, and
// a = r × l (the body's acceleration per unit θ̈), this is
//   ∂ZMPx/∂θ̈ = M {(p_x − ZMPx) a_y − p_y a_x} / D + (J r)_z / D
//   ∂ZMPz/∂θ̈ = M {(p_z − ZMPz) a_y − p_y a_z} / D − (J r)_x / D
// whose first terms are eqs. 2.13–2.14 (the augmented body as a point mass M at p).  J is the
// augmented body's own second moment about p (point masses: Σ m (|d|² I − d dᵀ); rigid: plus
// the central inertias).  2.13–2.14 drop it; keeping it makes the derivative exact, which the
// finite-difference test checks, and costs nothing extra.
#include "core/dynamics/body_loads.hpp"
#include "core/dynamics/dynamics_workspace.hpp"

namespace kinedyn {

enum class ZmpModel {
  PointMass,  // eqs. 2.11–2.12: segments as point masses (the dissertation)
  RigidBody,  // plus each segment's rotational inertia: the full rigid-body dynamics
};

struct Zmp {
  /// False when the ground would have to pull (F_y <= 0: free fall, thrown, lifted): the ZMP is
  /// then undefined and `point` is the reference point, not a NaN.
  bool valid = false;
  glm::dvec2 point{0.0};  // (x, z) on the ground y = 0
  Vec3 force{0.0};        // F, world: the force the ground has to supply
  Vec3 reference{0.0};    // Q: the ground point below the pelvis origin
  Vec3 moment{0.0};       // T(Q): the moment the ground has to supply about Q
};

/// ZMP of the given state and accelerations; runs the three FK passes into ws.kin.
Zmp zero_moment_point(const Model& model, const BodyState& state, const BodyAcceleration& acc,
                      const BodyLoads* loads, ZmpModel zmp_model, DynamicsWorkspace& ws);

/// The same from what inverse_dynamics left in ws (ws.kin, ws.com, ws.inertia), without FK.
Zmp zmp_from_kinematics(const Model& model, const BodyLoads* loads, ZmpModel zmp_model,
                        const DynamicsWorkspace& ws);

/// ZMP and ∂ZMP/∂a_k for all 6 + n generalized accelerations into ws.zmp_jacobian (row 0: x,
/// row 1: z).  Runs FK, the composite inertias and the coordinates' momenta.  Zero Jacobian
/// when the ZMP is not valid.
Zmp zmp_derivatives(const Model& model, const BodyState& state, const BodyAcceleration& acc,
                    const BodyLoads* loads, ZmpModel zmp_model, DynamicsWorkspace& ws);

/// zmp_derivatives' second half, for a valid `z` of the state whose composite inertias ws holds
/// (composite_inertias after the FK passes, as zero_moment_point and evaluate_balance without
/// its Jacobian leave them): the coordinates' momenta, then ws.zmp_jacobian.  The same
/// arithmetic as zmp_derivatives: a caller that needs the Jacobian only sometimes (dynamic
/// control, which returns early for a comfortable and balanced figure) computes it only then.
void zmp_jacobian_of(const Model& model, const Zmp& z, ZmpModel zmp_model, DynamicsWorkspace& ws);

/// The moment the ground has to supply about a point p: T(p) = T(Q) − (p − Q) × F.  Its
/// horizontal components vanish at the ZMP; at the MMP they are what tips the figure (2.3.3).
inline Vec3 support_moment(const Zmp& z, const Vec3& p) {
  return z.moment - glm::cross(p - z.reference, z.force);
}

}  // namespace kinedyn
