#pragma once
// The per-character step of a tick (DESIGN.md, data flow of one tick, step 2): the seam through
// which the synthesizer (3.4), tracking and dynamic control (2.4, 2.5), the simulator (2.3.3)
// and the reaction generator (3.5) move a character.  In order:
//
//  1. hand loads: inputs.hand_load → sim.loads (a point mass at each palm), when they change;
//  2. impulses: each through the figure's inverse inertia (apply_external_impulse, DESIGN.md
//     "an impulse changes velocities at once"), after the supporting anchors are brought up to
//     date as clip_run does, so a push on a standing figure is taken by its feet;
//  3. forces: a force F acting during this tick is applied as the impulse F·Δt, Δt its share
//     of the tick (dt, or what is left of its duration).  Why not sim.loads.forces: while the
//     figure is supported the simulator does not integrate external forces into the motion (the
//     pelvis follows the controller's commanded acceleration, the ground takes the rest; the
//     dynamics only judge it), so a force there would shift the ZMP but never push.  As
//     impulses, a force changes the momentum by ∫F dt through H⁻¹Jᵀ in every regime, exactly
//     as a sequence of short pushes, and the controller reacts on the next step.  (sim.loads.
//     forces holds only the persisting contacts' reaction forces, which the collision stage
//     has already applied as impulses: World::add_reaction_forces, 2.3.3);
//  4. the synthesizer (3.4, character_synth.hpp): this tick's action requests in arrival order,
//     due transitions; then simulate_step along its target motion (tracking, dynamic control,
//     simulator regimes) from sim.motion_time, the synthesizer's clock.  A character without a
//     synthesizer tracks its clip.  The clock stops kHoldHorizon before the motion's end when
//     nothing is queued (synth::motion_clock_limit): from there the target is the final
//     posture (for every coordinate moving monotonically to it), at a fixed horizon.  Letting
//     the clock run to the end instead would shrink the Ferguson curve's horizon T (eq. 2.6) to
//     one step, whose gains (6/T², 4/T) are not stable under Euler integration: a standing
//     figure with any residual error would blow up.  clip_finished() says when it has stopped;
//     then the reaction generator (3.5, character_reactions.hpp), which may hand the
//     synthesizer a protective step, a fall or a recovery, and the synthesizer's snapshot for
//     request threads;
//  5. events (a FALL when the support is lost), the world state (sim.body placed), its forward
//     kinematics and the frame pose.
//
// Runs in parallel across characters: it touches only `character`, and allocates nothing.
#include "core/world/character.hpp"

namespace kinedyn::world {

/// The time before a clip's end at which its clock stops (the final posture is then tracked
/// with this horizon: gains 6/T² = 24 s⁻², 4/T = 8 s⁻¹; shorter horizons track stiffer and
/// tip over from smaller pushes, 2 s one the figure drifts under small pushes).
inline constexpr double kHoldHorizon = 0.5;

/// Whether the character's current action (its clip without a synthesizer) has played to its
/// held end.
bool clip_finished(const Character& character);

struct StepContext {
  double dt = 1.0 / 30.0;                          // s, the world's fixed step
  Tick tick = 0;                                   // the tick being computed
  const SimulationSettings* simulation = nullptr;  // settings.dt == dt
  bool rest_idle_characters = true;                // WorldSettings::rest_idle_characters
};

void step_character(const StepContext& ctx, Character& character);

/// Fills character.pose from character.state (root orientation, joint rotations) and
/// character.kinematics, its forward kinematics (computed just before).
void compute_frame_pose(Character& character);

/// Re-derives the world state's kinematics and pose and the clip-frame state after
/// character.state was changed outside the step (the collision stage).
void sync_from_world_state(Character& character);

}  // namespace kinedyn::world
