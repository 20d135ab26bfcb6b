// Impulse storms (issue 10, section 3): a crowd in one world under random impulses, forces and
// hand loads of every size up to the request bounds (InputLimits), on random segments, points
// and ticks.  Every tick: nothing a frame is made of (state, pose, kinematics, events, control
// diagnostics, cloth particles and surface) is NaN or Inf, and no cloth edge is stretched past
// kMaxEdgeStretch × its rest length.  At the end every character is standing (it recovered, or
// stepped) or down after a fall, and finite.
//
// Small by default (a few seconds; smaller under ASan).  `make soak` runs the long storm:
//   KINEDYN_STORM_CHARACTERS=100 KINEDYN_STORM_COMMANDS=10000 KINEDYN_STORM_SECONDS=60
//   KINEDYN_STORM_REPORT=FILE (a JSON summary) build/test_impulse_storm
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <random>

#include "core/world/action_libraries.hpp"
#include "core/world/character_factory.hpp"
#include "core/world/character_synth.hpp"
#include "core/world/command_checks.hpp"
#include "core/world/garment_recovery.hpp"
#include "core/world/world.hpp"
#include "test_helpers.hpp"

using namespace kinedyn;
using namespace kinedyn::world;

namespace {

#if defined(__SANITIZE_ADDRESS__)
constexpr bool kSanitized = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr bool kSanitized = true;
#else
constexpr bool kSanitized = false;
#endif
#else
constexpr bool kSanitized = false;
#endif

// The bound on a cloth edge's length over its rest length in every frame: the stretch
// constraint (4.4.3) keeps edges near 1.05; a garment torn past kTornStretch by a body moving
// faster than cloth can follow is draped again on it (garment_recovery.hpp), counted here.
constexpr double kMaxEdgeStretch = kTornStretch;

long env_long(const char* name, long fallback) {
  const char* v = std::getenv(name);
  return v && *v ? std::strtol(v, nullptr, 10) : fallback;
}

struct StormSize {
  int characters;
  int commands;
  double seconds;
  unsigned seed;
};

StormSize storm_size() {
  StormSize s{kSanitized ? 4 : 10, kSanitized ? 80 : 400, kSanitized ? 1.0 : 3.0, 20261218u};
  s.characters = static_cast<int>(env_long("KINEDYN_STORM_CHARACTERS", s.characters));
  s.commands = static_cast<int>(env_long("KINEDYN_STORM_COMMANDS", s.commands));
  s.seconds = static_cast<double>(env_long("KINEDYN_STORM_SECONDS", static_cast<long>(s.seconds)));
  s.seed = static_cast<unsigned>(env_long("KINEDYN_STORM_SEED", s.seed));
  return s;
}

struct Shared {
  std::shared_ptr<const Model> model = std::make_shared<const Model>(test::humanoid());
  CharacterFactory factory{test::source_path("data")};
  ActionLibraries libraries{test::source_path("data")};
};

Shared& shared() {
  static Shared s;
  return s;
}

// A character as the server spawns it (net/character_requests.cpp): the still clip, the
// reaction generator, the synthesizer in `still`; every third wears the skirt.
SpawnCommand spawn(CharacterId id, const Vec3& at, double heading, bool skirt) {
  Shared& s = shared();
  SpawnResult r = build_character(s.factory, id, s.model, at, heading, skirt ? "skirt" : "");
  EXPECT_EQ(r.problem, SpawnProblem::None) << r.message;
  const auto lib = s.libraries.for_model(s.model)->current();
  if (auto still = lib->find("still"))
    r.character->synth = std::make_unique<CharacterSynth>(*s.model, still, lib->longest_action());
  return SpawnCommand{std::move(r.character)};
}

Vec3 random_direction(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  for (;;) {
    const Vec3 v(n(rng), n(rng), n(rng));
    const double l = glm::length(v);
    if (l > 1e-6) return v / l;
  }
}

// Log-uniform in [hi / 1000, hi]: every order of magnitude up to the bound is as likely.
double log_uniform(std::mt19937& rng, double hi) {
  std::uniform_real_distribution<double> u(std::log(hi / 1000.0), std::log(hi));
  return std::exp(u(rng));
}

// The storm's commands (copyable, unlike Command, which can hold a spawned character).
using StormCommand = std::variant<ImpulseCommand, ForceCommand, LoadCommand>;

struct Timed {
  Tick tick;
  StormCommand command;
};

// The storm: `n` commands at uniformly random ticks in [2, ticks], sorted by tick.
std::vector<Timed> make_storm(const StormSize& size, Tick ticks, std::mt19937& rng) {
  const Model& m = *shared().model;
  const InputLimits limits;
  std::uniform_int_distribution<Tick> when(2, ticks);
  std::uniform_int_distribution<CharacterId> who(1, static_cast<CharacterId>(size.characters));
  std::uniform_int_distribution<int> segment(0, m.segment_count() - 1);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Timed> out;
  out.reserve(size.commands);
  for (int i = 0; i < size.commands; ++i) {
    const Tick t = when(rng);
    const CharacterId c = who(rng);
    const Vec3 point = random_direction(rng) * (0.15 * u(rng));  // on or near the segment
    const double kind = u(rng);
    if (kind < 0.5) {
      ImpulseCommand cmd;
      cmd.character = c;
      cmd.impulse.segment = segment(rng);
      cmd.impulse.point = point;
      cmd.impulse.impulse = random_direction(rng) * log_uniform(rng, limits.max_impulse);
      out.push_back({t, cmd});
    } else if (kind < 0.85) {
      ForceCommand cmd;
      cmd.character = c;
      cmd.force.segment = segment(rng);
      cmd.force.point = point;
      cmd.force.force = random_direction(rng) * log_uniform(rng, limits.max_force);
      cmd.force.duration = log_uniform(rng, limits.max_force_duration);
      out.push_back({t, cmd});
    } else {
      // Attach up to the bound, or release (mass 0).
      const double mass = u(rng) < 0.3 ? 0.0 : limits.max_load_mass * u(rng);
      out.push_back({t, LoadCommand{c, u(rng) < 0.5 ? Hand::Right : Hand::Left, mass}});
    }
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const Timed& a, const Timed& b) { return a.tick < b.tick; });
  return out;
}

