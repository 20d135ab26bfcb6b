// Per-tick cost of a world as the number of characters (and skirts) grows, without network
// (issue 7 goal on this 2-core machine: 1,000 characters, 250 of them in skirts, at 30 Hz with
// tick p99 <= 33 ms), and what the server adds per tick: encoding one frame per subscription
// kind and handing it to K subscribers.
//
// A tick is the real one (world.hpp): every character under tracking + dynamic control and the
// simulator, the collision stage over all of them, every skirt's cloth step, smoothing and
// tessellation.  BM_WorldTick reports per-tick wall time percentiles (p50_ms, p99_ms) over its
// iterations, on a pool of 2 threads (this machine's cores):
//   build/bench_world --benchmark_filter=BM_WorldTick/
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <random>
#include <thread>

#include "core/common/data_dir.hpp"
#include "core/world/action_libraries.hpp"
#include "core/world/character_factory.hpp"
#include "core/world/world.hpp"
#include "net/frame_encoder.hpp"
#include "net/world_hub.hpp"

using namespace kinedyn;
using namespace kinedyn::world;

namespace {

std::shared_ptr<const Model> humanoid() {
  static const auto m = std::make_shared<const Model>(
      load_model_file(kinedyn::source_dir() + "/data/models/humanoid.json"));
  return m;
}

CharacterFactory& factory() {
  static CharacterFactory f(kinedyn::source_dir() + "/data");
  return f;
}

ActionLibraries& actions() {
  static ActionLibraries a(kinedyn::source_dir() + "/data");
  return a;
}

// A world of n characters standing on a 1.5 m grid, every (n / skirts)-th in a skirt, after its
// first tick.  With `synth`, each has the server's motion synthesizer and reaction generator
// (character_requests.cpp: it starts in `still`; falls and stand-ups, 3.5).
std::unique_ptr<World> populated(int n, ThreadPool* pool, int skirts = 0, bool rest = false,
                                 bool synth = false) {
  WorldSettings s;
  s.rest_idle_characters = rest;
  s.max_characters = n;
  auto w = std::make_unique<World>(1, "bench", s, pool);
  const int every = skirts > 0 ? std::max(1, n / skirts) : 0;
  int dressed = 0;
  for (int i = 0; i < n; ++i) {
    const Vec3 at(-30.0 + 1.5 * (i % 40), 0.0, -30.0 + 1.5 * (i / 40));
    const bool skirt = every > 0 && i % every == 0 && dressed < skirts;
    dressed += skirt;
    SpawnResult r =
        build_character(factory(), i + 1, humanoid(), at, 0.1 * i, skirt ? "skirt" : "");
    if (!r.character) std::abort();
    if (synth) {
      const auto lib = actions().for_model(humanoid())->current();
      r.character->synth =
          std::make_unique<CharacterSynth>(*humanoid(), lib->find("still"), lib->longest_action());
    }
    w->submit(SpawnCommand{std::move(r.character)});
  }
  w->tick(nullptr);
  return w;
}

constexpr int kThreads = 2;  // this machine's cores (issue 7's goal is for 2 cores)

// The pool size of BM_WorldTickFallen: kThreads, or KINEDYN_BENCH_THREADS (1 for instruction
// counts under callgrind, whose --toggle-collect follows the calling thread only).
int fallen_threads() {
  const char* e = std::getenv("KINEDYN_BENCH_THREADS");
  const int n = e ? std::atoi(e) : 0;
  return n >= 1 ? n : kThreads;
}

// Mean wall time (ms) of each stage of the measured ticks (World::last_phases).
struct PhaseTotals {
  double characters = 0.0, collisions = 0.0, garments = 0.0, rest = 0.0;
  int ticks = 0;
  void add(const TickPhases& p) {
    characters += p.characters, collisions += p.collisions, garments += p.garments;
    rest += p.commands + p.listener;
    ++ticks;
  }
  void report(benchmark::State& st) const {
    const double k = ticks > 0 ? 1e3 / ticks : 0.0;
    st.counters["characters_ms"] = characters * k;
    st.counters["collisions_ms"] = collisions * k;
    st.counters["garments_ms"] = garments * k;
    st.counters["other_ms"] = rest * k;
  }
};

double percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(p * (v.size() - 1) + 0.5))];
}

