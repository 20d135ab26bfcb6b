#pragma once
// A world (a room): characters under one fixed-rate clock, stepped together.  One tick
// (DESIGN.md, data flow of one tick):
//   1. apply the commands queued since the last tick, in arrival order;
//   2. step every character in parallel on the thread pool (character_step.hpp: impulses,
//      forces, loads, tracking + dynamic control + simulator);
//   3. the collision stage over all characters at once (collision_pipeline.hpp: figure–figure
//      contacts and the ground under falling figures, impulses through each figure's inverse
//      inertia, positional correction), its per-figure work and its islands of contacts on the
//      thread pool; COLLISION events;
//   4. every garment in parallel: cloth dynamics against its body's capsules, smoothing and
//      tessellation (cloth_simulation.hpp);
//   5. hand the frame to the listener (the server encodes and streams it).
// Frame k has simulation time k·dt, so a run is a pure function of its initial state and its
// command log (tests/cpp/test_world.cpp checks it bit for bit).
//
// Threads: submit() and the accessors marked thread-safe may be called from any thread; tick()
// and the frame accessors from one thread at a time (the tick loop's), and the frame accessors
// only between ticks or inside the listener.  Nothing allocates on the tick path once the
// character vectors have reached their working sizes.
#include <atomic>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "core/sim/collision_pipeline.hpp"
#include "core/world/commands.hpp"
#include "core/world/thread_pool.hpp"
#include "core/world/tick_stats.hpp"
#include "core/world/world_settings.hpp"

namespace kinedyn::world {

class World;

/// Wall time (s) of each stage of one tick (the numbered steps above), on the tick thread: where
/// a tick's time goes, and how well the thread pool keeps its threads busy in the parallel ones.
struct TickPhases {
  double commands = 0.0;    // 1
  double characters = 0.0;  // 2
  double collisions = 0.0;  // 3
  double garments = 0.0;    // 4
  double listener = 0.0;    // 5
};

/// Receives every frame on the ticking thread, after the characters have been stepped.
class FrameListener {
 public:
  virtual ~FrameListener() = default;
  virtual void on_frame(const World& world) = 0;
};

class World {
 public:
  World(WorldId id, std::string name, WorldSettings settings, ThreadPool* pool);

  WorldId id() const { return id_; }
  const std::string& name() const { return name_; }
  const WorldSettings& settings() const { return settings_; }

  /// Thread-safe.  Queues a command for the next tick and returns that tick's number, or
  /// nullopt when the tick's queue is full (max_commands_per_tick).
  std::optional<Tick> submit(Command command);

  /// Thread-safe.  The tick the next submitted command will be applied at.
  Tick next_tick() const;

  /// Runs one tick and hands the frame to `listener` (may be null).  The tick's duration
  /// (including the listener) goes into stats().
  void tick(FrameListener* listener);

  // The current frame (the last completed tick).
  Tick frame_tick() const { return tick_; }
  double frame_time() const { return static_cast<double>(tick_) * settings_.dt(); }
  /// Alive characters, ascending by id.
  const std::vector<std::unique_ptr<Character>>& characters() const { return characters_; }
  const Character* find(CharacterId id) const;
  /// Events of this tick that belong to no living character (despawns).
  const std::vector<CharacterEvent>& world_events() const { return world_events_; }
  /// Characters wearing a garment (tick thread, like characters()).
  int garment_count() const { return garment_count_.load(std::memory_order_relaxed); }
  /// Characters at rest after the last tick (character_rest.hpp; tick thread).
  int resting_count() const;
  /// The collision stage's results of the last tick (figure i is figure_characters()[i]).
  const CollisionPipeline& collisions() const { return collisions_; }
  const std::vector<Character*>& figure_characters() const { return figure_characters_; }

  // Thread-safe counters.
  int character_count() const { return character_count_.load(std::memory_order_relaxed); }
  std::uint64_t commands_applied() const {
    return commands_applied_.load(std::memory_order_relaxed);
  }
  /// The stages of the last tick (tick thread, between ticks).
  const TickPhases& last_phases() const { return phases_; }
  TickStats& stats() { return stats_; }
  const TickStats& stats() const { return stats_; }

 private:
  struct Applier;
  void apply_commands();
  Character* find_mutable(CharacterId id);
  void emit(Character& c, CharacterEvent e);
  void reserve_collisions(const Model& model);
  void collide();
  void add_reaction_forces();
  void step_garments();

  const WorldId id_;
  const std::string name_;
  const WorldSettings settings_;
  ThreadPool* pool_;

  // Commands: request threads append to pending_ under queue_mutex_; the tick swaps it with
  // applying_.  Both keep their capacity.
  mutable std::mutex queue_mutex_;
  std::vector<Command> pending_;
  Tick pending_tick_ = 1;  // the tick pending_ will be applied at
  std::vector<Command> applying_;

  Tick tick_ = 0;
  std::vector<std::unique_ptr<Character>> characters_;
  std::vector<CharacterEvent> world_events_;
  std::atomic<int> character_count_{0};
  std::atomic<int> garment_count_{0};
  SimulationSettings simulation_;
  CollisionPipeline collisions_;
  std::vector<CollisionFigure> figures_;
  std::vector<Character*> figure_characters_;
  std::vector<Character*> garment_characters_;
  std::vector<const Model*> reserved_models_;  // models the collision stage is sized for
  std::atomic<std::uint64_t> commands_applied_{0};
  int despawned_ = 0;  // characters the commands of this tick despawned
  TickStats stats_;
  TickPhases phases_;
};

}  // namespace kinedyn::world
