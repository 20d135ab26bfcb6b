// Dynamics of the default humanoid (18 segments, 39 DOFs): inverse dynamics (eq. 2.8),
// mass matrix (eq. 2.10), bias terms, a controller-sized submatrix of H, the ZMP with its
// derivatives (eqs. 2.11–2.14) and the whole balance evaluation (2.3.3).  `make bench-compare`
// (tools/bench_compare.py) times Pinocchio's rnea and crba on the exported URDF beside these.
#include <benchmark/benchmark.h>

#include <random>

#include "core/dynamics/balance.hpp"
#include "core/dynamics/inverse_dynamics.hpp"
#include "core/dynamics/mass_matrix.hpp"
#include "core/kinematics/kinematics_cache.hpp"

using namespace kinedyn;

namespace {

const Model& humanoid() {
  static const Model m = default_humanoid();
  return m;
}

struct Inputs {
  BodyState state;
  BodyAcceleration acc;
};

Inputs varied(const Model& m) {
  Inputs in{BodyState::standing(m), BodyAcceleration::zero(m)};
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(0.2, 0.8), w(-1.0, 1.0);
  for (int i = 0; i < m.dof_count(); ++i) {
    in.state.q[i] = m.dofs[i].lower + (m.dofs[i].upper - m.dofs[i].lower) * u(rng);
    in.state.qd[i] = w(rng);
    in.acc.qdd[i] = 3.0 * w(rng);
  }
  in.state.root_orientation = glm::normalize(Quat(1.0, 0.1, 0.2, -0.1));
  in.state.root_linear_velocity = Vec3(0.3, -0.1, 0.5);
  in.state.root_angular_velocity = Vec3(0.2, 0.4, -0.3);
  in.acc.root_linear = Vec3(0.5, 0.2, -1.0);
  in.acc.root_angular = Vec3(-0.4, 0.1, 0.7);
  return in;
}

void BM_InverseDynamics(benchmark::State& st, Base base) {
  const Model& m = humanoid();
  const Inputs in = varied(m);
  DynamicsWorkspace ws(m);
  for (auto _ : st) {
    forget_kinematics(ws.kin);  // the whole algorithm, forward kinematics included
    benchmark::DoNotOptimize(inverse_dynamics(m, in.state, in.acc, nullptr, base, ws).data());
  }
}
BENCHMARK_CAPTURE(BM_InverseDynamics, floating, Base::Floating);
BENCHMARK_CAPTURE(BM_InverseDynamics, fixed, Base::Fixed);

void BM_InverseDynamicsWithLoads(benchmark::State& st) {
  const Model& m = humanoid();
  const Inputs in = varied(m);
  DynamicsWorkspace ws(m);
  BodyLoads loads(m);
  loads.add_load(m, Load{m.find_segment("r_hand"), 5.0, Vec3(0.0, -0.08, 0.0)});
  loads.add_force(m, ExternalForce{m.find_segment("chest"), Vec3(0.0, 1.3, 0.1), Vec3(0, 0, 40)});
  for (auto _ : st) {
    forget_kinematics(ws.kin);
    benchmark::DoNotOptimize(
        inverse_dynamics(m, in.state, in.acc, &loads, Base::Floating, ws).data());
  }
}
BENCHMARK(BM_InverseDynamicsWithLoads);

void BM_MassMatrix(benchmark::State& st, Base base) {
  const Model& m = humanoid();
  const Inputs in = varied(m);
  DynamicsWorkspace ws(m);
  for (auto _ : st) {
    forget_kinematics(ws.kin);
    benchmark::DoNotOptimize(mass_matrix(m, in.state, nullptr, base, ws).data());
  }
}
BENCHMARK_CAPTURE(BM_MassMatrix, floating, Base::Floating);
BENCHMARK_CAPTURE(BM_MassMatrix, fixed, Base::Fixed);

void BM_BiasTerms(benchmark::State& st) {
  const Model& m = humanoid();
  const Inputs in = varied(m);
  DynamicsWorkspace ws(m);
  for (auto _ : st) {
    forget_kinematics(ws.kin);
    bias_terms(m, in.state, nullptr, Base::Floating, ws);
    benchmark::DoNotOptimize(ws.gravity.data());
  }
}
BENCHMARK(BM_BiasTerms);

// The controller's kind of query: a leg's hip rows × the arm, back and pelvis columns.
void BM_MassMatrixBlockHipByArmBackPelvis(benchmark::State& st) {
  const Model& m = humanoid();
  const Inputs in = varied(m);
  DynamicsWorkspace ws(m);
  const Limb& leg = m.limb(LimbId::RightLeg);
  const int rows[3] = {velocity_index(leg.dofs[0]), velocity_index(leg.dofs[1]),
                       velocity_index(leg.dofs[2])};
  std::vector<int> cols;
  for (int d : m.limb(LimbId::RightArm).dofs) cols.push_back(velocity_index(d));
  for (int d : m.back_dofs) cols.push_back(velocity_index(d));
  for (int c = 3; c < 6; ++c) cols.push_back(c);
  Eigen::MatrixXd out(3, cols.size());
  for (auto _ : st) {
    forget_kinematics(ws.kin);
    prepare_mass_matrix(m, in.state, nullptr, ws);
    mass_matrix_block(ws, rows, cols, out);
    benchmark::DoNotOptimize(out.data());
  }
}
BENCHMARK(BM_MassMatrixBlockHipByArmBackPelvis);

void BM_ZmpWithDerivatives(benchmark::State& st) {
  const Model& m = humanoid();
  const Inputs in = varied(m);
  DynamicsWorkspace ws(m);
  for (auto _ : st) {
    forget_kinematics(ws.kin);
    const Zmp z = zmp_derivatives(m, in.state, in.acc, nullptr, ZmpModel::PointMass, ws);
    benchmark::DoNotOptimize(z.point);
    benchmark::DoNotOptimize(ws.zmp_jacobian.data());
  }
}
BENCHMARK(BM_ZmpWithDerivatives);

void BM_Zmp(benchmark::State& st) {
  const Model& m = humanoid();
  const Inputs in = varied(m);
  DynamicsWorkspace ws(m);
  for (auto _ : st) {
    forget_kinematics(ws.kin);
    benchmark::DoNotOptimize(
        zero_moment_point(m, in.state, in.acc, nullptr, ZmpModel::PointMass, ws).point);
  }
}
BENCHMARK(BM_Zmp);

void BM_BalanceStanding(benchmark::State& st) {
  const Model& m = humanoid();
  Inputs in = varied(m);
  const BodyState standing = BodyState::standing(m);
  DynamicsWorkspace ws(m);
  for (auto _ : st) {
    forget_kinematics(ws.kin);
    const Balance b = evaluate_balance(m, standing, in.acc, nullptr, BalanceOptions{}, ws);
    benchmark::DoNotOptimize(b.tipping_acceleration);
  }
}
BENCHMARK(BM_BalanceStanding);

}  // namespace
