// rotate_mass_matrix: the floating-base H of a figure turned about the vertical and moved is
// B H Bᵀ (mass_matrix_rotation.hpp) — checked against mass_matrix of the turned state itself,
// with and without carried loads, and for arbitrary rotations (the formula holds for any R).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/dynamics/mass_matrix.hpp"
#include "core/dynamics/mass_matrix_rotation.hpp"
#include "core/math/rotation.hpp"
#include "test_helpers.hpp"

using namespace kinedyn;

namespace {

const Model& M() { return test::humanoid(); }

// The same state turned by q about the world origin and moved by t.
BodyState turned(const BodyState& s, const Quat& q, const Vec3& t) {
  BodyState w = s;
  const Mat3 R = to_mat3(q);
  w.root_position = R * s.root_position + t;
  w.root_orientation = glm::normalize(q * s.root_orientation);
  w.root_linear_velocity = R * s.root_linear_velocity;
  w.root_angular_velocity = R * s.root_angular_velocity;
  return w;
}

TEST(MassMatrixRotation, IsTheMassMatrixOfTheTurnedState) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  BodyLoads loads(M());
  loads.add_load(M(), Load{M().find_segment("r_hand"), 7.5, Vec3(0.0, -0.08, 0.0)});
  DynamicsWorkspace local(M()), world(M());
  Eigen::MatrixXd rotated;
  for (int trial = 0; trial < 12; ++trial) {
    const BodyState s = test::random_state(M(), rng);
    // Yaw only (a world placement) for the first half, any rotation for the rest.
    const Quat q = trial < 6 ? Quat(std::cos(3.0 * u(rng)), 0.0, std::sin(3.0 * u(rng)), 0.0)
                             : glm::normalize(Quat(u(rng), u(rng), u(rng), u(rng)));
    const Quat qn = glm::normalize(q);
    const BodyState w = turned(s, qn, Vec3(40.0 * u(rng), 0.0, 40.0 * u(rng)));
    const BodyLoads* l = trial % 2 ? &loads : nullptr;
    const Eigen::MatrixXd& H = mass_matrix(M(), s, l, Base::Floating, local);
    rotate_mass_matrix(H, to_mat3(qn), rotated);
    const Eigen::MatrixXd& expected = mass_matrix(M(), w, l, Base::Floating, world);
    ASSERT_EQ(rotated.rows(), expected.rows());
    const double scale = expected.cwiseAbs().maxCoeff();
    EXPECT_LT((rotated - expected).cwiseAbs().maxCoeff(), 1e-12 * scale) << "trial " << trial;
    EXPECT_TRUE(rotated == rotated.transpose());  // exactly symmetric
    // The joint block does not turn: bit for bit the original.
    const int n = M().dof_count();
    EXPECT_TRUE(rotated.bottomRightCorner(n, n) == H.bottomRightCorner(n, n));
    // Not the identity map: the root blocks did change.
    if (trial < 6) {
      EXPECT_GT((rotated - H).cwiseAbs().maxCoeff(), 1e-3 * scale);
    }
  }
}

}  // namespace
