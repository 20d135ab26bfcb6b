// Inverse dynamics (eq. 2.8) and the mass matrix (eq. 2.10): the two algorithms against each
// other (τ = H θ̈ + C + G + F), H against the kinetic energy computed straight from FK
// velocities, a carried load against the equivalent external force, static weight, the fixed
// base against the floating one, submatrix access, the double-support split, bad input.
// (Pinocchio is the external reference: tests/python/test_dynamics_pinocchio.py.)
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <array>
#include <cmath>

#include "core/common/error.hpp"
#include "core/dynamics/composite_inertia.hpp"
#include "core/dynamics/double_support.hpp"
#include "core/dynamics/flat_coordinates.hpp"
#include "core/dynamics/inverse_dynamics.hpp"
#include "core/dynamics/mass_matrix.hpp"
#include "core/dynamics/support_polygon.hpp"
#include "test_helpers.hpp"

using namespace kinedyn;

namespace {

BodyAcceleration random_acceleration(const Model& m, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  BodyAcceleration a = BodyAcceleration::zero(m);
  for (int i = 0; i < m.dof_count(); ++i) a.qdd[i] = u(rng);
  a.root_linear = Vec3(u(rng), u(rng), u(rng));
  a.root_angular = Vec3(u(rng), u(rng), u(rng));
  return a;
}

Eigen::VectorXd generalized(const Vec3& lin, const Vec3& ang, const Eigen::VectorXd& joints) {
  Eigen::VectorXd v(kRootDofs + joints.size());
  v << lin.x, lin.y, lin.z, ang.x, ang.y, ang.z, joints;
  return v;
}

Eigen::VectorXd velocity_of(const BodyState& s) {
  return generalized(s.root_linear_velocity, s.root_angular_velocity, s.qd);
}

Eigen::VectorXd acceleration_of(const BodyAcceleration& a) {
  return generalized(a.root_linear, a.root_angular, a.qdd);
}

double rel_err(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).cwiseAbs().maxCoeff() / std::max(1.0, b.cwiseAbs().maxCoeff());
}

BodyLoads some_loads(const Model& m) {
  BodyLoads l(m);
  l.add_load(m, Load{m.find_segment("r_hand"), 5.0, Vec3(0.0, -0.08, 0.02)});
  l.add_load(m, Load{m.find_segment("chest"), 2.5, Vec3(0.0, 0.1, -0.15)});
  return l;
}

}  // namespace

TEST(InverseDynamics, EqualsMassMatrixTimesAccelerationPlusBiasTerms) {
  const Model& m = test::humanoid();
  DynamicsWorkspace ws(m);
  std::mt19937 rng(11);
  BodyLoads loads = some_loads(m);
  double worst = 0.0;
  for (int trial = 0; trial < 50; ++trial) {
    const BodyState s = test::random_state(m, rng);
    const BodyAcceleration a = random_acceleration(m, rng);
    loads.clear_forces();
    loads.add_force(
        m, ExternalForce{m.find_segment("l_forearm"), s.root_position + Vec3(0.3, 0.4, 0.1),
                         Vec3(20.0, -5.0, 40.0), Vec3(1.0, 0.0, -2.0)});
    const Eigen::VectorXd tau = inverse_dynamics(m, s, a, &loads, Base::Floating, ws);
    const Eigen::MatrixXd H = mass_matrix(m, s, &loads, Base::Floating, ws);
    bias_terms(m, s, &loads, Base::Floating, ws);
    const Eigen::VectorXd rebuilt = H * acceleration_of(a) + ws.coriolis + ws.gravity + ws.external;
    worst = std::max(worst, rel_err(rebuilt, tau));
  }
  EXPECT_LT(worst, 1e-12);
}

