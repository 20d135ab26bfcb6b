// Clip sampling, the per-tick read of the desired motion (goal: one sample <= 0.5 µs on the
// reference machine), and for scale the offline import of a clip.
#include <benchmark/benchmark.h>

#include <string>

#include "core/common/data_dir.hpp"
#include "core/motion/clip.hpp"
#include "core/motion/clip_import.hpp"

namespace {

using namespace kinedyn;

const std::string kWalk = kinedyn::data_dir() + "/mocap/cmu/02_01.bvh";

const Clip& walk() {
  static const Clip c = [] {
    ImportOptions o;
    o.skip_frames = 1;
    return import_clip(kWalk, o).clip;
  }();
  return c;
}

/// One full sample: root position, orientation and their first two derivatives, and the 39
/// joint angles, rates and accelerations, at times that wander through the clip.
void BM_ClipSample(benchmark::State& state) {
  const Clip& c = walk();
  ClipSample s = ClipSample::for_clip(c);
  double t = 0.0;
  for (auto _ : state) {
    sample_clip(c, t, s);
    benchmark::DoNotOptimize(s.qdd.data());
    benchmark::DoNotOptimize(s.root_angular_acceleration);
    t += 0.0123;
    if (t > c.t_total) t -= c.t_total;
  }
}
BENCHMARK(BM_ClipSample);

/// What the tracking controller asks per DOF and tick besides the sample.
void BM_NextExtremumAllCoordinates(benchmark::State& state) {
  const Clip& c = walk();
  double t = 0.0;
  for (auto _ : state) {
    double sum = 0.0;
    for (int k = 0; k < c.extremum_coordinate_count(); ++k) sum += next_extremum(c, k, t);
    benchmark::DoNotOptimize(sum);
    t += 0.0123;
    if (t > c.t_total) t -= c.t_total;
  }
}
BENCHMARK(BM_NextExtremumAllCoordinates);

void BM_ImportCmuWalk(benchmark::State& state) {
  ImportOptions o;
  o.skip_frames = 1;
  for (auto _ : state) benchmark::DoNotOptimize(import_clip(kWalk, o).clip.frame_count);
}
BENCHMARK(BM_ImportCmuWalk)->Unit(benchmark::kMillisecond);

}  // namespace
