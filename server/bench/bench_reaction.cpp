// The reaction generator's check per character step (dissertation 3.5: "on each time step,
// after the dynamic control is performed, the conditions are checked"), part of issue 5's
// goal of <= 3 µs median for synthesizer + reaction check per character step.
#include <benchmark/benchmark.h>

#include <string>

#include "core/common/data_dir.hpp"
#include "core/reaction/reaction_generator.hpp"

namespace {

using namespace kinedyn;

const Model& humanoid() {
  static const Model m = load_model_file(kinedyn::data_dir() + "/models/humanoid.json");
  return m;
}

struct Figure {
  const Model& model = humanoid();
  CharacterSimulation sim{model};
  SimulationWorkspace ws{model};
  ReactionState state{model};
  Figure() {
    forward_kinematics(model, sim.body, ws.kin);
    for (LimbId l : {LimbId::RightLeg, LimbId::LeftLeg}) {
      LimbAnchor& a = sim.tracking.anchors[static_cast<int>(l)];
      a.active = true;
      a.position = ws.kin.origin[model.limb(l).segments[2]];
      a.orientation = ws.kin.rotation[model.limb(l).segments[2]];
    }
    ws.diagnostics.stress.setZero();
  }
};

/// The common case: a standing figure that sways a little, nothing fires (conditions of eqs.
/// 3.6 and 3.9 and the recovery timers of 3.5.3 over all 39 DOFs).
void BM_ReactionCheckQuiet(benchmark::State& st) {
  Figure f;
  const ReactionSettings s;
  double t = 0.0;
  for (auto _ : st) {
    t += 1.0 / 30.0;
    f.sim.body.root_linear_velocity = Vec3(0.05 * std::sin(t), 0.0, 0.1 * std::cos(t));
    const ReactionDecision d = check_reactions(f.model, s, f.sim, f.ws, 1.0 / 30.0, f.state);
    benchmark::DoNotOptimize(d.kind);
  }
}
BENCHMARK(BM_ReactionCheckQuiet);

/// The step that fires a protective step: flying foot and the targets of eqs. 3.7–3.8.
void BM_ReactionCheckProtectiveStep(benchmark::State& st) {
  Figure f;
  const ReactionSettings s;
  for (auto _ : st) {
    f.state.has_previous = true;
    f.state.previous_root_velocity = Vec3(0.0);
    f.sim.body.root_linear_velocity = Vec3(0.1, 0.0, -0.7);
    const ReactionDecision d = check_reactions(f.model, s, f.sim, f.ws, 1.0 / 30.0, f.state);
    benchmark::DoNotOptimize(d.step.flying_foot);
    finish_reaction(f.state);
  }
}
BENCHMARK(BM_ReactionCheckProtectiveStep);

}  // namespace
