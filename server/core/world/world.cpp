#include "core/world/world.hpp"

#include <algorithm>
#include <chrono>

#include "core/common/error.hpp"
#include "core/common/memory_released.hpp"
#include "core/world/character_step.hpp"
#include "core/world/garment_recovery.hpp"

namespace kinedyn::world {

World::World(WorldId id, std::string name, WorldSettings settings, ThreadPool* pool)
    : id_(id),
      name_(std::move(name)),
      settings_(settings),
      pool_(pool),
      simulation_(settings.simulation),
      collisions_(settings.collision) {
  simulation_.dt = settings_.dt();
  pending_.reserve(settings_.max_commands_per_tick);
  applying_.reserve(settings_.max_commands_per_tick);
  characters_.reserve(settings_.max_characters);
  world_events_.reserve(64);
  figures_.reserve(settings_.max_characters);
  figure_characters_.reserve(settings_.max_characters);
  garment_characters_.reserve(settings_.max_characters);
}

std::optional<Tick> World::submit(Command command) {
  std::lock_guard<std::mutex> lock(queue_mutex_);
  if (static_cast<int>(pending_.size()) >= settings_.max_commands_per_tick) return std::nullopt;
  pending_.push_back(std::move(command));
  return pending_tick_;
}

Tick World::next_tick() const {
  std::lock_guard<std::mutex> lock(queue_mutex_);
  return pending_tick_;
}

const Character* World::find(CharacterId id) const {
  auto it = std::lower_bound(
      characters_.begin(), characters_.end(), id,
      [](const std::unique_ptr<Character>& c, CharacterId v) { return c->id < v; });
  return (it != characters_.end() && (*it)->id == id) ? it->get() : nullptr;
}

Character* World::find_mutable(CharacterId id) { return const_cast<Character*>(find(id)); }

void World::emit(Character& c, CharacterEvent e) {
  e.character = c.id;
  e.tick = tick_;
  c.events.push_back(e);
}

// Applies one command of the tick being computed.  A command naming a character that is not
// (or no longer) in the world is dropped: the server checks ids when it queues, so this happens
// only for commands racing a despawn queued before them.
struct World::Applier {
  World& w;

  void operator()(SpawnCommand& cmd) {
    if (!cmd.character || static_cast<int>(w.characters_.size()) >= w.settings_.max_characters)
      return;
    Character& c = *cmd.character;
    auto it = std::lower_bound(
        w.characters_.begin(), w.characters_.end(), c.id,
        [](const std::unique_ptr<Character>& x, CharacterId v) { return x->id < v; });
    if (it != w.characters_.end() && (*it)->id == c.id) return;  // duplicate id: keep the first
    c.spawn_tick = w.tick_;
    CharacterEvent e;
    e.kind = EventKind::Spawned;
    w.emit(c, e);
    w.reserve_collisions(*c.model);
    if (c.garment) w.garment_count_.fetch_add(1, std::memory_order_relaxed);
    w.characters_.insert(it, std::move(cmd.character));
    w.character_count_.store(static_cast<int>(w.characters_.size()), std::memory_order_relaxed);
  }

  void operator()(DespawnCommand& cmd) {
    auto it = std::lower_bound(
        w.characters_.begin(), w.characters_.end(), cmd.character,
        [](const std::unique_ptr<Character>& x, CharacterId v) { return x->id < v; });
    if (it == w.characters_.end() || (*it)->id != cmd.character) return;
    CharacterEvent e;
    e.kind = EventKind::Despawned;
    e.character = cmd.character;
    e.tick = w.tick_;
    w.world_events_.push_back(e);
    if ((*it)->garment) w.garment_count_.fetch_sub(1, std::memory_order_relaxed);
    w.characters_.erase(it);  // frees the character's buffers (what nobody else holds)
    ++w.despawned_;
    w.character_count_.store(static_cast<int>(w.characters_.size()), std::memory_order_relaxed);
  }

  void operator()(ActionRequestCommand& cmd) {
    Character* c = w.find_mutable(cmd.character);
    if (!c) return;
    CharacterEvent e;
    e.kind = EventKind::ActionRequested;
    e.value = static_cast<double>(c->inputs.action_requests.size());
    c->inputs.action_requests.push_back(std::move(cmd.request));
    w.emit(*c, e);
  }

  void operator()(ImpulseCommand& cmd) {
    Character* c = w.find_mutable(cmd.character);
    if (!c) return;
    c->inputs.impulses.push_back(cmd.impulse);
    CharacterEvent e;
    e.kind = EventKind::ImpulseReceived;
    e.segment = cmd.impulse.segment;
    e.point = cmd.impulse.point;
    e.vector = cmd.impulse.impulse;
    w.emit(*c, e);
  }

