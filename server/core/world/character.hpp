#pragma once
// One character of a world: the shared immutable Model, the clip it tracks, its simulation
// (controller and simulator state, 2.3.3 / 2.4 / 2.5) in the clip's frame and its placement in
// the world, its world BodyState and kinematics (what frames, collisions and cloth see), an
// optional garment, the inputs commands gave it, and what the frame reports (pose, events).
// Everything is sized when the character is built (on the requesting thread), so stepping it
// allocates nothing.
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "core/cloth/cloth_simulation.hpp"
#include "core/kinematics/forward_kinematics.hpp"
#include "core/reaction/prepared_reactions.hpp"
#include "core/sim/character_simulation.hpp"
#include "core/world/character_reactions.hpp"
#include "core/world/character_rest.hpp"
#include "core/world/character_synth.hpp"
#include "core/world/events.hpp"
#include "core/world/placement.hpp"

namespace kinedyn::world {

enum class Transition : std::uint8_t { Blend, Connect };  // 3.4: blending or a connective action
enum class Timing : std::uint8_t { AfterCurrent, Immediate };

struct ActionRequest {
  std::string action;
  Transition transition = Transition::Blend;
  Timing timing = Timing::AfterCurrent;
  std::shared_ptr<const synth::Action> resolved;  // the action for the character's model (3.3)
};

struct AppliedImpulse {
  int segment = 0;
  Vec3 point{0.0};    // segment frame, m
  Vec3 impulse{0.0};  // world, N·s
};

struct AppliedForce {
  int segment = 0;
  Vec3 point{0.0};         // segment frame, m
  Vec3 force{0.0};         // world, N
  double duration = 0.0;   // s, as requested
  double remaining = 0.0;  // s still to act
};

/// What the commands handed the character and the simulator (2.3.3), synthesizer (3.4) and
/// load model consume in the step.  Impulses and action requests are per tick; forces act until
/// their time runs out; loads stay until released.
struct CharacterInputs {
  std::vector<AppliedImpulse> impulses;
  std::vector<AppliedForce> forces;
  std::array<double, kHandCount> hand_load{0.0, 0.0};  // kg
  std::vector<ActionRequest> action_requests;
};

/// Totals of every input since the character was spawned: nothing a command gave is lost while
/// the modules that act on it are missing.
struct InputRecord {
  std::uint64_t impulses = 0;
  Vec3 impulse_sum{0.0};  // N·s
  std::uint64_t forces = 0;
  Vec3 force_impulse_sum{0.0};  // ∫ F dt over the ticks each force acted, N·s
  std::uint64_t loads_attached = 0;
  std::uint64_t loads_released = 0;
  std::uint64_t action_requests = 0;
};

/// Totals of the collision stage's contacts with other characters since the spawn (2.3.3: the
/// impulses between figures), every tick a contact acts: the first tick of a contact (its
/// COLLISION event) and the ticks it persists (a fist held against a chest pushes on).
struct FigureContactRecord {
  std::uint64_t contact_ticks = 0;  // contacts × ticks with a contact
  double normal_impulse_sum = 0.0;  // Σ λ_n received, N·s
  Vec3 impulse_sum{0.0};            // Σ impulse received (normal and friction), N·s, world
};

/// The pose a frame reports: per segment in model order, element 0 the root's world
/// orientation, element i > 0 segment i's joint rotation relative to its parent.
struct CharacterPose {
  std::vector<Quat> rotation;
};

/// A garment worn by a character (chapter 4): its cloth simulation and the body frame it is
/// stepped against (captured from the character's world kinematics after the collision stage).
struct Garment {
  std::string name;
  std::unique_ptr<ClothSimulation> cloth;
  ClothBodyFrame body;

  Garment(std::string name, std::shared_ptr<const ClothModel> model, const Model& body_model,
          const Kinematics& kinematics);
};

struct Character {
  CharacterId id = 0;
  std::shared_ptr<const Model> model;
  /// The target motion the tracking control follows (2.4), in the clip's frame.  It holds its
  /// last posture once sim.motion_time reaches its end (simulate_step stops the clock there).
  /// The synthesizer (3.4) replaces it; until then every character tracks `still`.
  std::shared_ptr<const Clip> clip;
  Placement placement;      // the clip's frame in the world
  CharacterSimulation sim;  // sim.body: the state in the clip's frame
  SimulationWorkspace ws;   // scratch of the step; ws.diagnostics: the last step's control
  BodyState state;          // sim.body placed in the world (what frames and collisions use)
  Kinematics kinematics;    // forward kinematics of `state`, world
  std::unique_ptr<Garment> garment;  // null: none
  CharacterInputs inputs;
  InputRecord record;
  FigureContactRecord contacts;
  CharacterPose pose;
  std::vector<CharacterEvent> events;  // this tick's, in the order they happened
  Tick spawn_tick = 0;
  // Hand loads as last given to sim.loads (so they are rebuilt only when they change).
  std::array<double, kHandCount> applied_hand_load{0.0, 0.0};
  bool fall_reported = false;
  // ws.inverse_inertia.dynamics.H holds H of `state` (the last step ended in free flight): the
  // collision stage uses it (CollisionFigure::inertia_has_mass_matrix).
  bool collision_mass_matrix = false;
  std::uint64_t rejected_inputs = 0;  // impulses the simulator refused (never for checked ones)
  // The motion synthesizer (3.4; null: none, requests are rejected, the simulator tracks
  // `clip`) and its target motion's clock (a copy of sim.motion_time after each step: the
  // simulator tracks synth_target(*this) from it).
  std::unique_ptr<CharacterSynth> synth;
  double motion_time = 0.0;
  // The reaction generator (3.5; runs with the synthesizer, null: none) and the prepared falls
  // and stand-ups of the character's model (3.5.2; null: falls are refused).
  std::unique_ptr<CharacterReactions> reactions;
  std::shared_ptr<const PreparedReactions> prepared;
  CharacterRest rest;  // resting while it stands still (character_rest.hpp)

  Character(CharacterId id, std::shared_ptr<const Model> model, std::shared_ptr<const Clip> clip);
};

/// A character standing on the ground (y = 0) at `ground` (x, z; y ignored by construction, the
/// caller checks it is 0), facing `heading` rad about +Y (0: facing +Z), in the first posture of
/// `clip` (which must fit the model; kinedyn::Error otherwise), tracking it.  With `garment`,
/// it wears one, at rest on the body.  With `hold_at_end` the clip's clock starts where it
/// stops (character_step.hpp, kHoldHorizon before the end): for a clip that holds one posture
/// (still), the character holds it from the first tick at the tracking's stable horizon.
std::unique_ptr<Character> make_standing_character(
    CharacterId id, std::shared_ptr<const Model> model, std::shared_ptr<const Clip> clip,
    const Vec3& ground, double heading, std::shared_ptr<const ClothModel> garment = {},
    const std::string& garment_name = "", bool hold_at_end = false);

/// The state of a clip at time t as a BodyState of `model` (the clip's frame).
BodyState clip_state(const Model& model, const Clip& clip, double t);

/// The motion the character's synthesizer asks for now (its target motion).
inline const Clip& synth_target(const Character& c) { return synth::target_motion(c.synth->state); }

}  // namespace kinedyn::world