TEST(MassMatrix, KineticEnergyFromForwardKinematicsVelocities) {
  // ½ vᵀ H v against Σ ½ m |v_c|² + ½ ωᵀ I ω summed over the segments from FK: an independent
  // route to H (no Newton–Euler, no composite bodies).
  const Model& m = test::humanoid();
  DynamicsWorkspace ws(m);
  std::mt19937 rng(5);
  for (int trial = 0; trial < 20; ++trial) {
    const BodyState s = test::random_state(m, rng);
    const Eigen::MatrixXd H = mass_matrix(m, s, nullptr, Base::Floating, ws);
    Kinematics k(m);
    forward_kinematics(m, s, k);
    forward_velocities(m, s, k);
    double energy = 0.0;
    for (int i = 0; i < m.segment_count(); ++i) {
      const MassProperties& b = m.segments[i].body;
      const Vec3 c = world_point(k, i, b.com);
      const Vec3 vc = point_velocity(k, i, c);
      const Vec3 w = glm::transpose(k.rotation[i]) * k.angular_velocity[i];  // segment frame
      energy += 0.5 * b.mass * glm::dot(vc, vc) + 0.5 * glm::dot(w, b.inertia * w);
    }
    const Eigen::VectorXd v = velocity_of(s);
    EXPECT_NEAR(0.5 * v.dot(H * v) / energy, 1.0, 1e-12);
    EXPECT_LT(rel_err(H, H.transpose()), 1e-15);
    EXPECT_EQ(Eigen::LLT<Eigen::MatrixXd>(H).info(), Eigen::Success);  // positive definite
  }
}

TEST(MassMatrix, BlocksAndEntriesMatchTheFullMatrix) {
  const Model& m = test::humanoid();
  DynamicsWorkspace ws(m);
  std::mt19937 rng(3);
  const BodyState s = test::random_state(m, rng);
  const Eigen::MatrixXd H = mass_matrix(m, s, nullptr, Base::Floating, ws);
  DynamicsWorkspace ws2(m);
  prepare_mass_matrix(m, s, nullptr, ws2);  // entries without the full matrix
  // Rows of the right hip (a composite joint of the leg) × columns of the left arm, the back
  // and the pelvis rotation: the controller's kind of submatrix.
  const Limb& leg = m.limb(LimbId::RightLeg);
  const std::array<int, 3> rows{velocity_index(leg.dofs[0]), velocity_index(leg.dofs[1]),
                                velocity_index(leg.dofs[2])};
  std::vector<int> cols;
  for (int d : m.limb(LimbId::LeftArm).dofs) cols.push_back(velocity_index(d));
  for (int d : m.back_dofs) cols.push_back(velocity_index(d));
  for (int c = 3; c < 6; ++c) cols.push_back(c);
  Eigen::MatrixXd block(rows.size(), cols.size());
  mass_matrix_block(ws2, rows, cols, block);
  for (size_t r = 0; r < rows.size(); ++r)
    for (size_t c = 0; c < cols.size(); ++c) EXPECT_DOUBLE_EQ(block(r, c), H(rows[r], cols[c]));
  // A leg DOF against an arm or back DOF: different branches, structurally zero; against the
  // pelvis rotation (which moves everything): not.
  EXPECT_EQ(block(0, 0), 0.0);
  EXPECT_EQ(block(0, 7), 0.0);
  EXPECT_GT(std::abs(block(0, 10)) + std::abs(block(0, 11)) + std::abs(block(0, 12)), 0.1);
}

TEST(MassMatrix, FixedBaseIsTheJointBlockOfTheFloatingBase) {
  const Model& m = test::humanoid();
  DynamicsWorkspace ws(m);
  std::mt19937 rng(9);
  BodyState s = test::random_state(m, rng);
  const Eigen::MatrixXd Hf = mass_matrix(m, s, nullptr, Base::Floating, ws);
  const Eigen::MatrixXd Hx = mass_matrix(m, s, nullptr, Base::Fixed, ws);
  const int n = m.dof_count();
  EXPECT_LT(rel_err(Hx.bottomRightCorner(n, n), Hf.bottomRightCorner(n, n)), 1e-15);
  EXPECT_EQ(Hx.topRows(kRootDofs).cwiseAbs().maxCoeff(), 0.0);

  // Fixed-base τ: the floating-base τ with the root at rest.
  const BodyAcceleration a = random_acceleration(m, rng);
  const Eigen::VectorXd tx = inverse_dynamics(m, s, a, nullptr, Base::Fixed, ws);
  BodyState rest = s;
  rest.root_linear_velocity = rest.root_angular_velocity = Vec3(0.0);
  BodyAcceleration ar = a;
  ar.root_linear = ar.root_angular = Vec3(0.0);
  const Eigen::VectorXd tf = inverse_dynamics(m, rest, ar, nullptr, Base::Floating, ws);
  EXPECT_LT(rel_err(tx, tf), 1e-15);
}