  void operator()(ForceCommand& cmd) {
    Character* c = w.find_mutable(cmd.character);
    if (!c) return;
    AppliedForce f = cmd.force;
    f.remaining = f.duration;
    c->inputs.forces.push_back(f);
    c->record.forces += 1;
    CharacterEvent e;
    e.kind = EventKind::ForceStarted;
    e.segment = f.segment;
    e.point = f.point;
    e.vector = f.force;
    e.value = f.duration;
    w.emit(*c, e);
  }

  void operator()(LoadCommand& cmd) {
    Character* c = w.find_mutable(cmd.character);
    if (!c) return;
    double& held = c->inputs.hand_load[static_cast<int>(cmd.hand)];
    CharacterEvent e;
    e.hand = static_cast<int>(cmd.hand);
    if (cmd.mass > 0.0) {
      held = cmd.mass;
      c->record.loads_attached += 1;
      e.kind = EventKind::LoadAttached;
      e.value = cmd.mass;
    } else {
      e.kind = EventKind::LoadReleased;
      e.value = held;
      held = 0.0;
      c->record.loads_released += 1;
    }
    w.emit(*c, e);
  }
};

void World::apply_commands() {
  {
    std::lock_guard<std::mutex> lock(queue_mutex_);
    applying_.swap(pending_);
    ++pending_tick_;
  }
  Applier apply{*this};
  despawned_ = 0;
  for (Command& cmd : applying_) std::visit(apply, cmd);
  commands_applied_.fetch_add(applying_.size(), std::memory_order_relaxed);
  applying_.clear();
  // Once per tick that freed characters (memory_released.hpp: their pages go back to the kernel
  // before a spawn reuses them).
  if (despawned_ > 0) memory_released();
}

void World::reserve_collisions(const Model& model) {
  for (const Model* m : reserved_models_)
    if (m == &model) return;
  // Figures up to the world's limit; contacts for a crowd where some figures touch or lie on
  // the ground.  Past that the stage's buffers grow once (and keep their capacity).
  const int figures = settings_.max_characters;
  collisions_.reserve(model, figures, 64 + 4 * std::min(figures, 256));
  reserved_models_.push_back(&model);
}

void World::collide() {
  figures_.clear();
  figure_characters_.clear();
  for (auto& cp : characters_) {
    Character& c = *cp;
    // A state that is not finite cannot be collided (never for a valid simulation): such a
    // character is left out rather than stopping the world.
    if (!is_finite(c.state.root_position) || !c.state.q.allFinite() || !c.state.qd.allFinite())
      continue;
    CollisionFigure f;
    f.model = c.model.get();
    f.state = &c.state;
    f.loads = &c.sim.loads;
    f.kinematics = &c.kinematics;
    // Its own workspace (the simulator's, free until the next step's impulses): the figures'
    // impulse responses are prepared in parallel.
    f.inertia = &c.ws.inverse_inertia;
    f.inertia_has_mass_matrix = c.collision_mass_matrix;
    f.fallen = c.sim.fell;
    int segs[SupportingSegments::kMax];
    const int ns = supporting_segments(*c.model, c.sim, segs, SupportingSegments::kMax);
    for (int i = 0; i < ns; ++i) f.support.add(segs[i]);
    figures_.push_back(f);
    figure_characters_.push_back(&c);
  }
  if (figures_.empty()) return;
  try {
    collisions_.step(figures_, pool_);
  } catch (const Error&) {
    return;  // invalid figures are filtered above; nothing is changed when it throws first
  }
  // Each touched character takes its new state back (its own data only: in parallel).
  for_each_index(pool_, static_cast<int>(figures_.size()), [&](int fi) {
    const Vec3 d = collisions_.correction(fi);
    if (d == Vec3(0.0) && collisions_.contact_indices(fi).empty()) return;
    Character& c = *figure_characters_[fi];
    // A standing figure is moved apart whole, its feet with it: that moves its placement (the
    // clip's frame and the feet's anchors in it), not its pose relative to its feet.
    if (figures_[fi].support.count > 0) c.placement.offset += Vec3(d.x, 0.0, d.z);
    // Struck harder than its soles hold: it tips about the polygon's edge (in its own frame).
    TippingImpulse tip = collisions_.tipping(fi);
    if (tip.tips) {
      tip.pivot = c.placement.point_to_local(tip.pivot);
      tip.axis = c.placement.vector_to_local(tip.axis);
      start_tipping(c.sim, tip);
    }
    sync_from_world_state(c);
    wake(c);
  });
  add_reaction_forces();
  for (const Contact& k : collisions_.contacts()) {
    if (k.figure_b == kGround) continue;
    for (const int side : {k.figure_a, k.figure_b}) {
      FigureContactRecord& r = figure_characters_[side]->contacts;
      r.contact_ticks += 1;
      r.normal_impulse_sum += k.normal_impulse;
      r.impulse_sum += side == k.figure_a ? k.impulse : -k.impulse;
    }
  }
  // A new contact between two characters: a COLLISION event on each (the impulse may be zero
  // when they only overlapped and were moved apart).
  for (const Contact& k : collisions_.contacts()) {
    if (k.figure_b == kGround || k.persisting) continue;
    CharacterEvent e;
    e.kind = EventKind::Collision;
    e.segment = k.segment_a;
    e.vector = k.impulse;
    e.value = k.normal_impulse;
    Character& a = *figure_characters_[k.figure_a];
    Character& b = *figure_characters_[k.figure_b];
    e.point = glm::transpose(a.kinematics.rotation[k.segment_a]) *
              (k.point - a.kinematics.origin[k.segment_a]);
    emit(a, e);
    e.segment = k.segment_b;
    e.vector = -k.impulse;
    e.point = glm::transpose(b.kinematics.rotation[k.segment_b]) *
              (k.point - b.kinematics.origin[k.segment_b]);
    emit(b, e);
  }
}

void World::add_reaction_forces() {
  // 2.3.3: "If the figures remain in contact, a reaction force acts between them.  Reaction
  // forces and other external forces are considered in the inverse dynamics component of the
  // dynamic controller."  Each standing figure's persisting contacts with other figures (and
  // the floor's, which a standing figure's capsules rarely touch) enter its BodyLoads as
  // P / dt (collision_reaction.hpp) for the next step: its stresses and its ZMP see the push
  // while it lasts, so the struck figure's balance is judged with the fist on its chest and
  // the striker's comfort and balance control lean into its own punch.  Only standing
  // figures: a free body integrates its loads' forces (free_body_motion), which would count
  // the contacts' impulses a second time.  The loads' forces hold nothing else (applied
  // forces are impulses, character_step.hpp), so they are replaced every tick.
  if (!settings_.collision_reaction_forces) return;
  const double dt = settings_.dt();
  for (int fi = 0; fi < static_cast<int>(figures_.size()); ++fi) {
    Character& c = *figure_characters_[fi];
    std::vector<ExternalForce>& forces = c.sim.loads.forces;
    const bool had = !forces.empty();
    forces.clear();
    if (figures_[fi].support.count == 0 || c.sim.fell || c.sim.lying) {
      if (had) wake(c);
      continue;
    }
    const size_t first = forces.size();
    collisions_.append_reaction_forces(fi, dt, forces);
    for (size_t k = first; k < forces.size(); ++k) {
      ExternalForce& f = forces[k];
      f.point = c.placement.point_to_local(f.point);
      f.force = c.placement.vector_to_local(f.force);
      f.moment = c.placement.vector_to_local(f.moment);
    }
    if (had || !forces.empty()) wake(c);
  }
}

int World::resting_count() const {
  int n = 0;
  for (const auto& c : characters_) n += c->rest.resting ? 1 : 0;
  return n;
}

void World::step_garments() {
  garment_characters_.clear();
  for (auto& c : characters_)
    if (c->garment) garment_characters_.push_back(c.get());
  auto step = [&](int i) {
    Character& c = *garment_characters_[i];
    Garment& g = *c.garment;
    capture_body_frame(*c.model, c.kinematics, g.body);
    advance_cloth(*g.cloth, g.body);
    recover_torn_garment(g, g.body);
  };
  const int n = static_cast<int>(garment_characters_.size());
  if (pool_)
    pool_->parallel_for(n, step);
  else
    for (int i = 0; i < n; ++i) step(i);
}

void World::tick(FrameListener* listener) {
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  auto since = [](Clock::time_point& t) {
    const Clock::time_point now = Clock::now();
    const double s = std::chrono::duration<double>(now - t).count();
    t = now;
    return s;
  };
  Clock::time_point t = start;
  ++tick_;
  world_events_.clear();
  for (auto& c : characters_) c->events.clear();

  apply_commands();
  phases_.commands = since(t);

  const StepContext ctx{settings_.dt(), tick_, &simulation_, settings_.rest_idle_characters};
  auto step = [&](int i) { step_character(ctx, *characters_[i]); };
  if (pool_)
    pool_->parallel_for(static_cast<int>(characters_.size()), step);
  else
    for (int i = 0; i < static_cast<int>(characters_.size()); ++i) step(i);
  phases_.characters = since(t);
  collide();
  phases_.collisions = since(t);
  step_garments();
  phases_.garments = since(t);

  if (listener) listener->on_frame(*this);
  phases_.listener = since(t);
  stats_.record(std::chrono::duration<double>(t - start).count());
}

}  // namespace kinedyn::world
