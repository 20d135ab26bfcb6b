// The motion synthesizer (dissertation 3.4): its per-character step (goal <= 3 µs median: it
// runs for every character every tick) and the generation of a connective action (goal
// <= 50 µs: a reaction or a CONNECT transition does it inside a tick).  The connective
// benchmarks run twice: built:0 generates the keyframed trajectories (what a CONNECT
// transition copies into the target motion), built:1 also fits the clip's splines and
// quaternion B-spline (build_clip) so that it can be sampled on its own.  For scale, the
// baking of a whole blend transition (which ends in one build_clip of the target motion).
#include <benchmark/benchmark.h>

#include <memory>

#include "core/common/data_dir.hpp"
#include "core/synth/action_library.hpp"
#include "core/synth/synthesizer.hpp"

namespace {

using namespace kinedyn;
using namespace kinedyn::synth;

constexpr double kDt = 1.0 / 30.0;

const std::shared_ptr<const ActionLibrary>& library() {
  static const auto lib = load_action_library(
      std::make_shared<const Model>(load_model_file(kinedyn::data_dir() + "/models/humanoid.json")),
      kinedyn::data_dir());
  return lib;
}

/// A tick without a transition: the character is inside an action with a request queued
/// behind it (the usual state of a fighting character).
void BM_SynthesizerStep(benchmark::State& state) {
  const auto& lib = library();
  const Model& model = *lib->model();
  SynthesizerState s(model, lib->longest_action());
  SynthesizerWorkspace ws(model);
  double m = 0.0;
  start_synthesizer(model, s, ws, lib->find("still"), m);
  SynthRequest r;
  r.action = lib->find("kick");
  request_action(model, s, ws, r, m);
  for (auto _ : state) {
    clear_events(s);
    synthesizer_step(model, s, ws, m);
    benchmark::DoNotOptimize(m);
    m += 1e-9;  // stays inside still, before its terminal phase
    if (m > 1.0) m = 0.0;
  }
}
BENCHMARK(BM_SynthesizerStep);

/// Ticks of a chain that never ends (still → step_forward → still → kick → ...), each action
/// requested when the one before starts: the per-tick cost with its transitions averaged in.
void BM_SynthesizerStepWithTransitions(benchmark::State& state) {
  const auto& lib = library();
  const Model& model = *lib->model();
  SynthesizerState s(model, lib->longest_action());
  SynthesizerWorkspace ws(model);
  double m = 0.0;
  start_synthesizer(model, s, ws, lib->find("still"), m);
  const char* chain[] = {"step_forward", "still", "kick", "still"};
  int next = 0;
  const Transition mode = state.range(0) ? Transition::Connect : Transition::Blend;
  for (auto _ : state) {
    if (s.queue_size == 0) {
      SynthRequest r;
      r.action = lib->find(chain[next++ % 4]);
      r.transition = mode;
      request_action(model, s, ws, r, m);
    }
    clear_events(s);
    synthesizer_step(model, s, ws, m);
    m = std::min(m + kDt, target_motion(s).t_total);
  }
  state.counters["transitions"] = static_cast<double>(s.transitions);
}
BENCHMARK(BM_SynthesizerStepWithTransitions)->Arg(0)->Arg(1)->ArgNames({"connect"});

/// A protective-step-sized connective action: from the still posture, the left foot 0.25 m
/// back and the pelvis 0.12 m back (as eqs. 3.7–3.8 would ask), both feet at rest.
void BM_ConnectiveActionStep(benchmark::State& state) {
  const auto& lib = library();
  const Model& model = *lib->model();
  ConnectiveWorkspace ws(model);
  ConnectiveInput in;
  in.from = BodyState::standing(model);
  step_terminal_posture(model, in.from, in.from, LimbId::LeftLeg,
                        Vec3(0.0, model.standing_root_height - 0.03, -0.12), Quat(1, 0, 0, 0),
                        Vec3(0.09, 0.0, -0.25), 0.0, ws, in.to);
  in.next = &lib->find("still")->profile;
  ConnectiveOptions o;
  o.build =
      state.range(0) != 0;  // 0: what a CONNECT transition generates; 1: a clip ready to sample
  Clip out;
  for (auto _ : state) {
    const ConnectiveResult r = generate_connective_action(model, in, o, ws, out);
    benchmark::DoNotOptimize(r.duration);
  }
  state.counters["frames"] = out.frame_count;
}
BENCHMARK(BM_ConnectiveActionStep)->Arg(0)->Arg(1)->ArgNames({"built"});

/// A CONNECT transition's connective action between two postures with both feet supporting
/// (the squat's deepest posture back to still).
void BM_ConnectiveActionPosture(benchmark::State& state) {
  const auto& lib = library();
  const Model& model = *lib->model();
  ConnectiveWorkspace ws(model);
  ConnectiveInput in;
  const Clip& squat = lib->find("squat")->clip;
  ClipSample s = ClipSample::for_clip(squat);
  sample_clip(squat, 1.5, s);
  in.from = BodyState::standing(model);
  in.from.root_position = s.root_position;
  in.from.root_orientation = s.root_orientation;
  in.from.q = s.q;
  in.to = BodyState::standing(model);
  in.next = &lib->find("still")->profile;
  ConnectiveOptions o;
  o.build =
      state.range(0) != 0;  // 0: what a CONNECT transition generates; 1: a clip ready to sample
  Clip out;
  for (auto _ : state) {
    const ConnectiveResult r = generate_connective_action(model, in, o, ws, out);
    benchmark::DoNotOptimize(r.duration);
  }
  state.counters["frames"] = out.frame_count;
}
BENCHMARK(BM_ConnectiveActionPosture)->Arg(0)->Arg(1)->ArgNames({"built"});

/// For scale: baking a BLEND transition (eqs. 3.2–3.4) into a new target motion, still →
/// step_forward (held feet solved by IK in every frame of the step's support).
void BM_BlendTransitionBake(benchmark::State& state) {
  const auto& lib = library();
  const Model& model = *lib->model();
  BlendWorkspace ws(model);
  const Clip& a = lib->find("still")->clip;
  const Action& b = *lib->find("step_forward");
  BlendParams bp;
  bp.start = a.t_total - a.t_term;
  bp.fade_end = a.t_total;
  bp.fade = a.t_term;
  bp.t_init = b.clip.t_init;
  bp.hold_until = a.t_total;
  Clip out;
  for (auto _ : state) {
    bake_blend(model, a, b, Placement2D{}, bp, ws, out);
    benchmark::DoNotOptimize(out.frame_count);
  }
}
BENCHMARK(BM_BlendTransitionBake);

}  // namespace

BENCHMARK_MAIN();
