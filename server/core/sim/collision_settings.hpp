#pragma once
// Settings of the collision stage (2.3.3) and the bounds of external impulses: plain values,
// validated once when set (kinedyn::Error naming the field), never on the per-tick path.
namespace kinedyn {

/// How an impact on a standing figure meets the ground (impulse_tipping.hpp): over the impact's
/// duration the ground carries the figure's weight, which is what lets it hold the moment of a
/// small push; a larger one tips the figure about the support polygon's edge.
struct ImpactSupport {
  bool tipping = true;            // false: the ground holds any impulse (feet rooted)
  double duration = 0.05;         // s, [0, 1]: a punch or a push lasts some 30–100 ms
  double contact_height = 0.005;  // m, [0, 0.1]: sole vertices at or below this touch
  // s, [0, 1e6]: each joint of a figure struck on its trunk (or pushed from outside) resists
  // the impact with −s H_jj Δθ̇_j (prepare_inverse_inertia): braced muscles carry a push on the
  // chest to the whole body.  0 (default): free joints, the chest alone swings back.  Opt-in:
  // with s = 1 a 15 N·s push on the chest moves the pelvis at 0.1 m/s and the balance control
  // does not yet recover from that (test_world's small push falls); see docs/reactions.md.
  double joint_impedance = 0.0;
  // s_chain, [0, 1e6]: a figure striking another's trunk with a limb braces that limb's joints
  // and the trunk's up to the pelvis (Bracing::chain), the muscle tension of a punch or a
  // kick; its legs stay free.  0: the hand alone hits on free joints (≈ 0.35 kg at the fist);
  // 12 (default, session 9): the fist hits with the arm and the trunk behind it (≈ 8–9 kg of
  // effective mass; 7.7 kg at 8, 10.3 kg near-rigid, test_impulse_tipping), which is what
  // lets the punch of 3.6 make the struck figure step or fall at all (docs/reactions.md,
  // "Session 9").  A striker whose body stands still topples under its own braced hit (the
  // contact's impulse comes back to it); data/actions/lunge_punch.json drives its pelvis into
  // the punch.
  double strike_impedance = 12.0;
  void validate() const;
};

struct CollisionSettings {
  // Restitution e: the relative normal velocity after an impact is −e times the one before.
  double restitution = 0.2;         // between figures, [0, 1]
  double ground_restitution = 0.0;  // against the floor, [0, 1]
  // Coulomb friction μ: the tangential impulse of a contact is at most μ × its normal impulse.
  double friction = 0.4;         // between figures, >= 0
  double ground_friction = 0.8;  // against the floor, >= 0
  // Sequential impulses: sweeps over all contacts per step (fixed, so the cost is bounded and
  // the result deterministic).  One contact is solved exactly by the first sweep.
  int iterations = 20;  // [1, 1000]
  // Positional correction: sweeps over the contacts moving whole figures apart.
  int position_passes = 16;  // [1, 1000]
  // Surfaces closer than this count as touching (found, though no impulse acts while they
  // separate), so a contact that was corrected to zero depth is still seen next step.
  double contact_margin = 0.002;  // m, [0, 1]
  // A free figure (fallen, thrown) against the floor (ground_depenetration.hpp, docs/reactions.md
  // "Session 8: fallen figures come to rest").  Its joints resist the floor's impulses as a
  // braced figure's resist a push (ImpactSupport::joint_impedance): its muscles are tracking a
  // posture, so a hand that lands stops the arm and the body behind it, instead of the light
  // hand alone folding back while the trunk falls on.  [0, 1e6]
  double ground_joint_impedance = 1.0;
  ImpactSupport impact;  // impacts between figures on a standing one (impulse_tipping.hpp)

  void validate() const;
};

/// Bounds on an impulse arriving from outside (a punch from the network).
struct ImpulseLimits {
  double max_impulse = 1000.0;      // N·s, largest |impulse| accepted, > 0
  double max_point_distance = 0.5;  // m, largest distance of the point from the segment's
                                    // capsule surface, >= 0

  void validate() const;
};

}  // namespace kinedyn