// One real tick of n characters, `skirts` of them in skirts; wall time per tick.  Every
// character is stepped (resting off: the cost of a crowd that is all in motion); with
// range(2) = 1, idle characters rest (character_rest.hpp) after a warm-up of 2 s.
void BM_WorldTick(benchmark::State& st) {
  const int n = static_cast<int>(st.range(0));
  const int skirts = static_cast<int>(st.range(1));
  const bool rest = st.range(2) != 0;
  ThreadPool pool(kThreads);
  auto w = populated(n, &pool, skirts, rest);
  // Warm-up: buffers at their working sizes (and, resting, the idle characters at rest).
  for (int i = 0, warm = rest ? 60 : 3; i < warm; ++i) w->tick(nullptr);
  std::vector<double> ms;
  PhaseTotals phases;
  for (auto _ : st) {
    const auto t0 = std::chrono::steady_clock::now();
    w->tick(nullptr);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    st.SetIterationTime(s);
    ms.push_back(1e3 * s);
    phases.add(w->last_phases());
  }
  phases.report(st);
  st.counters["characters"] = n;
  st.counters["skirts"] = w->garment_count();
  st.counters["threads"] = kThreads;
  st.counters["p50_ms"] = percentile(ms, 0.50);
  st.counters["p99_ms"] = percentile(ms, 0.99);
  st.counters["max_ms"] = *std::max_element(ms.begin(), ms.end());
  st.counters["resting"] = w->resting_count();
}
BENCHMARK(BM_WorldTick)
    ->ArgNames({"characters", "skirts", "rest"})
    ->Args({100, 0, 0})
    ->Args({250, 0, 0})
    ->Args({500, 0, 0})
    ->Args({1000, 0, 0})
    ->Args({250, 250, 0})
    ->Args({500, 250, 0})
    ->Args({1000, 250, 0})
    ->Args({1000, 0, 1})
    ->Args({1000, 250, 1})
    ->Iterations(30)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);

int fallen_count(const World& w) {
  int n = 0;
  for (const auto& c : w.characters()) n += c->sim.fell;
  return n;
}

// Outside the benchmark loop so that callgrind can count the measured ticks alone
// (valgrind --tool=callgrind --collect-atstart=no --toggle-collect='*measured_tick*', with
// KINEDYN_BENCH_THREADS=1).
[[gnu::noinline]] void measured_tick(World& w) { w.tick(nullptr); }

