#pragma once
// A character's motion synthesizer in the world (dissertation 3.4, Figure 3.1): its state and
// scratch, the requests the tick applies to it, and what request threads may know of it.
//
// A request is judged twice.  The request thread predicts the answer from a snapshot the tick
// publishes after every step (the current action, the constraints now and where the queued
// actions end, 3.4.2–3.4.3), so that RequestAction answers at once with the reason or the start
// tick.  The tick then decides for real at the start of the next tick, in arrival order; a
// request it rejects although the prediction accepted it (a reaction or another request came
// first) is an ActionRejected event with the reason.
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "core/synth/synthesizer.hpp"
#include "core/world/events.hpp"

namespace kinedyn::world {

/// The synthesizer as a request thread sees it (copied under the cell's mutex).
struct SynthSnapshot {
  std::shared_ptr<const synth::Action> current;       // the action being played
  std::shared_ptr<const synth::Action> planned_last;  // the last queued one, else current
  synth::PartConstraints now{};                       // constraints of the target motion now
  synth::PartConstraints planned_end{};               // where planned_last ends
  int queue_size = 0;
  int queue_capacity = 4;
  bool falling = false;
  double until_planned_end = 0.0;  // s from the snapshot's tick until planned_last ends
  double planned_term = 0.0;       // planned_last's Tterm, s
  Tick tick = 0;                   // the tick it describes (after its step)
};

/// Folds a request the prediction accepted into a snapshot, as the synthesizer will once the
/// tick applies it (the queue grows, or an immediate request replaces the current action).
void fold_accepted_request(SynthSnapshot& s, std::shared_ptr<const synth::Action> action,
                           synth::Transition transition, synth::Timing timing);

/// What request threads know of a character's synthesizer: the snapshot the tick last published,
/// plus the requests accepted since that the tick has not applied yet.  Without the second part,
/// a burst of requests sent faster than the tick would each be judged against the same queue
/// (five queued behind a full queue of four would all be accepted, then rejected at tick time).
class SynthSnapshotCell {
 public:
  /// By the tick: `requests_applied` counts the action requests the tick has applied to this
  /// character so far (every submitted request is applied in submission order).
  void publish(const SynthSnapshot& s, std::uint64_t requests_applied);
  /// The published snapshot with the pending accepted requests folded in.
  SynthSnapshot read() const;
  /// By a request thread, after submitting a request the prediction accepted (requests for one
  /// character are submitted and recorded under one lock, so the order matches the tick's).
  void record_accepted(std::shared_ptr<const synth::Action> action, synth::Transition transition,
                       synth::Timing timing);

 private:
  struct Pending {
    std::uint64_t ordinal = 0;
    std::shared_ptr<const synth::Action> action;
    synth::Transition transition = synth::Transition::Blend;
    synth::Timing timing = synth::Timing::AfterCurrent;
  };
  mutable std::mutex mutex_;
  SynthSnapshot snapshot_;
  std::uint64_t applied_ = 0;
  std::uint64_t submitted_ = 0;
  std::vector<Pending> pending_;
};

/// With nothing queued, the target motion's clock stops this long before its end: 0, the clock
/// runs to the end and the world's tracking holds the final posture at a fixed horizon
/// (world_settings.hpp, kEndHorizon).
inline constexpr double kSynthHoldHorizon = 0.0;

struct CharacterSynth {
  /// Starts `first` (the still posture) at motion time 0.  Throws kinedyn::Error when it does
  /// not fit the model.
  CharacterSynth(const Model& model, std::shared_ptr<const synth::Action> first,
                 double longest_action_s);
  synth::SynthesizerState state;
  synth::SynthesizerWorkspace ws;
  synth::SynthesizerOptions options;
  std::shared_ptr<SynthSnapshotCell> cell = std::make_shared<SynthSnapshotCell>();
};

/// The predicted answer to a request (see the header comment).  `reason` is
/// "CODE: message" with CODE one of synth::reason_code's (the part before ':' is for programs).
struct ActionPrediction {
  bool accepted = false;
  std::string reason;
  Tick start_tick = 0;
};
ActionPrediction predict_action_request(const SynthSnapshot& s, const Model& model,
                                        const synth::Action& action, synth::Transition transition,
                                        synth::Timing timing, Tick next_tick, double dt);

/// One request as the tick applies it.
struct SynthRequestInput {
  std::shared_ptr<const synth::Action> action;
  synth::Transition transition = synth::Transition::Blend;
  synth::Timing timing = synth::Timing::AfterCurrent;
};

/// Before simulate_step: applies this tick's requests (in order), steps the synthesizer, and
/// appends its events (ActionStarted, ActionEnded, ActionRejected with the reason) to `events`.
/// `motion_time` is the character's CharacterSimulation::motion_time.
void step_character_synth(const Model& model, CharacterSynth& synth,
                          const SynthRequestInput* requests, int count, double& motion_time,
                          CharacterId id, Tick tick, std::vector<CharacterEvent>& events);

/// Moves the synthesizer's pending events (ActionStarted, ActionEnded with value 1 when
/// interrupted, ActionRejected) into `events` as the world's, and clears them.  The reaction
/// generator starts its actions (3.5) through the synthesizer after simulate_step, so its
/// events are appended then, at the same tick, as a requested action's are.
void append_synth_events(CharacterSynth& synth, CharacterId id, Tick tick,
                         std::vector<CharacterEvent>& events);

/// After the step: publishes the snapshot request threads read.
void publish_synth_snapshot(CharacterSynth& synth, double motion_time, Tick tick,
                            std::uint64_t requests_applied);

}  // namespace kinedyn::world
