#include "core/synth/synthesizer.hpp"

#include <algorithm>
#include <cmath>

#include "core/common/error.hpp"
#include "core/synth/transition_rules.hpp"

namespace kinedyn::synth {

namespace {

constexpr double kEps = 1e-9;
constexpr double kFrameTime = 1.0 / 30.0;

void push_event(SynthesizerState& s, SynthEventKind kind, std::uint32_t id,
                const std::shared_ptr<const Action>& a, RejectReason reason = RejectReason::None,
                bool interrupted = false) {
  if (s.event_count >= kMaxSynthEvents)
    return;  // more than a tick can produce (see kMaxSynthEvents)
  SynthEvent& e = s.events[s.event_count++];
  e.kind = kind;
  e.id = id;
  e.action = a;
  e.reason = reason;
  e.interrupted = interrupted;
}

SynthDecision reject(RejectReason reason, std::string message) {
  SynthDecision d;
  d.reason = reason;
  d.message = std::move(message);
  return d;
}

/// A rejection of `r`, with the message `describe()` builds only when r.explain asks for one:
/// the tick reports reason codes (static text), and building a message allocates.
template <class Describe>
SynthDecision reject(const SynthRequest& r, RejectReason reason, Describe&& describe) {
  SynthDecision d;
  d.reason = reason;
  if (r.explain) d.message = describe();
  return d;
}

void sample_state(const Clip& c, double t, const Placement2D& p, ClipSample& sample,
                  BodyState& out) {
  sample_clip(c, t, sample);
  placed_state(sample, p, out);
}

/// A placement that keeps generated actions where they were made (the simulation frame).
bool is_generated(const Action& a) { return a.source == "generated"; }

/// The time the first supporting interval of `part` lasts from t = 0 (0: not supporting).
double support_from_start(const Clip& c, ClipPart part) {
  const auto& tl = c.constraints[static_cast<int>(part)];
  double end = 0.0;
  for (const ConstraintInterval& iv : tl) {
    if (iv.kind != Constraint::Supporting || iv.begin > end + kEps) break;
    end = iv.end;
  }
  return end;
}

/// Concatenates the connective action and B (placed) into `out`: B's t = 0 at the connective
/// action's end.
void bake_connection(const Clip& conn, const Action& action, const Placement2D& pl,
                     ClipSample& sample, BodyState& pose, ClipBuildScratch& build, Clip& out) {
  const Clip& b = action.clip;
  const int n = b.dof_count();
  const int fc = conn.frame_count;
  const int fb = std::max(2, static_cast<int>(std::lround(b.t_total / kFrameTime)) + 1);
  const int frames = fc + fb - 1;
  out.name = action.name;
  out.source = action.source;
  out.model = b.model;
  out.dof_names = b.dof_names;
  out.loop = false;
  out.frame_time = kFrameTime;
  out.frame_count = frames;
  out.t_total = (frames - 1) * kFrameTime;
  const double tc = conn.t_total;
  out.t_init = tc + std::min(b.t_init, b.t_total);
  out.t_term = std::min(b.t_term, b.t_total);
  out.import_report.clear();
  out.root_position.resize(frames);
  out.root_orientation.resize(frames);
  if (out.joint_angles.rows() != frames || out.joint_angles.cols() != n)
    out.joint_angles.resize(frames, n);
  for (int f = 0; f < fc; ++f) {
    out.root_position[f] = conn.root_position[f];
    out.root_orientation[f] = conn.root_orientation[f];
    out.joint_angles.row(f) = conn.joint_angles.row(f);
  }
  for (int f = 1; f < fb; ++f) {
    sample_state(b, std::min(f * kFrameTime, b.t_total), pl, sample, pose);
    out.root_position[fc - 1 + f] = pose.root_position;
    out.root_orientation[fc - 1 + f] = pose.root_orientation;
    out.joint_angles.row(fc - 1 + f) = pose.q.transpose();
  }
  for (int p = 0; p < kClipPartCount; ++p) {
    auto& tl = out.constraints[p];
    tl = conn.constraints[p];
    for (const ConstraintInterval& iv : b.constraints[p]) {
      ConstraintInterval s{iv.begin + tc, std::min(iv.end + tc, out.t_total), iv.kind};
      if (!(s.end > s.begin)) continue;
      if (!tl.empty() && tl.back().kind == s.kind)
        tl.back().end = s.end;
      else
        tl.push_back(s);
    }
    if (!tl.empty()) tl.back().end = out.t_total;
  }
  build_clip(out, build);
}

/// The request the next AFTER_CURRENT one follows: the last queued, else the current action.
const Action* planned_last(const SynthesizerState& s) {
  return s.queue_size > 0 ? s.queue[s.queue_size - 1].request.action.get() : s.current.get();
}

SynthDecision check_request_basics(const Model& model, const SynthesizerState& s,
                                   const SynthRequest& r) {
  if (!r.action)
    return reject(r, RejectReason::UnknownAction, [] {
      return std::string("unknown action (ListActions / `kinedyn actions list` lists them)");
    });
  std::string why;
  if (!action_fits(*r.action, model, r.explain ? &why : nullptr))
    return reject(r, RejectReason::SkeletonMismatch,
                  [&] { return why + ": the action was made for another skeleton"; });
  if (!is_finite(r.t_fade))
    return reject(r, RejectReason::InvalidRequest,
                  [] { return std::string("t_fade must be finite"); });
  if (r.t_init >= 0 && (!is_finite(r.t_init) || r.t_init > r.action->clip.t_total + kEps))
    return reject(r, RejectReason::InvalidRequest, [&] {
      return "t_init " + std::to_string(r.t_init) + " s is beyond the action's " +
             std::to_string(r.action->clip.t_total) + " s";
    });
  if (s.falling && !r.reactive)
    return reject(r, RejectReason::Falling, [] {
      return std::string("the character is falling; request again once the fall has ended");
    });
  SynthDecision ok;
  ok.accepted = true;
  return ok;
}

SynthDecision check_rules(const SynthRequest& r, const PartConstraints& end,
                          const std::string& end_name) {
  if (r.reactive) {
    SynthDecision ok;
    ok.accepted = true;
    return ok;
  }
  const PartConstraints start = constraints_at(r.action->clip, 0.0);
  const RuleCheck c = r.transition == Transition::Blend
                          ? check_blend(end, start, end_name, r.action->name, r.explain)
                          : check_connect(end, start, end_name, r.action->name, r.explain);
  if (c.reason != RejectReason::None) return reject(r, c.reason, [&] { return c.message; });
  SynthDecision ok;
  ok.accepted = true;
  return ok;
}

void finish_current(SynthesizerState& s, bool interrupted) {
  if (s.current && !s.current_finished)
    push_event(s, SynthEventKind::Finished, s.current_id, s.current, RejectReason::None,
               interrupted);
  s.current_finished = true;
}

/// Performs a transition into `r` at motion time m: bakes the new target motion into the spare
/// buffer and switches to it (motion time 0 of the new motion is now).
SynthDecision perform(const Model& model, SynthesizerState& s, SynthesizerWorkspace& ws,
                      const SynthRequest& r, std::uint32_t id, double& m, bool immediate,
                      const SynthesizerOptions& o) {
  const Clip& a = target_motion(s);
  Clip& spare = s.motion[1 - s.active];
  const Action& b = *r.action;
  const bool over = m >= a.t_total - kEps || s.current_finished;
  const double t_cut = immediate ? m : a.t_total;
  Placement2D pl;
  if (r.transition == Transition::Blend) {
    if (!is_generated(b)) {
      sample_clip(a, t_cut, ws.sample);
      const Vec3 pa = ws.sample.root_position;
      const double ha = segment_heading(to_mat3(ws.sample.root_orientation));
      sample_clip(b.clip, 0.0, ws.sample);
      pl = placement_onto(ws.sample.root_position,
                          segment_heading(to_mat3(ws.sample.root_orientation)), pa, ha);
    }
    BlendParams bp;
    bp.start = m;
    bp.t_init = r.t_init >= 0 ? r.t_init : b.clip.t_init;
    if (immediate || over) {
      bp.fade = r.t_fade >= 0 ? r.t_fade : bp.t_init;
      bp.fade_end = m + bp.fade;
    } else {
      bp.fade_end = a.t_total;
      bp.fade = std::min(a.t_term, a.t_total);
    }
    bp.hold_until = t_cut;
    bp.release_blend = o.hold_release_blend;
    bp.frame_time = kFrameTime;
    bake_blend(model, a, b, pl, bp, ws.blend, spare, ws.build);
    if (immediate) {
      finish_current(s, true);
      s.previous.reset();
    } else if (!s.current_finished) {
      s.previous = s.current;
      s.previous_id = s.current_id;
      s.previous_end = a.t_total - m;
      s.current_finished = true;  // reported through `previous`
    }
  } else {
    // The connective action starts from the current motion where it is cut; a motion that has
    // been held at its end is at rest.
    sample_state(a, t_cut, Placement2D{}, ws.sample, ws.from);
    if (over && s.current_finished) {
      ws.from.root_linear_velocity = Vec3(0.0);
      ws.from.root_angular_velocity = Vec3(0.0);
      ws.from.qd.setZero();
    }
    ConnectiveInput& in = ws.connective_input;
    in.from = ws.from;
    in.from_constraints = constraints_at(a, t_cut);
    in.to_constraints = constraints_at(b.clip, 0.0);
    in.next = &b.profile;
    in.base_limb = -1;
    in.flying_limb = -1;
    if (!is_generated(b)) {
      // Place B by its base foot: a foot supporting at both ends, the one B keeps supporting
      // longer (its stance foot); B starts with that foot where the current motion has it.
      forward_kinematics(model, ws.from, ws.kin_a);
      sample_clip(b.clip, 0.0, ws.sample);
      placed_state(ws.sample, Placement2D{}, ws.to);
      forward_kinematics(model, ws.to, ws.kin_b);
      int base = -1;
      double best = -1.0;
      for (int leg = 0; leg < 2; ++leg) {
        const int p = leg + 1;
        if (in.from_constraints[p] != Constraint::Supporting ||
            in.to_constraints[p] != Constraint::Supporting)
          continue;
        const double len = support_from_start(b.clip, static_cast<ClipPart>(p));
        if (len > best + kEps) best = len, base = leg;
      }
      if (base >= 0) {
        const int seg = model.limbs[base].segments[2];
        pl = placement_onto(ws.kin_b.origin[seg], segment_heading(ws.kin_b.rotation[seg]),
                            ws.kin_a.origin[seg], segment_heading(ws.kin_a.rotation[seg]));
        in.base_limb = base;
      } else {
        pl = placement_onto(ws.to.root_position, segment_heading(to_mat3(ws.to.root_orientation)),
                            ws.from.root_position,
                            segment_heading(to_mat3(ws.from.root_orientation)));
      }
    }
    sample_state(b.clip, 0.0, pl, ws.sample, in.to);
    ConnectiveOptions co = o.connective;
    co.build = false;  // its frames go into the target motion, built once below
    ws.last_connective =
        generate_connective_action(model, in, co, ws.connective, ws.connective_clip);
    if (!ws.last_connective.ok)
      return reject(r, ws.last_connective.reason, [&] { return ws.last_connective.message; });
    bake_connection(ws.connective_clip, b, pl, ws.sample, ws.to, ws.build, spare);
    finish_current(s, immediate && !over);
    s.previous.reset();
  }
  s.active = 1 - s.active;
  s.current = r.action;
  s.current_id = id;
  s.current_start = r.transition == Transition::Connect ? ws.connective_clip.t_total : 0.0;
  s.placement = pl;
  s.current_finished = false;
  s.transitions += 1;
  m = 0.0;
  push_event(s, SynthEventKind::Started, id, s.current);
  SynthDecision d;
  d.accepted = true;
  d.id = id;
  return d;
}

}  // namespace

const char* synth_event_name(SynthEventKind k) {
  switch (k) {
    case SynthEventKind::Started:
      return "action_started";
    case SynthEventKind::Finished:
      return "action_finished";
    case SynthEventKind::Rejected:
      return "action_rejected";
  }
  return "?";
}

PartConstraints constraints_at(const Clip& clip, double t) {
  PartConstraints c{};
  for (int p = 0; p < kClipPartCount; ++p) c[p] = constraint_at(clip, static_cast<ClipPart>(p), t);
  return c;
}

int synthesizer_frame_bound(double longest_action_s) {
  return static_cast<int>(std::ceil(std::max(longest_action_s, 1.0) * 30.0)) + 1 +
         connective_frame_bound();
}

namespace {
// Constraint intervals per part a target motion holds: the connective action's few and the
// action's own (the shipped actions have at most 5; an upload with more grows the buffer once).
constexpr int kMotionIntervals = 32;
}  // namespace

SynthesizerState::SynthesizerState(const Model& model, double longest_action_s) {
  // Room for the longest action behind the longest connective action: transitions reuse these
  // buffers.
  const int frames = synthesizer_frame_bound(longest_action_s);
  for (Clip& c : motion) {
    reserve_clip(c, frames, model.dof_count(), kMotionIntervals);
    // The strings a transition copies in: names are at most 64 characters (world/command_checks),
    // the DOF names the model's.
    c.name.reserve(64);
    c.model.reserve(std::max<size_t>(64, model.name.size()));
    c.dof_names.resize(model.dof_count());
    for (int d = 0; d < model.dof_count(); ++d) c.dof_names[d] = model.dofs[d].name;
  }
}

SynthesizerWorkspace::SynthesizerWorkspace(const Model& model, double longest_action_s)
    : blend(model),
      connective(model),
      sample(),
      from(BodyState::standing(model)),
      to(BodyState::standing(model)),
      kin_a(model),
      kin_b(model),
      build(synthesizer_frame_bound(longest_action_s)),
      generated(model, connective_frame_bound()) {
  sample.q = sample.qd = sample.qdd = Eigen::VectorXd::Zero(model.dof_count());
  connective_input.from = from;
  connective_input.to = to;
  reserve_clip(connective_clip, connective_frame_bound(), model.dof_count(), 4);
  connective_clip.model.reserve(model.name.size());
  connective_clip.dof_names.resize(model.dof_count());
  for (int d = 0; d < model.dof_count(); ++d) connective_clip.dof_names[d] = model.dofs[d].name;
}

void clear_events(SynthesizerState& s) {
  for (int i = 0; i < s.event_count; ++i) s.events[i].action.reset();
  s.event_count = 0;
}

void start_synthesizer(const Model& model, SynthesizerState& s, SynthesizerWorkspace&,
                       std::shared_ptr<const Action> first, double& motion_time,
                       const SynthesizerOptions&) {
  if (!first) throw Error("start_synthesizer: no action");
  std::string why;
  if (!action_fits(*first, model, &why)) throw Error(why);
  s.motion[s.active] = first->clip;
  s.current = std::move(first);
  s.current_id = s.next_id++;
  s.current_start = 0.0;
  s.placement = Placement2D{};
  s.current_finished = false;
  s.previous.reset();
  s.queue_size = 0;
  motion_time = 0.0;
  push_event(s, SynthEventKind::Started, s.current_id, s.current);
}

SynthDecision request_action(const Model& model, SynthesizerState& s, SynthesizerWorkspace& ws,
                             const SynthRequest& r, double& m, const SynthesizerOptions& o) {
  SynthDecision d = check_request_basics(model, s, r);
  if (!d.accepted) return d;
  if (!is_finite(m))
    return reject(r, RejectReason::InvalidRequest,
                  [] { return std::string("motion time is NaN or Inf"); });
  if (!s.current) {
    start_synthesizer(model, s, ws, r.action, m, o);
    d.id = s.current_id;
    return d;
  }
  if (r.clear_queue) {
    for (int i = 0; i < s.queue_size; ++i) {
      push_event(s, SynthEventKind::Rejected, s.queue[i].id, s.queue[i].request.action,
                 RejectReason::Superseded);
      s.queue[i].request.action.reset();
    }
    s.queue_size = 0;
  }
  const Clip& a = target_motion(s);
  if (r.timing == Timing::Immediate) {
    const double t = std::min(m, a.t_total);
    d = check_rules(r, constraints_at(a, t), s.current->name);
    if (!d.accepted) return d;
    return perform(model, s, ws, r, s.next_id++, m, true, o);
  }
  const int capacity = std::clamp(o.queue_capacity, 1, kMaxQueue);
  if (s.queue_size >= capacity)
    return reject(r, RejectReason::QueueFull, [&] {
      return std::to_string(s.queue_size) + " requests already wait for the current action";
    });
  const Action* last = planned_last(s);
  const PartConstraints end = s.queue_size > 0 ? constraints_at(last->clip, last->clip.t_total)
                                               : constraints_at(a, a.t_total);
  d = check_rules(r, end, last->name);
  if (!d.accepted) return d;
  // When it starts (an estimate for connections, whose duration is known only then).
  double starts = std::max(0.0, a.t_total - m);
  for (int i = 0; i < s.queue_size; ++i) {
    const SynthRequest& q = s.queue[i].request;
    starts += q.action->clip.t_total;
    if (q.transition == Transition::Blend)
      starts -= i == 0 ? a.t_term : s.queue[i - 1].request.action->clip.t_term;
  }
  if (r.transition == Transition::Blend) starts -= s.queue_size > 0 ? last->clip.t_term : a.t_term;
  QueuedRequest& q = s.queue[s.queue_size++];
  q.request = r;
  q.id = s.next_id++;
  d.id = q.id;
  d.starts_in = std::max(0.0, starts);
  return d;
}

void synthesizer_step(const Model& model, SynthesizerState& s, SynthesizerWorkspace& ws, double& m,
                      const SynthesizerOptions& o) {
  if (!s.current) return;
  while (s.queue_size > 0) {
    const Clip& a = target_motion(s);
    const QueuedRequest& head = s.queue[0];
    const bool blend = head.request.transition == Transition::Blend;
    const double due = blend ? a.t_total - std::min(a.t_term, a.t_total) : a.t_total;
    // An action that has ended is held (its clock may have stopped short of its end, see
    // SynthesizerOptions::hold_horizon): whatever comes next is due at once.
    if (!s.current_finished && m + kEps < due) break;
    const SynthRequest r = head.request;
    const std::uint32_t id = head.id;
    for (int i = 1; i < s.queue_size; ++i) s.queue[i - 1] = s.queue[i];
    s.queue[--s.queue_size].request.action.reset();
    // Judged again: a reaction may have changed the motion since it was queued.
    SynthDecision d = check_request_basics(model, s, r);
    if (d.accepted) d = check_rules(r, constraints_at(a, a.t_total), s.current->name);
    if (d.accepted) d = perform(model, s, ws, r, id, m, false, o);
    if (d.accepted) break;
    push_event(s, SynthEventKind::Rejected, id, r.action, d.reason);
  }
  if (s.previous && m + kEps >= s.previous_end) {
    push_event(s, SynthEventKind::Finished, s.previous_id, s.previous);
    s.previous.reset();
  }
  if (!s.current_finished && m + kEps >= motion_clock_limit(s, o)) finish_current(s, false);
}

double motion_clock_limit(const SynthesizerState& s, const SynthesizerOptions& o) {
  const double end = target_motion(s).t_total;
  return s.queue_size > 0 ? end : std::max(0.0, end - std::max(0.0, o.hold_horizon));
}

void current_initial_posture(const Model&, const SynthesizerState& s, SynthesizerWorkspace& ws,
                             BodyState& out) {
  if (!s.current) throw Error("current_initial_posture: the synthesizer has not started");
  sample_state(s.current->clip, 0.0, s.placement, ws.sample, out);
}

SynthDecision request_recovery(const Model& model, SynthesizerState& s, SynthesizerWorkspace& ws,
                               const BodyState& current, double& m, const SynthesizerOptions& o) {
  if (!s.current)
    return reject(RejectReason::InvalidRequest, "recovery: the synthesizer has not started");
  if (current.q.size() != model.dof_count() || current.qd.size() != model.dof_count())
    return reject(RejectReason::InvalidRequest,
                  "recovery: the posture does not have the model's DOF count");
  const Clip& a = target_motion(s);
  ConnectiveInput& in = ws.connective_input;
  in.from = current;
  in.from_constraints = constraints_at(a, std::min(m, a.t_total));
  current_initial_posture(model, s, ws, in.to);
  in.to.root_linear_velocity = Vec3(0.0);
  in.to.root_angular_velocity = Vec3(0.0);
  in.to.qd.setZero();
  in.to_constraints = constraints_at(s.current->clip, 0.0);
  in.next = &s.current->profile;
  in.base_limb = -1;
  in.flying_limb = -1;
  ConnectiveOptions co = o.connective;
  co.build = true;  // wrapped in an Action below
  // Generated into a slot of the character's own (generated_actions.hpp): nothing allocates,
  // and nothing of it stays behind once the recovery has been played.
  std::shared_ptr<Action> slot = ws.generated.acquire();
  ws.last_connective = generate_connective_action(model, in, co, ws.connective, slot->clip);
  if (!ws.last_connective.ok) return reject(ws.last_connective.reason, ws.last_connective.message);
  slot->clip.name = "recovery";
  remake_action(*slot, "generated", model, ws.generated.scratch());
  std::shared_ptr<const Action> recovery = std::move(slot);
  finish_current(s, true);
  s.previous.reset();
  s.motion[1 - s.active] = recovery->clip;
  s.active = 1 - s.active;
  s.current = std::move(recovery);
  s.current_id = s.next_id++;
  s.current_start = 0.0;
  s.placement = Placement2D{};
  s.current_finished = false;
  s.transitions += 1;
  m = 0.0;
  push_event(s, SynthEventKind::Started, s.current_id, s.current);
  SynthDecision d;
  d.accepted = true;
  d.id = s.current_id;
  return d;
}

}  // namespace kinedyn::synth