bool finite_quat(const Quat& q) {
  return std::isfinite(q.w) && std::isfinite(q.x) && std::isfinite(q.y) && std::isfinite(q.z);
}

template <class V>
bool all_finite(const std::vector<V>& xs) {
  for (const V& x : xs)
    if (!is_finite(x)) return false;
  return true;
}

// What a frame of this character is made of (net/frame_encoder.cpp) is finite; else says what.
std::string non_finite(const Character& c) {
  const BodyState& s = c.state;
  if (!is_finite(s.root_position) || !finite_quat(s.root_orientation) ||
      !is_finite(s.root_linear_velocity) || !is_finite(s.root_angular_velocity))
    return "root";
  if (!s.q.allFinite() || !s.qd.allFinite()) return "joint angles or rates";
  for (const Quat& q : c.pose.rotation)
    if (!finite_quat(q)) return "pose";
  if (!all_finite(c.kinematics.origin) || !all_finite(c.kinematics.com)) return "kinematics";
  for (const CharacterEvent& e : c.events)
    if (!is_finite(e.point) || !is_finite(e.vector) || !std::isfinite(e.value)) return "event";
  const ControlDiagnostics& g = c.ws.diagnostics;
  if (!g.stress.allFinite() || !g.torque.allFinite() || !c.ws.acc.qdd.allFinite())
    return "control diagnostics";
  if (g.supported && (!std::isfinite(g.zmp.x) || !std::isfinite(g.zmp.y))) return "zmp";
  if (c.garment) {
    const ClothSimulation& cloth = *c.garment->cloth;
    if (!all_finite(cloth.state.x) || !all_finite(cloth.state.v)) return "cloth particles";
    if (!all_finite(cloth.surface.positions) || !all_finite(cloth.surface.normals))
      return "cloth surface";
  }
  return "";
}

double max_edge_stretch(const ClothSimulation& cloth) {
  double worst = 0.0;
  for (const ClothEdge& e : cloth.model->edges) {
    const double l = glm::length(cloth.state.x[e.v[1]] - cloth.state.x[e.v[0]]);
    worst = std::max(worst, l / e.rest_length);
  }
  return worst;
}

}  // namespace

