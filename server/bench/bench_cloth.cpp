// The whole skirt frame of 4.5 (Table 4.1): 3 substeps of dynamics, collision with the body,
// smoothing (normal and edge length control) and tessellation into 1,944 triangles, on the
// default humanoid doing a kick-like motion.  Goal on this machine: <= 50 µs median per frame.
// Also each stage alone, PN-only smoothing and RK4.
#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>
#include <numbers>

#include "core/cloth/cloth_collision.hpp"
#include "core/cloth/cloth_integrator.hpp"
#include "core/cloth/cloth_simulation.hpp"
#include "core/cloth/skirt.hpp"
#include "core/cloth/stretch_constraint.hpp"
#include "core/kinematics/forward_kinematics.hpp"

using namespace kinedyn;

namespace {

/// One second of a repeated front kick (right hip flexing to 80°, the knee bending and
/// extending), with the pelvis swaying: the body frames precomputed so that only cloth is
/// timed.
struct KickMotion {
  Model model = default_humanoid();
  std::vector<ClothBodyFrame> frames;

  KickMotion() {
    Kinematics k(model);
    const int hip = model.find_dof("r_hip_x"), knee = model.find_dof("r_knee_x"),
              other_knee = model.find_dof("l_knee_x");
    for (int f = 0; f < 30; ++f) {
      const double phase = 2.0 * std::numbers::pi * f / 30.0;
      BodyState s = BodyState::standing(model);
      s.q[hip] = -0.7 * (1.0 - std::cos(phase));  // to -80° and back
      s.q[knee] = 0.9 * std::sin(0.5 * phase) * std::sin(0.5 * phase) * (1.0 + std::cos(phase));
      s.q[other_knee] = 0.15 * (1.0 - std::cos(phase));
      s.root_position.y -= 0.03 * (1.0 - std::cos(phase));
      s.root_orientation = glm::angleAxis(-0.15 * (1.0 - std::cos(phase)), Vec3(1, 0, 0));
      forward_kinematics(model, s, k);
      frames.emplace_back();
      capture_body_frame(model, k, frames.back());
    }
  }
};

const KickMotion& kick() {
  static const KickMotion m;
  return m;
}

std::unique_ptr<ClothSimulation> make_sim(SmoothingMode mode, ClothIntegrator integrator) {
  const KickMotion& motion = kick();
  auto skirt = std::make_shared<const ClothModel>(
      make_skirt(motion.model, standing_body_frame(motion.model)));
  ClothStepSettings st;
  st.integrator = integrator;
  SmoothingSettings sm;
  sm.mode = mode;
  auto sim =
      std::make_unique<ClothSimulation>(skirt, st, sm, TessellationOptions{}, motion.frames[0]);
  for (int f = 0; f < 60; ++f) advance_cloth(*sim, motion.frames[f % 30]);  // settle
  return sim;
}

void skirt_frame(benchmark::State& state, SmoothingMode mode, ClothIntegrator integrator) {
  auto sim = make_sim(mode, integrator);
  const auto& frames = kick().frames;
  long f = 0;
  for (auto _ : state) {
    advance_cloth(*sim, frames[f++ % 30]);
    benchmark::DoNotOptimize(sim->surface.positions.data());
  }
  state.counters["particles"] = sim->model->particle_count();
  state.counters["rendered_triangles"] = static_cast<double>(sim->surface.triangles.size());
}

void BM_SkirtFrame_Proposed_Euler(benchmark::State& s) {
  skirt_frame(s, SmoothingMode::Proposed, ClothIntegrator::Euler);
}
void BM_SkirtFrame_PnOnly_Euler(benchmark::State& s) {
  skirt_frame(s, SmoothingMode::PnOnly, ClothIntegrator::Euler);
}
void BM_SkirtFrame_Proposed_RK4(benchmark::State& s) {
  skirt_frame(s, SmoothingMode::Proposed, ClothIntegrator::RungeKutta4);
}

/// The stages alone, on the state of a frame of the kick (re-run from the same state).
void BM_SkirtStage_Integration(benchmark::State& state) {
  auto sim = make_sim(SmoothingMode::Proposed, ClothIntegrator::Euler);
  const ClothState start = sim->state;
  for (auto _ : state) {
    sim->state.x = start.x, sim->state.v = start.v;
    for (int k = 0; k < 3; ++k)
      integrate_substep(*sim->model, sim->step, k / 3.0, (k + 1) / 3.0, sim->state, sim->workspace);
    benchmark::DoNotOptimize(sim->state.x.data());
  }
}

void BM_SkirtStage_Collision(benchmark::State& state) {
  auto sim = make_sim(SmoothingMode::Proposed, ClothIntegrator::Euler);
  const ClothState start = sim->state;
  const ClothBodyFrame& body = kick().frames[59 % 30];
  for (size_t c = 0; c < body.capsules.size(); ++c) sim->workspace.capsules[c] = body.capsules[c];
  CollisionReport r;
  for (auto _ : state) {
    sim->state.x = start.x, sim->state.v = start.v;
    for (int k = 0; k < 3; ++k)  // as step_cloth does: faces at the last substep only
      collide_cloth(*sim->model, sim->step, sim->state, sim->workspace, r, k == 2);
    benchmark::DoNotOptimize(sim->state.x.data());
  }
}

/// The inputs each stage meets in real frames: one second of the kick after the settling
/// (30 frames x 3 substeps), recorded as advance_cloth goes.  The stage benchmarks above
/// re-run a single state: their collision input is a state the frame has already collided
/// (less work than after an integration substep, 65 k against 85 k Ir per frame), every
/// iteration meets the same data (so the processor learns its branches), and the stretch
/// constraint is in none of them.  The *_Frames variants cycle through these, so that with
/// smoothing and the rest of step_cloth they add up to the whole frame.
struct RecordedSubsteps {
  struct Substep {
    ClothState after_integration;              // what the stretch constraint meets
    ClothState after_stretch;                  // what the collision meets
    std::vector<BodyCapsule> capsules;         // at the substep's end
    std::vector<Vec3> capsule_v0, capsule_v1;  // their end points' velocities over the frame
    bool faces = false;
  };
  std::unique_ptr<ClothSimulation> sim = make_sim(SmoothingMode::Proposed, ClothIntegrator::Euler);
  std::vector<Substep> substeps;