TEST(InverseDynamics, StandingStillTheWorldCarriesTheWeight) {
  const Model& m = test::humanoid();
  DynamicsWorkspace ws(m);
  BodyState s = BodyState::standing(m);
  s.q[m.find_dof("r_shoulder_z")] = -0.5;  // both arms raised sideways, mirror images
  s.q[m.find_dof("l_shoulder_z")] = 0.5;
  const Eigen::VectorXd tau =
      inverse_dynamics(m, s, BodyAcceleration::zero(m), nullptr, Base::Floating, ws);
  EXPECT_NEAR(tau[0], 0.0, 1e-9);
  EXPECT_NEAR(tau[1], 70.0 * 9.81, 1e-9);  // upward force at the pelvis = the weight
  EXPECT_NEAR(tau[2], 0.0, 1e-9);
  // Moment about the pelvis origin = (c - o0) × W: the weight acts at the centre of mass.
  const Vec3 c = ws.kin.body_com - s.root_position;
  const Vec3 moment = glm::cross(c, Vec3(0.0, 70.0 * 9.81, 0.0));
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(tau[3 + i], moment[i], 1e-9);
  // Holding the arms up takes shoulder torque, mirrored left and right.
  const double r = tau[velocity_index(m.find_dof("r_shoulder_z"))];
  const double l = tau[velocity_index(m.find_dof("l_shoulder_z"))];
  EXPECT_GT(std::abs(r), 0.1);
  EXPECT_NEAR(r, -l, 1e-9);
}

TEST(InverseDynamics, CarriedLoadEqualsItsInertialAndGravityForce) {
  // A 5 kg mass held in the right hand is the same as an external force -m (a_p - g) at its
  // position (a_p the acceleration of that point of the hand).
  const Model& m = test::humanoid();
  DynamicsWorkspace ws(m);
  std::mt19937 rng(21);
  const int hand = m.find_segment("r_hand");
  const Vec3 local(0.01, -0.09, 0.03);
  for (int trial = 0; trial < 10; ++trial) {
    const BodyState s = test::random_state(m, rng);
    const BodyAcceleration a = random_acceleration(m, rng);
    BodyLoads carried(m);
    carried.add_load(m, Load{hand, 5.0, local});
    const Eigen::VectorXd with_load = inverse_dynamics(m, s, a, &carried, Base::Floating, ws);
    inverse_dynamics(m, s, a, nullptr, Base::Floating, ws);
    const Vec3 p = world_point(ws.kin, hand, local);
    BodyLoads pushed(m);
    pushed.add_force(
        m, ExternalForce{hand, p, -5.0 * (point_acceleration(ws.kin, hand, p) - kGravity)});
    const Eigen::VectorXd with_force = inverse_dynamics(m, s, a, &pushed, Base::Floating, ws);
    EXPECT_LT(rel_err(with_load, with_force), 1e-12);
    // Loads are per character: the model is untouched.
    EXPECT_DOUBLE_EQ(m.segments[hand].body.mass, BodyLoads(m).effective[hand].mass);
  }
}