// A crowd where `fallen` of the n characters have been knocked over (the load test's random
// impulses leave many on the ground, docs/loadtest.md): every character has the server's
// synthesizer and reaction generator; at the first tick every (n / fallen)-th gets a 60 N·s
// push at the chest, and after 1.5 s (45 ticks: the fall, then lying on the ground as a free
// body until at rest, then the stand-up, 3.5.2) the next 30 ticks are measured.  Deterministic:
// the same ticks of the same crowd every run.  Every character is stepped (resting off).
void BM_WorldTickFallen(benchmark::State& st) {
  const int n = static_cast<int>(st.range(0));
  const int fallen = static_cast<int>(st.range(1));
  const int skirts = static_cast<int>(st.range(2));
  ThreadPool pool(fallen_threads());
  auto w = populated(n, &pool, skirts, false, true);
  const int every = fallen > 0 ? std::max(1, n / fallen) : 0;
  for (int i = 0, pushed = 0; every > 0 && i < n && pushed < fallen; i += every, ++pushed) {
    ImpulseCommand p;
    p.character = i + 1;
    p.impulse.segment = humanoid()->find_segment("chest");
    p.impulse.impulse = Vec3(60.0, 0.0, 0.0);
    w->submit(p);
  }
  for (int i = 0; i < 45; ++i) w->tick(nullptr);
  std::vector<double> ms;
  PhaseTotals phases;
  int down = 0;
  long hits = 0;
  for (const auto& c : w->characters()) hits -= c->sim.velocity_bound_hits;
  for (auto _ : st) {
    const auto t0 = std::chrono::steady_clock::now();
    measured_tick(*w);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    st.SetIterationTime(s);
    ms.push_back(1e3 * s);
    phases.add(w->last_phases());
    down += fallen_count(*w);
  }
  for (const auto& c : w->characters()) hits += c->sim.velocity_bound_hits;
  phases.report(st);
  // Velocity bounds applied per fallen figure and tick (SimulationSettings): a figure whose
  // joints run at max_joint_rate also runs the most free-flight substeps.
  st.counters["bound_hits"] = down > 0 ? static_cast<double>(hits) / down : 0.0;
  st.counters["characters"] = n;
  st.counters["skirts"] = w->garment_count();
  st.counters["threads"] = pool.size();
  st.counters["fallen"] = static_cast<double>(down) / static_cast<double>(ms.size());
  st.counters["p50_ms"] = percentile(ms, 0.50);
  st.counters["p99_ms"] = percentile(ms, 0.99);
  st.counters["max_ms"] = *std::max_element(ms.begin(), ms.end());
}
BENCHMARK(BM_WorldTickFallen)
    ->ArgNames({"characters", "fallen", "skirts"})
    ->Args({100, 0, 0})
    ->Args({100, 20, 0})
    ->Args({1000, 0, 0})
    ->Args({1000, 100, 0})
    ->Args({1000, 250, 250})
    ->Iterations(30)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);

// The load test's world without the network (docs/loadtest.md; clients/python/kinedyn/
// loadtest.py): n characters on a 2 m grid with random headings, the first `skirts` in a skirt,
// each with the server's synthesizer and reaction generator, and the load test's commands at
// 0.5 per character per second, each half a random action of the model's library (random
// transition and timing) and half a horizontal impulse of 5–40 N·s on a random upper-body
// segment.  After 5 s of that load (150 ticks: the crowd's mix of standing, falling, lying and
// standing-up figures has settled, see the counters) the next 30 ticks are measured, their
// commands still coming.  Deterministic (a fixed seed; commands are drawn on the tick thread
// between ticks): the same ticks every run, so callgrind counts compare builds.  Counters:
// the share of figure-ticks standing (on their feet), falling (fallen, a free body, its fall
// action still playing), down (its fall over, lying as a free body until it has come to rest or
// for ReactionSettings::rest_timeout) and standing_up (the stand-up in the lying regime).
class LoadCommands {
 public:
  LoadCommands(const Model& model, std::shared_ptr<const synth::ActionLibrary> lib, int n)
      : lib_(std::move(lib)), n_(n), rng_(1) {
    for (const auto& e : lib_->entries())
      if (e.fits && e.action) actions_.push_back(e.name);
    for (const char* s : {"chest", "abdomen", "pelvis", "head", "r_upper_arm", "l_upper_arm"})
      segments_.push_back(model.find_segment(s));
  }

  // One tick's share of the commands, queued for the next tick.
  void submit(World& w) {
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (int i = 0; i < n_; ++i) {
      if (u(rng_) >= kRate / 30.0) continue;
      if (u(rng_) < 0.5) {
        ActionRequestCommand c;
        c.character = i + 1;
        c.request.action = actions_[rng_() % actions_.size()];
        c.request.resolved = lib_->find(c.request.action);
        c.request.transition = u(rng_) < 0.5 ? Transition::Blend : Transition::Connect;
        c.request.timing = u(rng_) < 0.5 ? Timing::AfterCurrent : Timing::Immediate;
        w.submit(std::move(c));
      } else {
        const double mag = 5.0 + 35.0 * u(rng_), ang = 2.0 * M_PI * u(rng_);
        ImpulseCommand p;
        p.character = i + 1;
        p.impulse.segment = segments_[rng_() % segments_.size()];
        p.impulse.impulse = Vec3(mag * std::cos(ang), 0.0, mag * std::sin(ang));
        w.submit(p);
      }
    }
  }

