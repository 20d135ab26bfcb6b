// Controller + simulator step for one character (issue 4; dissertation Table 2.1): the squat of
// 2.6 stepped frame by frame, tracking control only, and with dynamic control under the 15 kg
// load of condition (c).  Goal on this machine: median <= 15 µs, max <= 60 µs per step.  The
// run restarts from the clip's first frame every 89 steps (the restart is not timed).
//
// Each step is timed by the steady clock (about 30 ns a call here; this thread's CPU clock is a
// system call costing 1.4 µs in this VM, which would have been most of what it measured): the
// reported time is the mean wall time of a step, and the counter max_us the slowest single step
// of the run.  On a shared machine the wall time includes what the OS gave other processes:
// quote Time and max_us from a quiet machine, the CPU column (process CPU time over the batch)
// under load.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <string>

#include "core/action/keyframed_action.hpp"
#include "core/common/data_dir.hpp"
#include "core/sim/character_simulation.hpp"

namespace {

using namespace kinedyn;

double now_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

const Model& humanoid() {
  static const Model m = load_model_file(kinedyn::data_dir() + "/models/humanoid.json");
  return m;
}

const Clip& squat() {
  static const Clip c =
      load_keyframed_action(kinedyn::data_dir() + "/actions/squat.json", humanoid());
  return c;
}

void restart(const Model& m, const Clip& clip, double load_kg, ClipSample& smp,
             CharacterSimulation& sim) {
  sim = CharacterSimulation(m);
  sample_clip(clip, 0.0, smp);
  sim.body.root_position = smp.root_position;
  sim.body.root_orientation = smp.root_orientation;
  sim.body.q = smp.q;
  sim.body.qd = smp.qd;
  if (load_kg > 0)
    for (const char* hand : {"r_hand", "l_hand"})
      sim.loads.add_load(m, Load{m.find_segment(hand), load_kg / 2, Vec3(0.0, -0.08, 0.0)});
}

void run(benchmark::State& st, bool dynamic_control, double load_kg) {
  const Model& m = humanoid();
  const Clip& clip = squat();
  SimulationSettings settings;
  settings.dynamic_control = dynamic_control;
  CharacterSimulation sim(m);
  SimulationWorkspace ws(m);
  ClipSample smp = ClipSample::for_clip(clip);
  restart(m, clip, load_kg, smp, sim);
  int frame = 0;
  double max_seconds = 0.0;
  for (auto _ : st) {
    const double start = now_seconds();
    simulate_step(m, clip, settings, sim, ws);
    benchmark::DoNotOptimize(sim.body.q.data());
    const double step = now_seconds() - start;
    st.SetIterationTime(step);
    max_seconds = std::max(max_seconds, step);
    if (++frame == clip.frame_count - 1) {
      restart(m, clip, load_kg, smp, sim);
      frame = 0;
    }
  }
  st.counters["max_us"] = 1e6 * max_seconds;
}

void BM_CharacterStep_TrackingOnly(benchmark::State& st) { run(st, false, 0.0); }
void BM_CharacterStep_DynamicControl_15kg(benchmark::State& st) { run(st, true, 15.0); }
void BM_CharacterStep_DynamicControl_19kg(benchmark::State& st) { run(st, true, 19.0); }

}  // namespace

BENCHMARK(BM_CharacterStep_TrackingOnly)->UseManualTime()->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_CharacterStep_DynamicControl_15kg)->UseManualTime()->Unit(benchmark::kMicrosecond);
// Many stressed joints and the figure tipping over: the expensive case of Table 2.1.
BENCHMARK(BM_CharacterStep_DynamicControl_19kg)->UseManualTime()->Unit(benchmark::kMicrosecond);
