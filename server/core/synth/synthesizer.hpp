#pragma once
// The motion synthesizer (dissertation 3.4, Figure 3.1): per character, it turns the actions
// the application (and the reaction generator, 3.5) asks for into one continuous target motion
// for the tracking controller (2.4).  The target motion has the actions' representation (a
// Clip, "both action data and synthesized motions have the same representation", 3.3): it is
// the current action, placed in the simulation frame, and baked at each transition with the
// blend (3.4.2, eqs. 3.2–3.4, supporting limbs held, Figure 3.3) or the connective action
// (3.4.3, eq. 3.5) in front of it.  The character tracks it from CharacterSimulation::
// motion_time; when it ends the character holds its last posture.
//
// Per tick: synthesizer_step() before simulate_step(model, target_motion(state), ...).  It
// performs a due transition (AFTER_CURRENT: a blend starts when the current action's terminal
// phase begins, a connection when it ends), resets motion_time into the new target motion and
// reports action started / finished events.  A tick without a transition does a few compares
// and allocates nothing; a transition bakes the new target motion into the state's spare
// buffer (reserved for the library's longest action).
//
// Placement: an action's own coordinates are moved by a rotation about +Y and a horizontal
// translation.  A blended action is placed so that its initial root (x, z, heading) is the
// current motion's root where the current action is cut (its end, or now); a connected action
// so that its base foot starts where the base foot is.
#include <array>
#include <cstdint>
#include <memory>
#include <string>

#include "core/synth/action.hpp"
#include "core/synth/connective_action.hpp"
#include "core/synth/generated_actions.hpp"
#include "core/synth/motion_blend.hpp"
#include "core/synth/placement.hpp"
#include "core/synth/transition.hpp"

namespace kinedyn::synth {

struct SynthRequest {
  std::shared_ptr<const Action> action;  // null: UnknownAction
  Transition transition = Transition::Blend;
  Timing timing = Timing::AfterCurrent;
  double t_init =
      -1.0;  // s: the blend's initial phase; < 0: the action's own Tinit (3.5.1 sets it)
  // s: an IMMEDIATE blend fades the cut action out over this (eq. 3.3 with its terminal phase
  // starting at the cut); < 0: over the new action's initial phase (α = t2 / Tinit2).  The
  // protective step (3.5.1) gives the cut action's Tterm: its Tinit reaches to the landing, and
  // a cut action weighted that long kept the root off the base foot when the flying foot lifted.
  double t_fade = -1.0;
  bool reactive = false;     // from the reaction generator: accepted while falling
  bool clear_queue = false;  // drop the requests waiting for the current action (Superseded)
  // false: a rejection carries its reason only, SynthDecision::message stays empty.  The tick
  // path asks so (it reports reason codes, static text): building the message allocates.
  bool explain = true;
};

struct SynthDecision {
  bool accepted = false;
  RejectReason reason = RejectReason::None;
  std::string message;     // human-readable, names the parts / actions ("" when accepted)
  std::uint32_t id = 0;    // the request's id (events name it); 0 when rejected
  double starts_in = 0.0;  // s of motion time until the action starts (0: at the next step)
};

enum class SynthEventKind : std::uint8_t { Started, Finished, Rejected };
const char* synth_event_name(
    SynthEventKind k);  // "action_started", "action_finished", "action_rejected"

struct SynthEvent {
  SynthEventKind kind = SynthEventKind::Started;
  std::uint32_t id = 0;                      // the request's id
  std::shared_ptr<const Action> action;      // the action it is about
  RejectReason reason = RejectReason::None;  // Rejected: why
  bool interrupted = false;                  // Finished: cut short by an IMMEDIATE request
};

struct SynthesizerOptions {
  ConnectiveOptions connective;
  int queue_capacity = 4;           // AFTER_CURRENT requests waiting (≤ kMaxQueue)
  double hold_release_blend = 0.5;  // s: longest blend of a held limb into its new trajectory
  // s: with nothing queued, the target motion's clock stops this long before its end (the
  // final posture is then tracked at a fixed horizon; the world uses 0.5 s, see
  // core/world/character_step.hpp); the action counts as ended there.  0: at its end.
  double hold_horizon = 0.0;
};

inline constexpr int kMaxQueue = 8;
inline constexpr int kMaxSynthEvents = 16;

struct QueuedRequest {
  SynthRequest request;
  std::uint32_t id = 0;
};

/// Frames of the longest target motion a transition bakes for a library whose longest action
/// lasts `longest_action_s`: that action behind the longest connective action
/// (connective_frame_bound).  A character's buffers are reserved for it.
int synthesizer_frame_bound(double longest_action_s);

/// Per-character synthesizer state (sized once; see the header comment).
struct SynthesizerState {
  SynthesizerState(const Model& model, double longest_action_s);

