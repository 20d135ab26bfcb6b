#pragma once
// Motion blending (dissertation 3.4.2, eqs. 3.2–3.4, Figure 3.3): the target motion that
// overlaps the current motion A, from time `start` on, with the next action B placed by
// `placement`, baked into a clip whose time 0 is B's t2 = 0 (t1 = start + t2).
//
//  * Weights (eqs. 3.3, 3.4): w1 = (fade_end − t1) / fade, w2 = t2 / Tinit2, both clamped to
//    [0, 1], and α = w2 / (w1 + w2) (eq. 3.2's normalisation).  After the current action
//    (AFTER_CURRENT) fade_end is A's end and fade its Tterm; a current action cut short
//    (IMMEDIATE, or already over) fades over B's initial phase: fade_end = start + Tinit2,
//    fade = Tinit2, so that α = t2 / Tinit2.
//  * Joints outside limbs (back, neck) and limbs under angular constraints: θ = (1−α) θ1 + α θ2.
//  * Spatial limbs: the end joint's position blended per coordinate, its orientation by slerp,
//    the swivel angle blended; the limb's angles by analytic IK (3.3.1).
//  * Supporting limbs: the end effector stays where A left it (A's end effector at
//    min(t1, hold_until)) while B keeps the limb supporting; once B moves it, it follows B's
//    trajectory displaced by (held − B's pose at lift-off), the displacement fading out with a
//    smoothstep over the non-supporting interval (at most `release_blend` s) — Figure 3.3
//    (a), (b).  A limb held where B has it anyway thus moves exactly as in B.  The root is blended
//    like a spatial part.
#include "core/kinematics/forward_kinematics.hpp"
#include "core/synth/action.hpp"
#include "core/synth/placement.hpp"

namespace kinedyn::synth {

struct BlendParams {
  double start = 0.0;       // A's time at B's t2 = 0
  double fade_end = 0.0;    // A's time where w1 reaches 0
  double fade = 0.0;        // length of A's fade (Tterm1), s; 0: w1 = 1 until fade_end
  double t_init = 0.0;      // B's initial phase (Tinit2), s; 0: w2 = 1 at once
  double hold_until = 0.0;  // A's time after which held limbs stop following A
  double release_blend = 0.5;
  double frame_time = 1.0 / 30.0;
};

struct BlendWorkspace {
  explicit BlendWorkspace(const Model& model);
  ClipSample a, b;
  BodyState pa, pb, p;
  Kinematics ka, kb, k;
};

/// α of eq. 3.2 at B's time t2.
double blend_weight(const BlendParams& bp, double t2);

/// Bakes the blend of A (a built clip) into B (placed) as `out` (B's frames, constraints and
/// durations; name and source from B).  `out` must not be `a`.
void bake_blend(const Model& model, const Clip& a, const Action& b, const Placement2D& placement,
                const BlendParams& params, BlendWorkspace& ws, Clip& out);
/// The same, built with `build`: no allocation when `out` and `build` have room for B's frames
/// (the synthesizer's target motions, reserve_clip).
void bake_blend(const Model& model, const Clip& a, const Action& b, const Placement2D& placement,
                const BlendParams& params, BlendWorkspace& ws, Clip& out, ClipBuildScratch& build);

}  // namespace kinedyn::synth