TEST(InverseDynamics, ExternalForceOnlyLoadsTheJointsAboveIt) {
  const Model& m = test::humanoid();
  DynamicsWorkspace ws(m);
  const BodyState s = BodyState::standing(m);
  const int hand = m.find_segment("l_hand");
  Kinematics k(m);
  forward_kinematics(m, s, k);
  BodyLoads push(m);
  push.add_force(m, ExternalForce{hand, k.origin[hand], Vec3(0.0, 0.0, 10.0)});
  bias_terms(m, s, &push, Base::Floating, ws);
  // A forward push at the wrist: F = -Jᵀ f; the left shoulder's x-axis (flexion) reacts with
  // the push times the arm's length, the right arm and the legs not at all.
  const int lx = velocity_index(m.find_dof("l_shoulder_x"));
  const double arm = k.origin[m.find_segment("l_upper_arm")].y - k.origin[hand].y;
  EXPECT_NEAR(ws.external[lx], 10.0 * arm, 1e-9);
  for (int d : m.limb(LimbId::RightArm).dofs) EXPECT_EQ(ws.external[velocity_index(d)], 0.0);
  for (int d : m.limb(LimbId::RightLeg).dofs) EXPECT_EQ(ws.external[velocity_index(d)], 0.0);
  EXPECT_NEAR(ws.external[2], -10.0, 1e-12);          // the root would have to hold it back
  EXPECT_EQ(ws.coriolis.cwiseAbs().maxCoeff(), 0.0);  // at rest
}

TEST(DoubleSupport, FeetCarryTheRootWrenchAndOnlyLegTorquesChange) {
  const Model& m = test::humanoid();
  DynamicsWorkspace ws(m);
  BodyState s = BodyState::standing(m);
  s.q[m.find_dof("waist_x")] = 0.2;  // lean forward a little, arms forward
  s.q[m.find_dof("r_shoulder_x")] = -0.6;
  s.qd.setConstant(0.3);
  BodyAcceleration a = BodyAcceleration::zero(m);
  a.qdd[m.find_dof("l_elbow_x")] = -2.0;
  const Eigen::VectorXd tau = inverse_dynamics(m, s, a, nullptr, Base::Floating, ws);
  const SupportPolygon poly = support_polygon(m, 0.005, ws);
  ASSERT_EQ(poly.contact_count, 12);
  // ZMP of this pose from the root wrench: where the wrench's horizontal moment vanishes.
  const Vec3 f(tau[0], tau[1], tau[2]), n(tau[3], tau[4], tau[5]);
  const Vec3 o = s.root_position;
  const glm::dvec2 zmp(o.x + (n.z - o.y * f.x) / f.y, o.z - (n.x + o.y * f.z) / f.y);
  const SupportWeights w = support_weights(m, ws, poly.contact_count, zmp);
  EXPECT_TRUE(w.right_touching && w.left_touching);
  EXPECT_NEAR(w.right + w.left, 1.0, 1e-15);
  const Eigen::VectorXd supported = double_support_torques(m, w, ws);
  EXPECT_LT(supported.head(kRootDofs).cwiseAbs().maxCoeff(), 1e-12);
  for (int d : m.limb(LimbId::RightArm).dofs)
    EXPECT_EQ(supported[velocity_index(d)], tau[velocity_index(d)]);
  for (int d : m.back_dofs) EXPECT_EQ(supported[velocity_index(d)], tau[velocity_index(d)]);

  // Independent route: the same ground reactions as external forces on the feet, each foot's
  // share of the force at its contact centre plus its share of the moment those leave.
  BodyLoads ground(m);
  const int feet[2] = {m.limb(LimbId::RightLeg).segments[2], m.limb(LimbId::LeftLeg).segments[2]};
  const double share[2] = {w.right, w.left};
  const Vec3 centre[2] = {Vec3(w.right_center.x, 0.0, w.right_center.y),
                          Vec3(w.left_center.x, 0.0, w.left_center.y)};
  const Vec3 residual =
      n - glm::cross(centre[0] - o, share[0] * f) - glm::cross(centre[1] - o, share[1] * f);
  for (int i = 0; i < 2; ++i)
    ground.add_force(m, ExternalForce{feet[i], centre[i], share[i] * f, share[i] * residual});
  const Eigen::VectorXd via_forces = inverse_dynamics(m, s, a, &ground, Base::Floating, ws);
  EXPECT_LT(rel_err(via_forces, supported), 1e-12);
}

