#include "core/sim/clip_run.hpp"

#include <ctime>
#include <string>

#include "core/common/error.hpp"
#include "core/motion/clip_state.hpp"

namespace kinedyn {

namespace {

BodyState state_of(const Model& m, const ClipSample& s) {
  BodyState b = BodyState::standing(m);
  assign_state(s, b);
  return b;
}

// This thread's CPU time: a step's cost without the time the OS gave other processes (on a
// shared 2-core machine the wall clock of one step is mostly preemption).
double thread_cpu_us() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e6 + ts.tv_nsec * 1e-3;
}

}  // namespace

std::vector<RunFrame> run_clip(const Model& model, const RunInput& in) {
  if (!in.clip) throw Error("run_clip: no clip");
  const Clip& clip = *in.clip;
  check_clip_fits(
      clip,
      [&] {
        std::vector<std::string> names;
        for (const auto& d : model.dofs) names.push_back(d.name);
        return names;
      }(),
      model.name);
  if (!(in.hand_load_kg >= 0.0) || !is_finite(in.hand_load_kg))
    throw Error("hand load must be finite and >= 0 kg");
  const int frames = in.frames < 0 ? clip.frame_count - 1 : in.frames;
  // Every impulse is checked before the run starts: one that could never be applied is an error,
  // not a silently skipped push.
  for (const TimedImpulse& imp : in.impulses) {
    if (imp.segment < 0 || imp.segment >= static_cast<int>(model.segments.size()))
      throw Error("impulse segment " + std::to_string(imp.segment) + " does not exist in model '" +
                  model.name + "' (" + std::to_string(model.segments.size()) + " segments)");
    if (imp.frame < 0 || imp.frame >= frames)
      throw Error("impulse frame " + std::to_string(imp.frame) + " is outside the run's " +
                  std::to_string(frames) + " frames");
    if (!is_finite(imp.local_point)) throw Error("impulse point must be finite");
  }

  CharacterSimulation sim(model);
  SimulationWorkspace ws(model);
  ClipSample smp = ClipSample::for_clip(clip);
  sample_clip(clip, 0.0, smp);
  sim.body = state_of(model, smp);
  if (in.hand_load_kg > 0)
    for (const char* hand : {"r_hand", "l_hand"})
      sim.loads.add_load(
          model, Load{model.find_segment(hand), in.hand_load_kg / 2, Vec3(0.0, -0.08, 0.0)});

  CollisionPipeline collisions;
  collisions.reserve(model, 1, 256);  // the first step allocates nothing either
  Kinematics k(model);
  std::vector<RunFrame> out;
  out.reserve(frames);
  for (int f = 0; f < frames; ++f) {
    const double start = thread_cpu_us();
    for (const TimedImpulse& imp : in.impulses) {
      if (imp.frame != f) continue;
      forward_kinematics(model, sim.body, k);
      update_anchors(model, clip, sim.motion_time, k, sim.tracking);
      apply_external_impulse(model, sim, imp.segment, world_point(k, imp.segment, imp.local_point),
                             imp.impulse, ws);
    }
    simulate_step(model, clip, in.settings, sim, ws);
    forward_kinematics(model, sim.body, k);
    CollisionFigure fig;
    fig.model = &model;
    fig.state = &sim.body;
    fig.loads = &sim.loads;
    fig.kinematics = &k;
    int segs[8];
    const int ns = supporting_segments(model, sim, segs, 8);
    for (int i = 0; i < ns && fig.support.count < SupportingSegments::kMax; ++i)
      fig.support.add(segs[i]);
    collisions.step(std::span<const CollisionFigure>(&fig, 1));
    const double end = thread_cpu_us();

    RunFrame r;
    r.step_us = end - start;
    r.time = sim.motion_time;
    r.state = sim.body;
    sample_clip(clip, sim.motion_time, smp);
    r.desired = state_of(model, smp);
    r.regime = sim.regime;
    const ControlDiagnostics& d = ws.diagnostics;
    r.passive = d.passive;
    r.arms = d.arms, r.back = d.back, r.pelvis = d.pelvis;
    r.torque = d.torque, r.stress = d.stress, r.tau_max = d.tau_max, r.tau_min = d.tau_min;
    r.delta_passive = d.delta_passive, r.delta_arms = d.delta_arms;
    r.delta_back = d.delta_back, r.delta_pelvis = d.delta_pelvis;
    r.max_stress_ratio = d.max_stress_ratio;
    r.stressed_dofs = d.stressed_dofs;
    r.supported = d.supported;
    r.balanced = d.balanced_output;
    r.zmp = d.zmp;
    r.mmp = d.mmp;
    const auto& poly = ws.dynamic.output_balance.polygon;
    r.support_polygon.assign(poly.vertices.begin(), poly.vertices.begin() + poly.count);
    out.push_back(std::move(r));
  }
  return out;
}

}  // namespace kinedyn