 private:
  static constexpr double kRate = 0.5;  // commands per character per second
  std::shared_ptr<const synth::ActionLibrary> lib_;
  std::vector<std::string> actions_;
  std::vector<int> segments_;
  int n_;
  std::mt19937_64 rng_;
};

// Figure-ticks in each phase of a fall (see BM_WorldTickLoad), and how still the figures lying
// down are: their mean pelvis speed and rate, and the share of their ticks that meet the
// reaction generator's rest thresholds (ReactionSettings rest_speed and rest_rate, on the pelvis
// alone): what a figure would need to be put to sleep as physics engines do.
struct FallCensus {
  double standing = 0, falling = 0, down = 0, standing_up = 0;
  double down_speed = 0, down_rate = 0, down_still = 0;
  void add(const World& w) {
    for (const auto& c : w.characters()) {
      if (!c->sim.fell) {
        standing += 1;
      } else if (c->sim.lying) {
        standing_up += 1;
      } else if (c->reactions && c->reactions->progress.fall_phase == FallPhase::Down) {
        down += 1;
        const double v = glm::length(c->sim.body.root_linear_velocity);
        const double r = glm::length(c->sim.body.root_angular_velocity);
        down_speed += v, down_rate += r;
        const ReactionSettings& rs = c->reactions->settings;
        down_still += v < rs.rest_speed && r < rs.rest_rate;
      } else {
        falling += 1;
      }
    }
  }
  void report(benchmark::State& st) const {
    const double all = standing + falling + down + standing_up;
    if (all <= 0) return;
    st.counters["standing"] = standing / all;
    st.counters["falling"] = falling / all;
    st.counters["down"] = down / all;
    st.counters["standing_up"] = standing_up / all;
    if (down <= 0) return;
    st.counters["down_speed"] = down_speed / down;  // m/s
    st.counters["down_rate"] = down_rate / down;    // rad/s
    st.counters["down_still"] = down_still / down;
  }
};

// A digest of the crowd's state after the measured ticks (every character's simulated and
// world state, every skirt's particles), bit for bit: two builds whose digests agree have
// simulated the same crowd (a change meant to save work only, not to change the motion, must
// leave it as it was).  FNV-1a over the bytes, folded to 40 bits so that a double counter (and the
// JSON output's 15 digits: --benchmark_format=json) holds it exactly.
class StateDigest {
 public:
  void add(const void* p, size_t bytes) {
    const auto* b = static_cast<const unsigned char*>(p);
    for (size_t i = 0; i < bytes; ++i) h_ = (h_ ^ b[i]) * 1099511628211ull;
  }
  void add(const BodyState& s) {
    add(&s.root_position, sizeof(Vec3));
    add(&s.root_orientation, sizeof(Quat));
    add(&s.root_linear_velocity, sizeof(Vec3));
    add(&s.root_angular_velocity, sizeof(Vec3));
    add(s.q.data(), sizeof(double) * s.q.size());
    add(s.qd.data(), sizeof(double) * s.qd.size());
  }
  void add(const World& w) {
    for (const auto& c : w.characters()) {
      add(c->sim.body);
      add(c->state);
      add(&c->sim.motion_time, sizeof(double));
      if (c->garment) {
        const ClothState& cs = c->garment->cloth->state;
        add(cs.x.data(), sizeof(Vec3) * cs.x.size());
        add(cs.v.data(), sizeof(Vec3) * cs.v.size());
      }
    }
  }
  double value() const { return static_cast<double>((h_ ^ (h_ >> 40)) & ((1ull << 40) - 1)); }

 private:
  std::uint64_t h_ = 14695981039346656037ull;
};