  std::array<Clip, 2> motion;  // the target motion and the spare buffer transitions bake into
  int active = 0;
  std::shared_ptr<const Action> current;  // the action being played (null before start)
  std::uint32_t current_id = 0;
  double current_start = 0.0;  // motion time at which the current action's t = 0 is
  Placement2D placement;       // of the current action
  bool current_finished = false;
  // The previous action, still fading out during a blend (Finished once its weight is 0).
  std::shared_ptr<const Action> previous;
  std::uint32_t previous_id = 0;
  double previous_end = 0.0;  // motion time (of the new target motion) where it ends

  std::array<QueuedRequest, kMaxQueue> queue;
  int queue_size = 0;
  bool falling = false;  // set / cleared by the reaction generator (3.5.2): requests get Falling
  std::uint32_t next_id = 1;

  std::array<SynthEvent, kMaxSynthEvents> events;  // since clear_events()
  int event_count = 0;
  long transitions = 0;
};

/// Scratch for one character (sized once, for the library's longest action as the state).
/// With it, a transition, a connection and a recovery allocate nothing (the connective action
/// goes into connective_clip or a slot of `generated`, the target motion into the state's
/// spare buffer, each built with `build`) — unless an action longer than `longest_action_s`
/// comes (an upload after the spawn): its first transition then grows the buffers once.
struct SynthesizerWorkspace {
  explicit SynthesizerWorkspace(const Model& model, double longest_action_s = 0.0);
  BlendWorkspace blend;
  ConnectiveWorkspace connective;
  ClipSample sample;
  BodyState from, to;
  Kinematics kin_a, kin_b;
  ConnectiveInput connective_input;
  Clip connective_clip;
  ConnectiveResult last_connective;  // of the last connection or recovery
  ClipBuildScratch build;            // the target motions (synthesizer_frame_bound)
  GeneratedActions generated;        // recoveries here, protective steps (reaction_step.hpp)
};

/// The motion the tracking controller follows now.
inline const Clip& target_motion(const SynthesizerState& s) { return s.motion[s.active]; }

/// Starts `first` at motion time 0, as its data places it (no transition; Started event).
/// Throws kinedyn::Error when the action does not fit the model.
void start_synthesizer(const Model& model, SynthesizerState& state, SynthesizerWorkspace& ws,
                       std::shared_ptr<const Action> first, double& motion_time,
                       const SynthesizerOptions& options = {});

/// Judges a request at the current motion time (3.4.1–3.4.3).  IMMEDIATE: an accepted request
/// starts now (motion_time is reset into the new target motion).  AFTER_CURRENT: it is queued
/// behind the current action and the requests already queued, judged against the last of them;
/// it is judged again when it starts (a reaction may have changed the motion since), and a
/// rejection then is a Rejected event.
SynthDecision request_action(const Model& model, SynthesizerState& state, SynthesizerWorkspace& ws,
                             const SynthRequest& request, double& motion_time,
                             const SynthesizerOptions& options = {});

/// Where the target motion's clock stops now (clamp motion_time to it after simulate_step):
/// its end while something is queued, else hold_horizon before it.
double motion_clock_limit(const SynthesizerState& state, const SynthesizerOptions& options = {});

/// Per tick, before simulate_step: performs due transitions and reports events.
void synthesizer_step(const Model& model, SynthesizerState& state, SynthesizerWorkspace& ws,
                      double& motion_time, const SynthesizerOptions& options = {});

/// Recovery (3.5.3): a connective action from `current` (the character's posture) back to the
/// current action's initial posture (placed where that action was), started now as an
/// IMMEDIATE connection; the queue is kept.
SynthDecision request_recovery(const Model& model, SynthesizerState& state,
                               SynthesizerWorkspace& ws, const BodyState& current,
                               double& motion_time, const SynthesizerOptions& options = {});

/// The current action's initial posture in the simulation frame (what recovery returns to).
void current_initial_posture(const Model& model, const SynthesizerState& state,
                             SynthesizerWorkspace& ws, BodyState& out);

/// The constraints of every part in the target motion at motion time t.
PartConstraints constraints_at(const Clip& clip, double t);

void clear_events(SynthesizerState& state);

}  // namespace kinedyn::synth