TEST(DoubleSupport, SymmetricStanceSplitsEvenlyAndOneFootCarriesAll) {
  const Model& m = test::humanoid();
  DynamicsWorkspace ws(m);
  BodyState s = BodyState::standing(m);
  inverse_dynamics(m, s, BodyAcceleration::zero(m), nullptr, Base::Floating, ws);
  SupportPolygon poly = support_polygon(m, 0.005, ws);
  const glm::dvec2 com(ws.kin.body_com.x, ws.kin.body_com.z);
  SupportWeights w = support_weights(m, ws, poly.contact_count, com);
  EXPECT_NEAR(w.right, 0.5, 1e-9);
  EXPECT_NEAR(w.left, 0.5, 1e-9);
  const Eigen::VectorXd even = double_support_torques(m, w, ws);
  EXPECT_NEAR(even[velocity_index(m.find_dof("r_knee_x"))],
              even[velocity_index(m.find_dof("l_knee_x"))], 1e-9);

  s.q[m.find_dof("l_hip_x")] = -0.5;  // left foot lifted off the ground
  inverse_dynamics(m, s, BodyAcceleration::zero(m), nullptr, Base::Floating, ws);
  poly = support_polygon(m, 0.005, ws);
  w = support_weights(m, ws, poly.contact_count, com);
  EXPECT_TRUE(w.right_touching);
  EXPECT_FALSE(w.left_touching);
  EXPECT_EQ(w.right, 1.0);
  EXPECT_EQ(w.left, 0.0);
  const Eigen::VectorXd single = double_support_torques(m, w, ws);
  for (int d : m.limb(LimbId::LeftLeg).dofs)
    EXPECT_EQ(single[velocity_index(d)], ws.tau[velocity_index(d)]);

  SupportWeights bad;
  bad.right = 0.8, bad.left = 0.7;
  EXPECT_THROW(double_support_torques(m, bad, ws), Error);
}

TEST(DynamicsInput, BadValuesAreClearErrorsNotNaNs) {
  const Model& m = test::humanoid();
  DynamicsWorkspace ws(m);
  const BodyAcceleration a = BodyAcceleration::zero(m);
  auto message = [&](const BodyState& s, const BodyAcceleration& acc) -> std::string {
    try {
      inverse_dynamics(m, s, acc, nullptr, Base::Floating, ws);
    } catch (const Error& e) {
      return e.what();
    }
    return "no error";
  };
  BodyState s = BodyState::standing(m);
  s.q[12] = std::nan("");
  EXPECT_EQ(message(s, a), "state.q[12] (r_elbow_x) is NaN");
  s = BodyState::standing(m);
  s.qd[0] = INFINITY;
  EXPECT_EQ(message(s, a), "state.qd[0] (waist_z) is +Inf");
  s = BodyState::standing(m);
  s.q.resize(38);
  s.q.setZero();
  EXPECT_EQ(message(s, a), "state.q: 38 entries, but model 'humanoid' has 39 DOFs");
  s = BodyState::standing(m);
  s.root_orientation = Quat(0.5, 0.0, 0.0, 0.0);
  EXPECT_NE(message(s, a).find("not a unit quaternion"), std::string::npos);
  s = BodyState::standing(m);
  s.root_angular_velocity.y = -INFINITY;
  EXPECT_EQ(message(s, a), "state.root_angular_velocity[1] is -Inf");
  BodyAcceleration bad = a;
  bad.root_linear.z = std::nan("");
  EXPECT_EQ(message(BodyState::standing(m), bad), "acceleration.root_linear[2] is NaN");
  bad = a;
  bad.qdd.resize(40);
  EXPECT_NE(message(BodyState::standing(m), bad).find("acceleration.qdd: 40 entries"),
            std::string::npos);
  // Huge but finite inputs that overflow are reported, not returned as Inf.
  s = BodyState::standing(m);
  s.qd.setConstant(1e160);
  EXPECT_NE(message(s, a).find("not finite"), std::string::npos);

  BodyLoads loads(m);
  EXPECT_THROW(loads.add_load(m, Load{99, 1.0, Vec3(0.0)}), Error);
  EXPECT_THROW(loads.add_load(m, Load{3, -1.0, Vec3(0.0)}), Error);
  EXPECT_THROW(loads.add_force(m, ExternalForce{3, Vec3(0.0), Vec3(std::nan(""), 0, 0)}), Error);
}