void BM_WorldTickLoad(benchmark::State& st) {
  const int n = static_cast<int>(st.range(0));
  const int skirts = static_cast<int>(st.range(1));
  ThreadPool pool(fallen_threads());
  WorldSettings s;  // the server's: idle characters rest
  s.max_characters = n;
  World w(1, "load", s, &pool);
  const auto lib = actions().for_model(humanoid())->current();
  const int side = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(n))));
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> heading(-M_PI, M_PI);
  for (int i = 0; i < n; ++i) {
    const Vec3 at(2.0 * (i % side), 0.0, 2.0 * (i / side));
    SpawnResult r =
        build_character(factory(), i + 1, humanoid(), at, heading(rng), i < skirts ? "skirt" : "");
    if (!r.character) std::abort();
    r.character->synth =
        std::make_unique<CharacterSynth>(*humanoid(), lib->find("still"), lib->longest_action());
    w.submit(SpawnCommand{std::move(r.character)});
  }
  w.tick(nullptr);
  LoadCommands commands(*humanoid(), lib, n);
  for (int i = 0; i < 150; ++i) {
    commands.submit(w);
    w.tick(nullptr);
  }
  std::vector<double> ms;
  PhaseTotals phases;
  FallCensus census;
  for (auto _ : st) {
    commands.submit(w);
    const auto t0 = std::chrono::steady_clock::now();
    measured_tick(w);
    const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    st.SetIterationTime(sec);
    ms.push_back(1e3 * sec);
    phases.add(w.last_phases());
    census.add(w);
  }
  phases.report(st);
  census.report(st);
  StateDigest digest;
  digest.add(w);
  st.counters["state_digest"] = digest.value();
  st.counters["characters"] = n;
  st.counters["skirts"] = w.garment_count();
  st.counters["threads"] = pool.size();
  st.counters["p50_ms"] = percentile(ms, 0.50);
  st.counters["p99_ms"] = percentile(ms, 0.99);
  st.counters["max_ms"] = *std::max_element(ms.begin(), ms.end());
}
BENCHMARK(BM_WorldTickLoad)
    ->ArgNames({"characters", "skirts"})
    ->Args({100, 25})
    ->Args({250, 62})
    ->Args({500, 125})
    ->Args({1000, 250})
    ->Iterations(30)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);

// The same step on the calling thread only (what one core does).
void BM_WorldTickOneThread(benchmark::State& st) {
  const int n = static_cast<int>(st.range(0));
  auto w = populated(n, nullptr);
  for (auto _ : st) w->tick(nullptr);
  st.counters["characters"] = n;
}
BENCHMARK(BM_WorldTickOneThread)->Arg(100)->Unit(benchmark::kMillisecond);

// A tick with an impulse for every tenth character (as a fight does).
void BM_WorldTickWithCommands(benchmark::State& st) {
  const int n = static_cast<int>(st.range(0));
  ThreadPool pool(kThreads);
  auto w = populated(n, &pool);
  for (auto _ : st) {
    st.PauseTiming();  // commands are built on request threads, not on the tick
    for (int i = 1; i <= n; i += 10) {
      ImpulseCommand p;
      p.character = i;
      p.impulse.segment = 1;
      p.impulse.impulse = Vec3(1.0, 0.0, 0.0);
      w->submit(p);
    }
    st.ResumeTiming();
    w->tick(nullptr);
  }
  st.counters["characters"] = n;
}
BENCHMARK(BM_WorldTickWithCommands)->Arg(250)->Iterations(20)->Unit(benchmark::kMillisecond);

