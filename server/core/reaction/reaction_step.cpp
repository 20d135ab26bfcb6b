#include "core/reaction/reaction_step.hpp"

#include <cmath>

#include "core/math/rotation.hpp"
#include "core/motion/clip_state.hpp"

namespace kinedyn {

const char* reaction_event_name(ReactionEventKind k) {
  switch (k) {
    case ReactionEventKind::Started:
      return "reaction_started";
    case ReactionEventKind::Fell:
      return "fell";
    case ReactionEventKind::Recovered:
      return "recovered";
    case ReactionEventKind::Rejected:
      return "reaction_rejected";
  }
  return "unknown";
}

ReactionWorkspace::ReactionWorkspace(const Model& model)
    : connective(model),
      upper_body(BodyState::standing(model)),
      terminal(BodyState::standing(model)),
      kin(model) {
  const int n = model.dof_count();
  sample.q = Eigen::VectorXd::Zero(n);
  sample.qd = Eigen::VectorXd::Zero(n);
  sample.qdd = Eigen::VectorXd::Zero(n);
  input.from = BodyState::standing(model);
  input.to = BodyState::standing(model);
}

namespace {

void emit(ReactionOutput& out, ReactionEventKind kind, ReactionKind reaction, const char* detail,
          synth::RejectReason reason = synth::RejectReason::None, int choice = -1) {
  if (out.event_count >= static_cast<int>(out.events.size())) return;
  out.events[out.event_count++] = ReactionEvent{kind, reaction, detail, reason, choice};
}

/// IMMEDIATE `action` as a reaction: blended, or connected if the blend rules refuse.
synth::SynthDecision request_reactive(const Model& model, const ReactionCharacter& c,
                                      std::shared_ptr<const synth::Action> action, double t_init,
                                      bool clear_queue, const synth::SynthesizerOptions& o,
                                      double t_fade = -1.0) {
  synth::SynthRequest r;
  r.action = std::move(action);
  r.transition = synth::Transition::Blend;
  r.timing = synth::Timing::Immediate;
  r.t_init = t_init;
  r.t_fade = t_fade;
  r.reactive = true;
  r.clear_queue = clear_queue;
  synth::SynthDecision d = request_action(model, *c.synth, *c.synth_ws, r, c.sim->motion_time, o);
  if (d.accepted) return d;
  r.transition = synth::Transition::Connect;
  r.t_init = -1.0;
  r.t_fade = -1.0;
  r.clear_queue = false;
  const synth::SynthDecision connect =
      request_action(model, *c.synth, *c.synth_ws, r, c.sim->motion_time, o);
  return connect.accepted ? connect : d;
}

/// Eq. 3.7 moves the root horizontally at its height, which straight legs cannot span once
/// the feet are apart: the terminal root is lowered (never raised) until each hip is within
/// kReach of its foot's target, so that the legs can reach (the dissertation's figures bend
/// their knees in the step).
constexpr double kReach = 0.97;  // of the leg's length (thigh + shank), a slightly bent knee

void lower_to_reach(const Model& model, const Quat& root_orientation, const ReactionDecision& d,
                    const Vec3& base, Vec3& root, const std::array<double, 2>& ankle_height) {
  for (int leg = 0; leg < 2; ++leg) {
    const Limb& limb = model.limbs[leg];
    const double length = glm::length(model.segments[limb.segments[1]].joint_offset) +
                          glm::length(model.segments[limb.segments[2]].joint_offset);
    const Vec3 hip =
        root + to_mat3(root_orientation) * model.segments[limb.segments[0]].joint_offset;
    const bool flying = (leg == 0) == (d.flying == Foot::Right);
    const Vec3 foot = flying ? d.step.flying_foot : base;
    const double h = std::hypot(hip.x - foot.x, hip.z - foot.z), reach = kReach * length;
    if (h >= reach) continue;  // unreachable at any height: the generator says so
    const double top = ankle_height[leg] + std::sqrt(reach * reach - h * h);
    root.y = std::min(root.y, root.y - (hip.y - top));
  }
}

/// 3.5.1: the step action from the current posture to the terminal posture of eqs. 3.7–3.8.
synth::SynthDecision start_protective_step(const Model& model, const ReactionSettings& settings,
                                           const ReactionDecision& d, const ReactionCharacter& c,
                                           const synth::SynthesizerOptions& o) {
  ReactionWorkspace& ws = *c.ws;
  const Clip& target = synth::target_motion(*c.synth);
  sample_clip(target, target.t_total, ws.sample);  // the current action's terminal posture
  assign_state(ws.sample, ws.upper_body);
  const LimbId flying = d.flying == Foot::Right ? LimbId::RightLeg : LimbId::LeftLeg;
  const LimbId base = d.flying == Foot::Right ? LimbId::LeftLeg : LimbId::RightLeg;
  const double heading = std::atan2(d.step.facing.x, d.step.facing.z);
  const Quat root_orientation = to_quat(axis_rotation(Axis::Y, heading));
  const LimbAnchor& base_anchor = c.sim->tracking.anchors[static_cast<int>(base)];
  Vec3 root = d.step.root;
  lower_to_reach(model, root_orientation, d, base_anchor.position, root,
                 ws.connective.ankle_height);
  if (!synth::step_terminal_posture(model, c.sim->body, ws.upper_body, flying, root,
                                    root_orientation, d.step.flying_foot, heading, ws.connective,
                                    ws.terminal)) {
    synth::SynthDecision no;
    no.reason = synth::RejectReason::Unreachable;
    no.message = "protective step: a leg cannot reach its terminal position";
    return no;
  }
  synth::ConnectiveInput& in = ws.input;
  const double cut = std::min(c.sim->motion_time, target.t_total);
  in.from = c.sim->body;
  // The step starts from the figure's posture (3.5.1: "based on the current ... posture") with
  // the current action's velocities (3.4.3, eq. 3.5: the terminal velocity of the current
  // action), not the pushed body's: the velocity a push has just given the pelvis (0.8 m/s at
  // 10 N·s) is what the step answers (eq. 3.7), and a root trajectory that set off with it ran
  // the target behind the heels.
  sample_clip(target, cut, ws.sample);
  in.from.root_linear_velocity = ws.sample.root_linear_velocity;
  in.from.root_angular_velocity = ws.sample.root_angular_velocity;
  in.from.qd = ws.sample.qd;
  in.from_constraints = synth::constraints_at(target, cut);
  in.to = ws.terminal;
  in.to_constraints = {Constraint::Spatial, Constraint::Supporting, Constraint::Supporting,
                       Constraint::Angular, Constraint::Angular};
  in.next = nullptr;
  in.base_limb = static_cast<int>(base);
  in.flying_limb = static_cast<int>(flying);
  synth::ConnectiveOptions co = o.connective;
  co.zmp_excursion = settings.step_zmp_excursion;
  co.settle = settings.step_settle;
  // Generated into one of the character's slots (synth/generated_actions.hpp): no allocation.
  std::shared_ptr<synth::Action> slot = c.synth_ws->generated.acquire();
  ws.last_step = synth::generate_connective_action(model, in, co, ws.connective, slot->clip);
  if (!ws.last_step.ok) {
    synth::SynthDecision no;
    no.reason = ws.last_step.reason;
    no.message = ws.last_step.message;
    return no;
  }
  slot->clip.name = "protective_step";
  synth::remake_action(*slot, "generated", model, c.synth_ws->generated.scratch());
  std::shared_ptr<const synth::Action> step = std::move(slot);
  // BLEND with Tinit up to the landing (3.5.1); the cut action fades out over its own terminal
  // phase (eq. 3.3, SynthRequest::t_fade), so that the step's weight shift, not a mixture with
  // the cut action's root, carries the figure when the flying foot lifts.
  const double t_fade =
      target.t_term > 0 ? std::min(target.t_term, ws.last_step.landing_time) : -1.0;
  return request_reactive(model, c, std::move(step), ws.last_step.landing_time, false, o, t_fade);
}

/// The running reaction's action is over: it is not the current one any more, or it finished.
bool action_over(const ReactionCharacter& c) {
  return c.synth->current_id != c.progress->action_id || c.synth->current_finished;
}

// The rest timeout is for a figure twitching on the floor, not one still flying: a figure whose
// pelvis moves faster than this is not lying however long ago it fell (an impulse storm flung
// figures at 50 m/s for seconds, and their stand-up started in the air; docs/RELIABILITY.md).
constexpr double kRestTimeoutSpeed = 2.0;  // m/s

/// A fallen figure at rest: its root and joints hardly move (or it has lain long enough).
/// Judged on the velocities its step started from (CharacterSimulation::start_*: what the
/// floor's contacts left), not those it ended with: a free-flight step ends with gravity's
/// g·dt = 0.33 m/s on the whole body, over rest_speed, so a lying figure was never at rest
/// before rest_timeout.
bool at_rest(const ReactionSettings& s, const CharacterSimulation& sim, double down_time) {
  const BodyState& b = sim.body;
  if (down_time >= s.rest_timeout && glm::length(b.root_linear_velocity) < kRestTimeoutSpeed)
    return true;
  return glm::length(sim.start_linear_velocity) < s.rest_speed &&
         glm::length(sim.start_angular_velocity) < s.rest_rate &&
         sim.start_max_joint_rate < s.rest_joint_rate;
}

/// The midpoint of the feet's segment origins (world) in kinematics `k`.
Vec3 feet_midpoint(const Model& model, const Kinematics& k) {
  const int r = model.limbs[static_cast<int>(LimbId::RightLeg)].segments[2];
  const int l = model.limbs[static_cast<int>(LimbId::LeftLeg)].segments[2];
  return 0.5 * (k.origin[r] + k.origin[l]);
}

/// Moves the synthesizer's held target motion horizontally (yaw about +Y, then a translation)
/// so that the blend places `stand_up` (3.4.2: its first root onto the target's root at the
/// cut, by x, z and heading) with its feet where the figure's feet are and its heading the
/// figure's: the figure has slid, rolled or been thrown away from where its fall was planned,
/// and a stand-up "keeps the feet where they are".  Allocation-free except for the clip's
/// rebuild, in place with the synthesizer's scratch.
void move_target_for_stand_up(const Model& model, synth::SynthesizerState& s,
                              synth::SynthesizerWorkspace& synth_ws, const synth::Action& stand_up,
                              const BodyState& figure, ReactionWorkspace& ws) {
  Clip& c = s.motion[s.active];
  if (c.frame_count <= 0) return;
  forward_kinematics(model, figure, ws.kin);
  const Vec3 feet = feet_midpoint(model, ws.kin);
  const double heading = synth::segment_heading(to_mat3(figure.root_orientation));
  sample_clip(stand_up.clip, 0.0, ws.sample);
  assign_state(ws.sample, ws.terminal);
  forward_kinematics(model, ws.terminal, ws.kin);
  const Vec3 b_root = ws.terminal.root_position;
  const double b_heading = synth::segment_heading(to_mat3(ws.terminal.root_orientation));
  synth::Placement2D b;  // the stand-up's placement: its feet onto the figure's
  b.yaw = heading - b_heading;
  const Vec3 moved_feet = b.rotation() * feet_midpoint(model, ws.kin);
  b.offset = Vec3(feet.x - moved_feet.x, 0.0, feet.z - moved_feet.z);
  const Vec3 root_at_cut = b.apply(b_root);
  const Vec3 end = c.root_position.back();
  const double end_heading = synth::segment_heading(to_mat3(c.root_orientation.back()));
  const synth::Placement2D p = synth::placement_onto(end, end_heading, root_at_cut, heading);
  for (int i = 0; i < c.frame_count; ++i) {
    c.root_position[i] = p.apply(c.root_position[i]);
    c.root_orientation[i] = p.apply(c.root_orientation[i]);
  }
  build_clip(c, synth_ws.build);
  s.placement.offset = p.apply(s.placement.offset);
  s.placement.yaw += p.yaw;
}

void follow(const Model& model, const ReactionSettings& settings, const PreparedReactions* prepared,
            const synth::SynthesizerOptions& o, double dt, const ReactionCharacter& c,
            ReactionOutput& out) {
  ReactionState& st = *c.state;
  ReactionProgress& p = *c.progress;
  if (st.active == ReactionKind::None || p.action_id == 0) return;
  const ReactionKind kind = st.active;
  if (kind == ReactionKind::Fall && p.fall_phase == FallPhase::Down) {
    p.down_time += dt;
    if (!at_rest(settings, *c.sim, p.down_time)) return;
    // At rest: the prepared stand-up of the side the figure lies on (its pelvis' front up: on
    // its back).
    const Vec3 front = to_mat3(c.sim->body.root_orientation) * Vec3(0.0, 0.0, 1.0);
    const FallDirection side = front.y >= 0.0 ? FallDirection::Backward : FallDirection::Forward;
    const std::shared_ptr<const synth::Action>& stand_up = prepared->stand_up(side);
    move_target_for_stand_up(model, *c.synth, *c.synth_ws, *stand_up, c.sim->body, *c.ws);
    const synth::SynthDecision d = request_reactive(model, c, stand_up, -1.0, false, o);
    if (d.accepted) {
      p.action_id = d.id;
      p.fall = side;
      p.fall_phase = FallPhase::StandingUp;
      c.sim->lying = true;
      return;
    }
    emit(out, ReactionEventKind::Rejected, kind, "stand_up", d.reason);
  } else {
    if (!action_over(c)) return;
    if (kind == ReactionKind::Fall && p.fall_phase == FallPhase::Falling) {
      // Down (3.5.2): the figure lies as the simulator left it (a free body on the ground)
      // until it has come to rest; then the stand-up (above).
      emit(out, ReactionEventKind::Fell, kind, fall_direction_name(p.fall),
           synth::RejectReason::None, static_cast<int>(p.fall));
      if (prepared && prepared->stand_up_from_back && prepared->stand_up_from_front) {
        p.fall_phase = FallPhase::Down;
        p.down_time = 0.0;
        return;
      }
      emit(out, ReactionEventKind::Rejected, kind, "stand_up", synth::RejectReason::UnknownAction);
    } else {
      // Recovered: the reaction's action has ended (a stand-up ends on the feet).
      if (kind == ReactionKind::Fall) c.sim->fell = false;  // on its feet (lying: see the sim)
      emit(out, ReactionEventKind::Recovered, kind, "");
    }
  }
  c.synth->falling = false;
  p = ReactionProgress{};
  finish_reaction(st);
}

}  // namespace

void reaction_step(const Model& model, const ReactionSettings& settings,
                   const PreparedReactions* prepared, const synth::SynthesizerOptions& o, double dt,
                   const ReactionCharacter& c, ReactionOutput& out) {
  out.event_count = 0;
  follow(model, settings, prepared, o, dt, c, out);
  ReactionDecision& d = out.decision;
  d = check_reactions(model, settings, *c.sim, *c.sim_ws, dt, *c.state);
  if (d.kind == ReactionKind::None) return;
  ReactionProgress& p = *c.progress;
  synth::SynthDecision sd;
  const char* detail = "";
  int choice = -1;
  if (!c.synth->current) {
    sd.reason = synth::RejectReason::InvalidRequest;
    sd.message = "the synthesizer has not started";
  } else if (d.kind == ReactionKind::ProtectiveStep) {
    detail = foot_name(d.flying);
    choice = static_cast<int>(d.flying);
    sd = start_protective_step(model, settings, d, c, o);
  } else if (d.kind == ReactionKind::Fall) {
    detail = fall_direction_name(d.fall);
    choice = static_cast<int>(d.fall);
    p.fall = d.fall;
    p.fall_phase = FallPhase::Falling;
    c.synth->falling = true;
    if (prepared) {
      const auto& action =
          d.fall == FallDirection::Backward ? prepared->fall_backward : prepared->fall_forward;
      sd = request_reactive(model, c, action, -1.0, true, o);
    } else {
      sd.reason = synth::RejectReason::UnknownAction;
    }
  } else {
    detail = d.recovery_dof >= 0 ? model.dofs[d.recovery_dof].name.c_str() : "";
    choice = d.recovery_dof;
    sd = synth::request_recovery(model, *c.synth, *c.synth_ws, c.sim->body, c.sim->motion_time, o);
  }
  if (sd.accepted) {
    p.action_id = sd.id;
    emit(out, ReactionEventKind::Started, d.kind, detail, synth::RejectReason::None, choice);
    return;
  }
  // Refused (no prepared action, or the synthesizer's rules): the character goes on with what
  // it was doing and the simulator moves it; the check may decide again later.
  emit(out, ReactionEventKind::Rejected, d.kind, detail, sd.reason, choice);
  c.synth->falling = false;
  p = ReactionProgress{};
  finish_reaction(*c.state);
}

}  // namespace kinedyn