  RecordedSubsteps() {
    const auto& frames = kick().frames;
    ClothSimulation& s = *sim;
    const ClothModel& m = *s.model;
    ClothWorkspace& ws = s.workspace;
    for (int f = 0; f < 30; ++f) {
      const ClothBodyFrame& begin = s.previous_body;
      const ClothBodyFrame& end = frames[(60 + f) % 30];
      // step_cloth's substeps, recorded between the stages.
      for (size_t k = 0; k < m.attachments.size(); ++k) {
        ws.pin_begin[k] = attachment_target(m.attachments[k], begin);
        ws.pin_end[k] = attachment_target(m.attachments[k], end);
      }
      for (size_t c = 0; c < end.capsules.size(); ++c) {
        ws.capsule_v0[c] = (end.capsules[c].p0 - begin.capsules[c].p0) / s.step.frame_dt;
        ws.capsule_v1[c] = (end.capsules[c].p1 - begin.capsules[c].p1) / s.step.frame_dt;
      }
      for (int k = 0; k < s.step.substeps; ++k) {
        const double s1 = static_cast<double>(k + 1) / s.step.substeps;
        integrate_substep(m, s.step, static_cast<double>(k) / s.step.substeps, s1, s.state, ws);
        Substep rec;
        rec.after_integration = s.state;
        constrain_elongated_edges(m, ws.stretch, s.step.stretch_iterations, s.state.x, s.state.v);
        rec.after_stretch = s.state;
        for (size_t c = 0; c < end.capsules.size(); ++c)
          ws.capsules[c] = lerp_capsule(begin.capsules[c], end.capsules[c], s1);
        rec.capsules = ws.capsules;
        rec.capsule_v0 = ws.capsule_v0, rec.capsule_v1 = ws.capsule_v1;
        rec.faces = k + 1 == s.step.substeps;
        CollisionReport r;
        collide_cloth(m, s.step, s.state, ws, r, rec.faces);
        substeps.push_back(std::move(rec));
      }
      resmooth_cloth(s);
      s.previous_body = end;
    }
  }
};

/// The stretch constraint (3 substeps x 2 Gauss–Seidel passes per frame) on the recorded
/// states: one iteration is one frame's three substeps.
void BM_SkirtStage_Stretch_Frames(benchmark::State& state) {
  RecordedSubsteps rec;
  ClothSimulation& s = *rec.sim;
  size_t next = 0;
  for (auto _ : state) {
    for (int k = 0; k < 3; ++k, next = (next + 1) % rec.substeps.size()) {
      const ClothState& in = rec.substeps[next].after_integration;
      s.state.x = in.x, s.state.v = in.v;
      constrain_elongated_edges(*s.model, s.workspace.stretch, s.step.stretch_iterations, s.state.x,
                                s.state.v);
    }
    benchmark::DoNotOptimize(s.state.x.data());
  }
}

/// The collision on the recorded states after each substep's stretch constraint (faces at
/// the last substep), with that substep's capsules: one iteration is one frame's three.
void BM_SkirtStage_Collision_Frames(benchmark::State& state) {
  RecordedSubsteps rec;
  ClothSimulation& s = *rec.sim;
  size_t next = 0;
  CollisionReport r;
  for (auto _ : state) {
    for (int k = 0; k < 3; ++k, next = (next + 1) % rec.substeps.size()) {
      const RecordedSubsteps::Substep& in = rec.substeps[next];
      s.state.x = in.after_stretch.x, s.state.v = in.after_stretch.v;
      s.state.in_contact = in.after_stretch.in_contact;
      s.state.contact_normal = in.after_stretch.contact_normal;
      s.workspace.capsules = in.capsules;
      s.workspace.capsule_v0 = in.capsule_v0, s.workspace.capsule_v1 = in.capsule_v1;
      collide_cloth(*s.model, s.step, s.state, s.workspace, r, in.faces);
    }
    benchmark::DoNotOptimize(s.state.x.data());
  }
}

void smoothing_stage(benchmark::State& state, SmoothingMode mode) {
  auto sim = make_sim(mode, ClothIntegrator::Euler);
  for (auto _ : state) {
    resmooth_cloth(*sim);
    benchmark::DoNotOptimize(sim->surface.positions.data());
  }
  int shortened = 0;
  for (const EdgeControl& e : sim->smoothing_workspace.edge) shortened += e.shortened ? 1 : 0;
  state.counters["shortened_edges"] = mode == SmoothingMode::Proposed ? shortened : 0;
}

void BM_SkirtStage_Smoothing_Proposed(benchmark::State& s) {
  smoothing_stage(s, SmoothingMode::Proposed);
}
void BM_SkirtStage_Smoothing_PnOnly(benchmark::State& s) {
  smoothing_stage(s, SmoothingMode::PnOnly);
}

}  // namespace

BENCHMARK(BM_SkirtFrame_Proposed_Euler);
// A fixed count, for instruction counts under callgrind (tools/cloth_callgrind.sh).
BENCHMARK(BM_SkirtFrame_Proposed_Euler)->Iterations(90);
BENCHMARK(BM_SkirtFrame_PnOnly_Euler);
BENCHMARK(BM_SkirtFrame_Proposed_RK4);
BENCHMARK(BM_SkirtStage_Integration);
BENCHMARK(BM_SkirtStage_Collision);
BENCHMARK(BM_SkirtStage_Stretch_Frames);
BENCHMARK(BM_SkirtStage_Collision_Frames);
BENCHMARK(BM_SkirtStage_Smoothing_Proposed);
BENCHMARK(BM_SkirtStage_Smoothing_PnOnly);
