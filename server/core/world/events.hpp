#pragma once
// What happened to a character during a tick, as the frame reports it ("events since the last
// frame").  The world emits the kinds for the inputs it receives today; the kinds after
// ActionRequested belong to the synthesizer, reaction generator and simulator (3.4, 3.5,
// 2.3.3) and are emitted only once those modules run in the world.
#include <cstdint>
#include <memory>

#include "core/math/types.hpp"
#include "core/world/ids.hpp"

namespace kinedyn::synth {
struct Action;
}

namespace kinedyn::world {

enum class EventKind : std::uint8_t {
  Spawned,
  Despawned,
  ImpulseReceived,  // segment, vector = impulse (N·s), point (segment frame)
  ForceStarted,     // segment, vector = force (N), value = duration (s)
  ForceEnded,       // segment, vector = force (N)
  LoadAttached,     // hand, value = mass (kg)
  LoadReleased,     // hand, value = mass (kg)
  ActionRequested,  // value = index of the request in the tick (for the synthesizer)
  // Emitted by modules that have not landed in the world yet:
  ActionStarted,
  ActionEnded,
  ProtectiveStep,
  Fall,
  Recovered,  // a reaction has ended standing (3.5); detail: the reaction's kind
  Collision,
  ActionRejected,   // a request the synthesizer rejected when it came to start it (detail: the
                    // reason)
  ReactionStarted,  // the reaction generator started a reaction (3.5); detail: protective_step,
                    // fall or recovery; value: the flying foot (0 right, 1 left), the fall's
                    // direction (0 backward, 1 forward) or the untrackable DOF (recovery)
  Fell,             // a fall's action has ended: the character is down (3.5.2); value: direction
};

const char* event_kind_name(EventKind kind);

enum class Hand : std::uint8_t { Right = 0, Left = 1 };
inline constexpr int kHandCount = 2;

struct CharacterEvent {
  EventKind kind = EventKind::Spawned;
  CharacterId character = 0;
  Tick tick = 0;
  int segment = -1;  // -1 when the event is not about one segment
  int hand = -1;     // static_cast<int>(Hand), -1 when not about a hand
  Vec3 point{0.0};   // segment frame, m
  Vec3 vector{0.0};  // impulse (N·s) or force (N)
  double value = 0.0;
  std::shared_ptr<const synth::Action> action;  // ActionStarted / ActionEnded / ActionRejected
  // Static text: the reason (ActionRejected), the reaction's kind (ReactionStarted, Recovered),
  // or "".
  const char* detail = "";
};

}  // namespace kinedyn::world