TEST(DynamicsInput, FlatVectorsPickTheBaseFromTheSize) {
  const Model& m = test::humanoid();
  DynamicsWorkspace ws(m);
  const int n = m.dof_count();
  Eigen::VectorXd q = Eigen::VectorXd::Zero(n);
  EXPECT_EQ(stage_flat_state(m, q, nullptr, nullptr, ws), Base::Fixed);
  EXPECT_DOUBLE_EQ(ws.state.root_position.y, m.standing_root_height);
  Eigen::VectorXd qf = Eigen::VectorXd::Zero(7 + n);
  qf[3] = 1.0;
  Eigen::VectorXd v = Eigen::VectorXd::Zero(6 + n);
  v[4] = 2.0;
  EXPECT_EQ(stage_flat_state(m, qf, nullptr, nullptr, ws), Base::Floating);
  const VectorRef vr(v);
  stage_flat_state(m, qf, &vr, nullptr, ws);
  EXPECT_EQ(ws.state.root_angular_velocity.y, 2.0);
  auto message = [&](const Eigen::VectorXd& qq, const Eigen::VectorXd* vv) -> std::string {
    try {
      const VectorRef r(vv ? *vv : qq);
      stage_flat_state(m, qq, vv ? &r : nullptr, nullptr, ws);
    } catch (const Error& e) {
      return e.what();
    }
    return "no error";
  };
  EXPECT_EQ(message(Eigen::VectorXd::Zero(40), nullptr),
            "q has 40 entries: expected 39 (fixed base: the joint angles) or 46 (floating base: "
            "position, quaternion w x y z, joint angles)");
  EXPECT_EQ(message(qf, &q), "v has 39 entries: expected 45 for a floating base");
  Eigen::VectorXd qn = qf;
  qn[3] = 0.0;
  EXPECT_NE(message(qn, nullptr).find("has norm 0"), std::string::npos);
  qn = qf;
  qn[10] = std::nan("");
  EXPECT_EQ(message(qn, nullptr), "q[10] is NaN");
  Model smaller = m;
  smaller.dofs.pop_back();
  EXPECT_THROW(inverse_dynamics(smaller, BodyState::standing(m), BodyAcceleration::zero(m), nullptr,
                                Base::Floating, ws),
               Error);
}

TEST(InverseDynamics, ReusedWorkspaceSeesALoadAttachedBetweenCallsOnTheSamePose) {
  // The segment inertias are kept between calls on the same positions (update_segment_inertias);
  // a load attached to the same BodyLoads in between must still count.
  const Model& m = test::humanoid();
  std::mt19937 rng(23);
  const BodyState s = test::random_state(m, rng);
  const BodyAcceleration a = random_acceleration(m, rng);
  DynamicsWorkspace reused(m);
  BodyLoads loads(m);
  const Eigen::VectorXd bare = inverse_dynamics(m, s, a, &loads, Base::Floating, reused);
  loads.add_load(m, Load{m.find_segment("l_hand"), 4.0, Vec3(0.0, -0.08, 0.0)});
  const Eigen::VectorXd loaded = inverse_dynamics(m, s, a, &loads, Base::Floating, reused);
  DynamicsWorkspace fresh(m);
  const Eigen::VectorXd expected = inverse_dynamics(m, s, a, &loads, Base::Floating, fresh);
  EXPECT_EQ(loaded, expected);  // bitwise: the same computation
  EXPECT_GT((loaded - bare).norm(), 1.0);
  loads.clear_loads(m);
  EXPECT_EQ(inverse_dynamics(m, s, a, &loads, Base::Floating, reused), bare);
  EXPECT_EQ(inverse_dynamics(m, s, a, nullptr, Base::Floating, reused), bare);
}
