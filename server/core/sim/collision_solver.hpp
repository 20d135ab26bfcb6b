#pragma once
// The impulse response at a set of simultaneous contacts (2.3.3: "when two figures collide, an
// impact force is imparted on each and their velocities change.  The velocity changes are
// computed by solving the linear equation").
//
// At one contact between figures A and B (B may be the ground) with unit normal n (from B to
// A), the relative velocity of the two material points at the contact point is
//     u = J_A v_A − J_B v_B
// (J the point Jacobians, point_jacobian.hpp).  An impulse P on A (−P on B) changes the
// generalized velocities by Δv_A = K_A P, Δv_B = −K_B P with K = M⁻¹ Jᵀ (each figure's inverse
// inertia, floating or supported: collision_inverse_inertia.hpp), so
//     Δu = W P,   W = J_A K_A + J_B K_B   (3 × 3, the contact's inverse effective mass).
// Frictionless, P = λ n and restitution e asks for nᵀu⁺ = −e nᵀu⁻ while closing, so
//     λ = −(1 + e) nᵀu⁻ / (nᵀ W n),   λ >= 0.
// Momentum: the root-linear rows of Jᵀ are the identity, so a floating figure's linear momentum
// changes by exactly P and the pair's total is unchanged.
//
// Several contacts at once (a figure against another at two places, a figure lying on the
// floor): sequential impulses (projected Gauss–Seidel on the accumulated impulses), a fixed
// number of sweeps in the contacts' order.  Per contact per sweep, with u recomputed from the
// current velocities and b = −e min(nᵀu⁻, 0) the normal velocity asked for (u⁻ from before the
// response):
//   frictionless: λ ← max(0, λ + (b − nᵀu) / (nᵀWn))  (the first sweep on a lone contact is the
//                 closed form above);
//   with friction, the contact's whole 3-vector at once (normal and tangential impulses are
//   coupled through W, so solving them one after the other converges slowly):
//     stick: P' = P + W⁻¹ (b n − u), accepted when it is inside the Coulomb cone
//            (nᵀP' >= 0, |P'_t| <= μ nᵀP');
//     slide: otherwise P' = λ (n + μ d), d the direction of the stick solution's tangential
//            part, λ >= 0 from the normal row nᵀ(u + W (P' − P)) = b: on the cone's edge,
//            against the sliding.
//   So a lone contact is solved by the first sweep, sticking or sliding.
// Each change is applied at once to the figures' velocities.  A contact along which neither
// body can move (nᵀWn ≈ 0: a supporting foot's capsule, held by the support constraint) takes
// no impulse.
#include <Eigen/Core>
#include <span>

#include "core/sim/collision_contact.hpp"
#include "core/sim/collision_settings.hpp"

namespace kinedyn {

/// The per-contact data of the solver, built by the caller from the figures' inverse inertias
/// (the pipeline does it: collision_pipeline.hpp).  Buffers keep their size between uses.
struct ContactRow {
  int velocity_a = -1;  // index of A's generalized velocity in the velocity list
  int velocity_b = -1;  // B's, or -1 for the ground (an immovable body)
  Eigen::Matrix<double, Eigen::Dynamic, 3> Jt_a, K_a;  // Jᵀ and M⁻¹ Jᵀ, (6 + n_A) × 3
  Eigen::Matrix<double, Eigen::Dynamic, 3> Jt_b, K_b;
  double restitution = 0.0;
  double friction = 0.0;

  // Set by solve_contacts.
  Eigen::Matrix3d W = Eigen::Matrix3d::Zero();
  Eigen::Vector3d n{0.0, 0.0, 0.0};
  double w_normal = 0.0;
  Eigen::Matrix3d W_inverse = Eigen::Matrix3d::Zero();
  bool block = false;                      // W invertible: the 3-vector solve with friction
  double target = 0.0;                     // b, the normal velocity asked for
  Eigen::Vector3d impulse{0.0, 0.0, 0.0};  // accumulated P on A
  bool active = false;
  double lift = 0.0;  // position impulse of ground_depenetration (ground_depenetration.hpp)
};

/// Runs the sweeps; writes each contact's normal_velocity (before), normal_impulse and impulse,
/// and changes `velocities` (the generalized velocities of the figures, layout of
/// generalized_coordinates.hpp).  rows[i] belongs to contacts[i].
void solve_contacts(std::span<Contact> contacts, std::span<ContactRow> rows,
                    std::span<Eigen::VectorXd> velocities, int iterations);

/// The same sweeps over the contacts `order` lists (indices into contacts and rows, in that
/// order) only.  For a set of contacts that shares no figure with the others (an island: a
/// figure lying on the floor, two figures in contact with each other), the sequence of
/// operations on its impulses and velocities is the one solve_contacts performs on them, so the
/// results are bitwise the same, and islands may be solved concurrently.  A sweep that changes
/// no impulse leaves the set exactly as it found it, so every later sweep would too: the sweeps
/// stop there (also in solve_contacts).
void solve_contact_set(std::span<Contact> contacts, std::span<ContactRow> rows,
                       std::span<Eigen::VectorXd> velocities, int iterations,
                       std::span<const int> order);

}  // namespace kinedyn
