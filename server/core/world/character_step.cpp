#include "core/world/character_step.hpp"

#include <algorithm>
#include <array>

#include "core/common/error.hpp"
#include "core/dynamics/mass_matrix_rotation.hpp"

namespace kinedyn::world {

namespace {

// A force whose remaining time is below this has acted for its whole duration (durations are
// multiples of dt up to rounding).
constexpr double kTimeEpsilon = 1e-9;
// Where a held load sits in the hand's frame: at the palm (as the squat experiment of 2.6).
const Vec3 kPalm(0.0, -0.08, 0.0);

/// The motion the simulator tracks: the synthesizer's target motion (3.4), else the clip.
const Clip& tracked(const Character& c) { return c.synth ? synth_target(c) : *c.clip; }

void emit(const StepContext& ctx, Character& c, CharacterEvent e) {
  e.character = c.id;
  e.tick = ctx.tick;
  c.events.push_back(e);
}

void update_hand_loads(Character& c) {
  if (c.inputs.hand_load == c.applied_hand_load) return;
  const Model& m = *c.model;
  c.sim.loads.clear_loads(m);
  static constexpr const char* kHandSegment[kHandCount] = {"r_hand", "l_hand"};
  for (int h = 0; h < kHandCount; ++h) {
    const double mass = c.inputs.hand_load[h];
    if (!(mass > 0.0)) continue;
    const int seg = m.find_segment(kHandSegment[h]);
    if (seg >= 0) c.sim.loads.add_load(m, Load{seg, mass, kPalm});
  }
  c.applied_hand_load = c.inputs.hand_load;
}

/// An impulse (N·s, world) at a point of a segment (segment frame): the world's vectors are
/// turned into the clip's frame, where the character is simulated.
void push(Character& c, int segment, const Vec3& point, const Vec3& world_impulse) {
  const Model& m = *c.model;
  SimulationWorkspace& ws = c.ws;
  try {
    forward_kinematics(m, c.sim.body, ws.kin);
    if (!c.sim.fell) update_anchors(m, tracked(c), c.sim.motion_time, ws.kin, c.sim.tracking);
    apply_external_impulse(m, c.sim, segment, world_point(ws.kin, segment, point),
                           c.placement.vector_to_local(world_impulse), ws);
  } catch (const Error&) {
    ++c.rejected_inputs;  // checked at the request boundary; counted if it ever happens
  }
}

void apply_impulses(Character& c) {
  for (const AppliedImpulse& p : c.inputs.impulses) {
    c.record.impulses += 1;
    c.record.impulse_sum += p.impulse;
    push(c, p.segment, p.point, p.impulse);
  }
  c.inputs.impulses.clear();
}

void apply_forces(const StepContext& ctx, Character& c) {
  auto& forces = c.inputs.forces;
  size_t kept = 0;
  for (size_t i = 0; i < forces.size(); ++i) {
    AppliedForce& f = forces[i];
    const double acting = f.remaining < ctx.dt ? f.remaining : ctx.dt;
    c.record.force_impulse_sum += f.force * acting;
    push(c, f.segment, f.point, f.force * acting);
    f.remaining -= acting;
    if (f.remaining > kTimeEpsilon) {
      forces[kept++] = f;
      continue;
    }
    CharacterEvent e;
    e.kind = EventKind::ForceEnded;
    e.segment = f.segment;
    e.point = f.point;
    e.vector = f.force;
    e.value = f.duration;
    emit(ctx, c, e);
  }
  forces.resize(kept);
}

void place(Character& c) {
  state_to_world(c.placement, c.sim.body, c.state);
  forward_kinematics(*c.model, c.state, c.kinematics);
  compute_frame_pose(c);
}

/// The synthesizer (3.4): this tick's requests in arrival order, due transitions, events.  Its
/// clock is the simulation's (sim.motion_time, in its target motion).
void step_synth(const StepContext& ctx, Character& c) {
  constexpr int kMaxRequests =
      16;  // per character and tick; more are rejected by the synthesizer's queue
  std::array<SynthRequestInput, kMaxRequests> in;
  int n = 0;
  for (const ActionRequest& r : c.inputs.action_requests) {
    if (n == kMaxRequests) break;
    in[n].action = r.resolved;
    in[n].transition =
        r.transition == Transition::Connect ? synth::Transition::Connect : synth::Transition::Blend;
    in[n].timing =
        r.timing == Timing::Immediate ? synth::Timing::Immediate : synth::Timing::AfterCurrent;
    ++n;
  }
  step_character_synth(*c.model, *c.synth, in.data(), n, c.sim.motion_time, c.id, ctx.tick,
                       c.events);
  for (int i = 0; i < n; ++i) in[i].action.reset();
}

}  // namespace

void compute_frame_pose(Character& c) {
  const Model& m = *c.model;
  c.pose.rotation[0] = c.state.root_orientation;
  for (int i = 1; i < m.segment_count(); ++i)
    c.pose.rotation[i] = to_quat(joint_rotation(m, i, c.kinematics));  // of c.state
}

void sync_from_world_state(Character& c) {
  state_to_local(c.placement, c.state, c.sim.body);
  forward_kinematics(*c.model, c.state, c.kinematics);
  compute_frame_pose(c);
}

namespace {
double hold_time(const Clip& clip) {
  return clip.t_total > kHoldHorizon ? clip.t_total - kHoldHorizon : 0.0;
}
}  // namespace

bool clip_finished(const Character& c) {
  if (c.synth) return c.synth->state.current_finished;
  return c.sim.motion_time >= hold_time(*c.clip);
}

void step_character(const StepContext& ctx, Character& c) {
  // A character at rest is a fixed point of this step: stepping it would change nothing.
  c.collision_mass_matrix = false;
  if (ctx.rest_idle_characters && rests_through_step(c)) return;
  update_hand_loads(c);
  apply_impulses(c);
  apply_forces(ctx, c);
  c.record.action_requests += c.inputs.action_requests.size();
  if (c.synth) {
    const size_t before = c.events.size();
    step_synth(ctx, c);
    // Standing again after a stand-up (CharacterSimulation::lying): over with the next action.
    for (size_t i = before; i < c.events.size() && c.sim.lying && !c.sim.fell; ++i)
      if (c.events[i].kind == EventKind::ActionStarted) c.sim.lying = false;
  }
  c.inputs.action_requests.clear();

  const bool fell_before = c.sim.fell;
  simulate_step(*c.model, tracked(c), *ctx.simulation, c.sim, c.ws);
  if (c.synth) {
    // The target motion's clock stops where it holds its final posture (motion_clock_limit:
    // kSynthHoldHorizon before its end with nothing queued, for the reason of kHoldHorizon).
    c.sim.motion_time =
        std::min(c.sim.motion_time, synth::motion_clock_limit(c.synth->state, c.synth->options));
    // The reaction generator (3.5) after dynamic control and the simulator; a reaction it
    // starts changes the target motion from the next step on.
    if (c.reactions)
      step_character_reactions(*c.model, c.prepared.get(), ctx.dt, c.sim, c.ws, *c.synth,
                               *c.reactions, c.id, ctx.tick, c.events);
    c.motion_time = c.sim.motion_time;
    publish_synth_snapshot(*c.synth, c.motion_time, ctx.tick, c.record.action_requests);
  } else {
    c.sim.motion_time = std::min(c.sim.motion_time, hold_time(*c.clip));
  }
  if (c.sim.fell && !fell_before && !c.fall_reported) {
    CharacterEvent e;
    e.kind = EventKind::Fall;
    e.vector = c.placement.vector_to_world(c.sim.tip_axis);
    e.value = c.sim.tip_angle;
    emit(ctx, c, e);
    c.fall_reported = true;
  }
  if (!c.sim.fell) c.fall_reported = false;  // up again: a later loss of support is a new fall
  place(c);
  // A free body's H for the collision stage (its inverse inertia against the floor and other
  // figures) is the simulator's of the state it ended in, turned into the world: computed once
  // per tick, not twice.  The workspace is free until the next step's impulses.
  if (c.ws.final_mass_matrix) {
    rotate_mass_matrix(c.ws.dynamic.dyn.H, to_mat3(c.placement.rotation),
                       c.ws.inverse_inertia.dynamics.H);
    c.collision_mass_matrix = true;
  }
  if (ctx.rest_idle_characters) judge_step_for_rest(c);
}

}  // namespace kinedyn::world
