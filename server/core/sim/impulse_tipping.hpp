#pragma once
// An impulse the ground cannot hold (2.3.3, Figure 2.3 read for an impact).
//
// The impulse response of a supported figure holds its supporting feet still
// (collision_inverse_inertia.hpp): the ground is taken to supply whatever impulse Λ that needs,
// moment included.  A real ground pushes but does not pull, so its impulse acts at a point of
// the support polygon, the impulse's centre of pressure.  A push on the chest asks the ground
// for a moment about the heels that only a pull at the toes could give: the figure must then
// tip about the polygon's edge, as the simulator tips it when the ZMP leaves the polygon.
//
// Over an impact of duration τ the ground also carries the figure's weight, W = m g τ, at the
// static ZMP (the ground projection of the centre of mass); that is what lets a standing
// figure take a small push without rocking.  With Λ the held response's ground impulse:
//
//  1. c, the centre of pressure of Λ plus W: the ground point about which their horizontal
//     moment vanishes (the ZMP formula applied to impulses).  Inside the polygon: the ground
//     holds the impulse, nothing changes.
//  2. Outside: the figure tips about q, the polygon's point nearest c, about the horizontal
//     axis e ⟂ (c − q) that turns it towards c.  Its velocity change is a rigid rotation
//     ω T (T: the generalized velocity of a unit rotation about (q, e), joints still) plus the
//     held response to what is left of the impulse, Δu = M_c⁻¹ (f − ω H T).  The ground can
//     then supply about the edge only what the weight gives, B = W · dist(static ZMP, edge):
//         m_e(Λ(f) − ω Λ(H T)) = −B   ⇒   ω = (m_e(Λ(f)) + B) / m_e(Λ(H T)),
//     m_e the ground impulse's moment about the edge line (Λ is linear in its argument).
//
// The caller has applied Δv = M_c⁻¹ f already; tip_from_impulse adds −ω M_c⁻¹ H T to the
// state's velocities (they are then relative to the tipping figure) and returns the rotation,
// which the simulator carries on as its tipping regime (character_simulation.hpp).
#include "core/sim/collision_inverse_inertia.hpp"
#include "core/sim/collision_settings.hpp"

namespace kinedyn {

struct TippingImpulse {
  bool tips = false;
  Vec3 pivot{0.0};    // ground point of the polygon (y = 0), world
  Vec3 axis{0.0};     // unit, horizontal, world
  double rate = 0.0;  // rad/s about axis, > 0
};

/// `ws` prepared for `state` with its supporting segments (prepare_inverse_inertia), `f` the
/// generalized impulse the figure has received (already applied through M_c⁻¹).  Decides
/// whether the ground can hold it; if not, corrects the state's velocities and returns the
/// tipping rotation.  Allocates nothing; uses ws.generalized_impulse and ws.velocity_change
/// as scratch (f must not be one of them).
TippingImpulse tip_from_impulse(const Model& model, BodyState& state, const BodyLoads* loads,
                                const Eigen::Ref<const Eigen::VectorXd>& f,
                                const ImpactSupport& options, InverseInertia& ws);

}  // namespace kinedyn