// Encoding one frame of n characters (once per subscription kind and tick).
void BM_FrameEncode(benchmark::State& st) {
  const int n = static_cast<int>(st.range(0));
  const bool quantized = st.range(1) != 0;
  auto w = populated(n, nullptr);
  w->tick(nullptr);  // a steady frame: no spawn events
  net::SubscriptionKind kind;
  kind.encoding =
      quantized ? kinedyn::v1::POSE_ENCODING_QUANTIZED : kinedyn::v1::POSE_ENCODING_FULL;
  net::FrameEncoder encoder(kind);
  std::string bytes;
  for (auto _ : st) {
    encoder.encode(*w, bytes);
    benchmark::DoNotOptimize(bytes.data());
  }
  st.counters["bytes_per_character"] = static_cast<double>(bytes.size()) / n;
  st.SetLabel(quantized ? "quantized" : "full");
}
BENCHMARK(BM_FrameEncode)
    ->Args({100, 1})
    ->Args({1000, 1})
    ->Args({1000, 0})
    ->Unit(benchmark::kMicrosecond);

// The frame `kinedyn view` subscribes to (issue 9), of 20 characters in skirts: full poses, the
// target motion, diagnostics, tessellated cloth as float32 (arg 0) or quantized (arg 1, the
// viewer's default: 8 bytes a vertex).
void BM_FrameEncodeViewer(benchmark::State& st) {
  const bool quantized = st.range(0) != 0;
  auto w = populated(20, nullptr, 20);
  w->tick(nullptr);
  w->tick(nullptr);  // the triangles went in the first frame; steady frames from here
  net::SubscriptionKind kind;
  kind.encoding = kinedyn::v1::POSE_ENCODING_FULL;
  kind.cloth = kinedyn::v1::CLOTH_DETAIL_TESSELLATED;
  kind.diagnostics = true;
  kind.target = true;
  kind.cloth_encoding =
      quantized ? kinedyn::v1::CLOTH_ENCODING_QUANTIZED : kinedyn::v1::CLOTH_ENCODING_FULL;
  net::FrameEncoder encoder(kind);
  std::string bytes;
  encoder.encode(*w, bytes);  // the first frame carries the triangles
  for (auto _ : st) {
    encoder.encode(*w, bytes);
    benchmark::DoNotOptimize(bytes.data());
  }
  st.counters["frame_bytes"] = static_cast<double>(bytes.size());
  st.SetLabel(quantized ? "cloth quantized" : "cloth float32");
}
BENCHMARK(BM_FrameEncodeViewer)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

// A subscriber whose writes complete at once: the hub's cost without a network.
class InstantStream final : public net::FrameStream {
 public:
  InstantStream() : FrameStream(8, false) {}
  std::uint64_t bytes = 0;

 private:
  void start_write(const grpc::ByteBuffer* b) override {
    bytes += b->Length();
    write_done(true);
  }
  void start_finish(grpc::Status) override {}
};

// One tick of n characters with K subscribers of one kind: step, encode once, offer K times.
void BM_WorldTickWithSubscribers(benchmark::State& st) {
  const int n = static_cast<int>(st.range(0));
  const int k = static_cast<int>(st.range(1));
  ThreadPool pool(kThreads);
  auto w = populated(n, &pool);
  auto hub =
      std::make_shared<net::WorldHub>(1, k, std::make_shared<net::FrameBufferPool>(), nullptr);
  std::vector<std::shared_ptr<InstantStream>> streams;
  for (int i = 0; i < k; ++i) {
    streams.push_back(std::make_shared<InstantStream>());
    net::SubscriptionKind kind;
    kind.encoding = kinedyn::v1::POSE_ENCODING_QUANTIZED;
    streams.back()->set_kind(kind);
    if (!hub->add(streams.back()).ok()) st.SkipWithError("subscriber limit");
  }
  for (auto _ : st) w->tick(hub.get());
  st.counters["characters"] = n;
  st.counters["subscribers"] = k;
  st.counters["encodings_per_tick"] =
      static_cast<double>(hub->frames_encoded()) / static_cast<double>(st.iterations());
}
BENCHMARK(BM_WorldTickWithSubscribers)
    ->Args({250, 1})
    ->Args({250, 16})
    ->Iterations(20)
    ->Unit(benchmark::kMillisecond);

}  // namespace