TEST(ImpulseStorm, CrowdStaysFiniteAndClothHoldsTogether) {
  const StormSize size = storm_size();
  ASSERT_GT(size.characters, 0);
  WorldSettings settings;
  settings.max_characters = size.characters;
  ThreadPool pool(2);
  World world(1, "storm", settings, &pool);
  // A grid 2 m apart (neighbours knocked into each other collide).
  const int side = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(size.characters))));
  for (int i = 0; i < size.characters; ++i) {
    const Vec3 at(2.0 * (i % side - side / 2), 0.0, 2.0 * (i / side - side / 2));
    ASSERT_TRUE(world.submit(spawn(static_cast<CharacterId>(i + 1), at, 0.3 * i, i % 3 == 0)));
  }
  const Tick ticks = static_cast<Tick>(std::lround(size.seconds * settings.tick_hz));
  std::mt19937 rng(size.seed);
  const std::vector<Timed> storm = make_storm(size, ticks, rng);

  std::size_t next = 0;
  double worst_stretch = 0.0;
  long steps = 0, falls = 0, recoveries = 0, impulses = 0, forces = 0, loads = 0;
  long garment_frames = 0, torn = 0;
  double worst_torn = 0.0;
  for (Tick t = 1; t <= ticks; ++t) {
    // Commands submitted after tick t - 1 are applied at tick t.
    for (; next < storm.size() && storm[next].tick == t; ++next) {
      const StormCommand& cmd = storm[next].command;
      impulses += std::holds_alternative<ImpulseCommand>(cmd);
      forces += std::holds_alternative<ForceCommand>(cmd);
      loads += std::holds_alternative<LoadCommand>(cmd);
      ASSERT_EQ(world.submit(std::visit([](const auto& c) { return Command(c); }, cmd)),
                std::optional<Tick>(t));
    }
    world.tick(nullptr);
    ASSERT_EQ(static_cast<int>(world.characters().size()), size.characters);
    for (const auto& cp : world.characters()) {
      const Character& c = *cp;
      const std::string bad = non_finite(c);
      ASSERT_EQ(bad, "") << "character " << c.id << " at tick " << t;
      for (const CharacterEvent& e : c.events) {
        steps += e.kind == EventKind::ProtectiveStep;
        falls += e.kind == EventKind::Fall;
        recoveries += e.kind == EventKind::Recovered;
      }
      if (c.garment) {
        const double s = max_edge_stretch(*c.garment->cloth);
        worst_stretch = std::max(worst_stretch, s);
        ++garment_frames;
        const double before = c.garment->cloth->last_step.max_stretch;  // before any recovery
        if (!(before <= kTornStretch)) {
          ++torn;
          worst_torn = std::max(worst_torn, std::isfinite(before) ? before : 1e308);
        }
        ASSERT_LE(s, kMaxEdgeStretch) << "character " << c.id << "'s skirt at tick " << t;
      }
    }
  }
  EXPECT_EQ(next, storm.size());

  // At the end: standing on its feet, or down after a fall (it fell: sim.fell, or lies).
  int standing = 0, down = 0;
  double highest = 0.0, lowest = 0.0;
  for (const auto& cp : world.characters()) {
    const Character& c = *cp;
    (c.sim.fell || c.sim.lying ? down : standing) += 1;
    highest = std::max(highest, c.state.root_position.y);
    for (const Vec3& o : c.kinematics.origin) lowest = std::min(lowest, o.y);
  }
  EXPECT_EQ(standing + down, size.characters);
  // No figure ends up sunk into the ground (the ground contact holds fallen figures up).
  EXPECT_GT(lowest, -0.25);

  const std::string report =
      std::getenv("KINEDYN_STORM_REPORT") ? std::getenv("KINEDYN_STORM_REPORT") : "";
  if (!report.empty()) {
    std::ofstream out(report);
    out << "{\"characters\": " << size.characters << ", \"commands\": " << storm.size()
        << ", \"impulses\": " << impulses << ", \"forces\": " << forces << ", \"loads\": " << loads
        << ", \"seconds\": " << size.seconds << ", \"ticks\": " << ticks
        << ", \"seed\": " << size.seed << ", \"protective_steps\": " << steps
        << ", \"falls\": " << falls << ", \"recoveries\": " << recoveries
        << ", \"standing_at_end\": " << standing << ", \"down_at_end\": " << down
        << ", \"max_edge_stretch\": " << worst_stretch << ", \"garment_frames\": " << garment_frames
        << ", \"garments_torn_and_redraped\": " << torn
        << ", \"worst_torn_stretch\": " << worst_torn << ", \"highest_pelvis_m\": " << highest
        << ", \"lowest_joint_m\": " << lowest << ", \"non_finite\": 0}\n";
  }
  std::printf(
      "storm: %d characters, %zu commands over %.0f s: %ld steps, %ld falls, %ld recoveries; "
      "at the end %d standing, %d down; max edge stretch %.3f; %ld of %ld garment frames torn "
      "and redraped (worst %.3g)\n",
      size.characters, storm.size(), size.seconds, steps, falls, recoveries, standing, down,
      worst_stretch, torn, garment_frames, worst_torn);
}

// The torn threshold is above what a human motion does to the skirt: a figure knocked over by a
// hard shove falls, lands and lies; its skirt's worst edge reaches 2.0× (measured), and it is
// never re-draped.
TEST(ImpulseStorm, AFallNeverTearsTheSkirt) {
  WorldSettings settings;
  World world(1, "fall", settings, nullptr);
  ASSERT_TRUE(world.submit(spawn(1, Vec3(0.0), 0.0, true)));
  world.tick(nullptr);
  ImpulseCommand shove;
  shove.character = 1;
  shove.impulse.segment = shared().model->find_segment("chest");
  shove.impulse.impulse = Vec3(0.0, 0.0, -300.0);  // backwards, N·s
  ASSERT_TRUE(world.submit(shove));
  double worst = 0.0;
  bool fell = false;
  for (int t = 0; t < 90; ++t) {
    world.tick(nullptr);
    const Character& c = *world.characters()[0];
    fell = fell || c.sim.fell;
    ASSERT_LE(c.garment->cloth->last_step.max_stretch, kTornStretch) << "tick " << t;
    worst = std::max(worst, max_edge_stretch(*c.garment->cloth));
  }
  EXPECT_TRUE(fell);
  EXPECT_LT(worst, 2.5);
  std::printf("a fall: the skirt's worst edge stretch %.3f\n", worst);
}
