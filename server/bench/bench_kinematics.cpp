// Forward kinematics of the whole humanoid and one analytic limb IK (issue 2 goals on this
// machine: FK <= 1 µs, limb IK <= 0.3 µs).
#include <benchmark/benchmark.h>

#include <random>

#include "core/kinematics/limb_ik.hpp"

using namespace kinedyn;

namespace {

const Model& humanoid() {
  static const Model m = default_humanoid();
  return m;
}

BodyState varied_state(const Model& m) {
  BodyState s = BodyState::standing(m);
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(0.2, 0.8);
  for (int i = 0; i < m.dof_count(); ++i) {
    s.q[i] = m.dofs[i].lower + (m.dofs[i].upper - m.dofs[i].lower) * u(rng);
    s.qd[i] = u(rng);
  }
  return s;
}

void BM_ForwardKinematicsPositions(benchmark::State& st) {
  const Model& m = humanoid();
  const BodyState s = varied_state(m);
  Kinematics k(m);
  for (auto _ : st) {
    forward_kinematics(m, s, k);
    benchmark::DoNotOptimize(k.body_com);
  }
}
BENCHMARK(BM_ForwardKinematicsPositions);

void BM_ForwardKinematicsFull(benchmark::State& st) {
  const Model& m = humanoid();
  const BodyState s = varied_state(m);
  const BodyAcceleration a = BodyAcceleration::zero(m);
  Kinematics k(m);
  for (auto _ : st) {
    forward_kinematics(m, s, k);
    forward_velocities(m, s, k);
    forward_accelerations(m, s, a, k);
    benchmark::DoNotOptimize(k.linear_acceleration.back());
  }
}
BENCHMARK(BM_ForwardKinematicsFull);

void BM_LimbIk(benchmark::State& st) {
  const Model& m = humanoid();
  BodyState s = varied_state(m);
  s.q[m.find_dof("r_knee_x")] = 0.8;
  Kinematics k(m);
  forward_kinematics(m, s, k);
  const Limb& l = m.limb(LimbId::RightLeg);
  LimbTarget t{k.origin[l.segments[2]], k.rotation[l.segments[2]],
               limb_swivel(m, LimbId::RightLeg, k)};
  const Mat3 base_r = k.rotation[l.base_segment];
  const Vec3 base_p = k.origin[l.base_segment];
  for (auto _ : st) {
    LimbIkResult r = solve_limb_ik(m, LimbId::RightLeg, base_r, base_p, t);
    benchmark::DoNotOptimize(r);
  }
}
BENCHMARK(BM_LimbIk);

void BM_LimbIkAcceleration(benchmark::State& st) {
  const Model& m = humanoid();
  BodyState s = varied_state(m);
  s.q[m.find_dof("r_knee_x")] = 0.8;
  Kinematics k(m);
  forward_kinematics(m, s, k);
  forward_velocities(m, s, k);
  forward_accelerations(m, s, BodyAcceleration::zero(m), k);
  std::array<double, 7> qdd{};
  for (auto _ : st) {
    bool ok = limb_ik_acceleration(m, LimbId::RightLeg, s, k, Vec3(0.1, 0, 0), Vec3(0.0), 0.0, qdd);
    benchmark::DoNotOptimize(ok);
    benchmark::DoNotOptimize(qdd);
  }
}
BENCHMARK(BM_LimbIkAcceleration);

}  // namespace
