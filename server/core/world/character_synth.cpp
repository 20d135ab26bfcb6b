#include "core/world/character_synth.hpp"

#include <algorithm>
#include <cmath>

#include "core/synth/transition_rules.hpp"

namespace kinedyn::world {

namespace {

void push(std::vector<CharacterEvent>& events, EventKind kind, CharacterId id, Tick tick,
          const std::shared_ptr<const synth::Action>& action, synth::RejectReason reason,
          double value) {
  CharacterEvent e;
  e.kind = kind;
  e.character = id;
  e.tick = tick;
  e.action = action;
  e.detail = synth::reason_code(reason);
  e.value = value;
  events.push_back(std::move(e));
}

}  // namespace

CharacterSynth::CharacterSynth(const Model& model, std::shared_ptr<const synth::Action> first,
                               double longest)
    : state(model, longest), ws(model, longest) {
  options.hold_horizon = kSynthHoldHorizon;
  double m = 0.0;
  synth::start_synthesizer(model, state, ws, std::move(first), m, options);
}

ActionPrediction predict_action_request(const SynthSnapshot& s, const Model& model,
                                        const synth::Action& action, synth::Transition transition,
                                        synth::Timing timing, Tick next_tick, double dt) {
  using synth::RejectReason;
  ActionPrediction p;
  auto fail = [&](RejectReason r, const std::string& message) {
    p.reason = std::string(synth::reason_code(r)) + ": " + message;
    return p;
  };
  std::string why;
  if (!synth::action_fits(action, model, &why))
    return fail(RejectReason::SkeletonMismatch, why + ": the action was made for another skeleton");
  if (s.falling)
    return fail(RejectReason::Falling,
                "the character is falling; request again once the fall has ended");
  if (!s.current)
    return fail(RejectReason::InvalidRequest, "the character's synthesizer has not started");
  const bool now = timing == synth::Timing::Immediate;
  if (!now && s.queue_size >= s.queue_capacity)
    return fail(RejectReason::QueueFull,
                std::to_string(s.queue_size) + " requests already wait for the current action");
  const synth::PartConstraints start = synth::constraints_at(action.clip, 0.0);
  const synth::PartConstraints& end = now ? s.now : s.planned_end;
  const std::string& end_name = now ? s.current->name : s.planned_last->name;
  const synth::RuleCheck c = transition == synth::Transition::Blend
                                 ? synth::check_blend(end, start, end_name, action.name)
                                 : synth::check_connect(end, start, end_name, action.name);
  if (c.reason != RejectReason::None) return fail(c.reason, c.message);
  p.accepted = true;
  if (now) {
    p.start_tick = next_tick;
  } else {
    // A blend starts where the last planned action's terminal phase begins, a connection where
    // it ends (its connective action first).  The snapshot's times are after its own tick.
    double in =
        s.until_planned_end - (transition == synth::Transition::Blend ? s.planned_term : 0.0);
    in -= (next_tick > s.tick ? static_cast<double>(next_tick - s.tick - 1) : 0.0) * dt;
    p.start_tick = next_tick + (in > 0 ? static_cast<Tick>(std::ceil(in / dt - 1e-9)) : 0);
  }
  return p;
}

void step_character_synth(const Model& model, CharacterSynth& cs, const SynthRequestInput* requests,
                          int count, double& motion_time, CharacterId id, Tick tick,
                          std::vector<CharacterEvent>& events) {
  synth::SynthesizerState& s = cs.state;
  synth::clear_events(s);
  for (int i = 0; i < count; ++i) {
    synth::SynthRequest r;
    r.action = requests[i].action;
    r.transition = requests[i].transition;
    r.timing = requests[i].timing;
    r.explain = false;  // the event carries the reason code; no message (it would allocate)
    const synth::SynthDecision d =
        synth::request_action(model, s, cs.ws, r, motion_time, cs.options);
    if (!d.accepted) push(events, EventKind::ActionRejected, id, tick, r.action, d.reason, i);
  }
  synth::synthesizer_step(model, s, cs.ws, motion_time, cs.options);
  append_synth_events(cs, id, tick, events);
}

void append_synth_events(CharacterSynth& cs, CharacterId id, Tick tick,
                         std::vector<CharacterEvent>& events) {
  synth::SynthesizerState& s = cs.state;
  for (int i = 0; i < s.event_count; ++i) {
    const synth::SynthEvent& e = s.events[i];
    const EventKind kind = e.kind == synth::SynthEventKind::Started    ? EventKind::ActionStarted
                           : e.kind == synth::SynthEventKind::Finished ? EventKind::ActionEnded
                                                                       : EventKind::ActionRejected;
    push(events, kind, id, tick, e.action, e.reason, e.interrupted ? 1.0 : 0.0);
  }
  synth::clear_events(s);
}

void publish_synth_snapshot(CharacterSynth& cs, double motion_time, Tick tick,
                            std::uint64_t requests_applied) {
  const synth::SynthesizerState& s = cs.state;
  SynthSnapshot snap;
  snap.current = s.current;
  const Clip& c = synth::target_motion(s);
  const double m = std::min(motion_time, c.t_total);
  snap.now = synth::constraints_at(c, m);
  snap.queue_size = s.queue_size;
  snap.queue_capacity = std::clamp(cs.options.queue_capacity, 1, synth::kMaxQueue);
  snap.falling = s.falling;
  snap.tick = tick;
  double until = c.t_total - m;
  if (s.queue_size == 0) {
    snap.planned_last = s.current;
    snap.planned_end = synth::constraints_at(c, c.t_total);
    snap.planned_term = std::min(c.t_term, c.t_total);
  } else {
    double prev_term = std::min(c.t_term, c.t_total);
    for (int i = 0; i < s.queue_size; ++i) {
      const synth::SynthRequest& q = s.queue[i].request;
      until +=
          q.action->clip.t_total - (q.transition == synth::Transition::Blend ? prev_term : 0.0);
      prev_term = q.action->clip.t_term;
    }
    snap.planned_last = s.queue[s.queue_size - 1].request.action;
    snap.planned_end =
        synth::constraints_at(snap.planned_last->clip, snap.planned_last->clip.t_total);
    snap.planned_term = snap.planned_last->clip.t_term;
  }
  snap.until_planned_end = std::max(0.0, until);
  cs.cell->publish(snap, requests_applied);
}

void fold_accepted_request(SynthSnapshot& s, std::shared_ptr<const synth::Action> action,
                           synth::Transition transition, synth::Timing timing) {
  const Clip& clip = action->clip;
  const synth::PartConstraints end = synth::constraints_at(clip, clip.t_total);
  if (timing == synth::Timing::Immediate) {
    // The current action is terminated and the queue with it (3.4.1); the new one plays now.
    s.now = synth::constraints_at(clip, 0.0);
    s.queue_size = 0;
    s.until_planned_end = clip.t_total;
    s.current = action;
  } else {
    s.queue_size += 1;
    s.until_planned_end +=
        clip.t_total - (transition == synth::Transition::Blend ? s.planned_term : 0.0);
  }
  s.planned_end = end;
  s.planned_term = std::min(clip.t_term, clip.t_total);
  s.planned_last = std::move(action);
}

void SynthSnapshotCell::publish(const SynthSnapshot& s, std::uint64_t requests_applied) {
  std::lock_guard<std::mutex> lock(mutex_);
  snapshot_ = s;
  applied_ = requests_applied;
  std::erase_if(pending_, [&](const Pending& p) { return p.ordinal < applied_; });
}

SynthSnapshot SynthSnapshotCell::read() const {
  std::lock_guard<std::mutex> lock(mutex_);
  SynthSnapshot s = snapshot_;
  for (const Pending& p : pending_)
    if (p.ordinal >= applied_) fold_accepted_request(s, p.action, p.transition, p.timing);
  return s;
}

void SynthSnapshotCell::record_accepted(std::shared_ptr<const synth::Action> action,
                                        synth::Transition transition, synth::Timing timing) {
  std::lock_guard<std::mutex> lock(mutex_);
  const std::uint64_t ordinal = submitted_++;
  if (ordinal >= applied_)
    pending_.push_back(Pending{ordinal, std::move(action), transition, timing});
}

}  // namespace kinedyn::world
