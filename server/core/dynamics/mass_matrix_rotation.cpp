#include "core/dynamics/mass_matrix_rotation.hpp"

#include "core/dynamics/generalized_coordinates.hpp"

namespace kinedyn {

namespace {

using M3 = Eigen::Matrix3d;

M3 to_eigen(const Mat3& R) {
  M3 m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m(r, c) = R[c][r];  // glm is column-major: R[column][row]
  return m;
}

}  // namespace

void rotate_mass_matrix(const Eigen::MatrixXd& H, const Mat3& rotation, Eigen::MatrixXd& out) {
  const Eigen::Index nv = H.rows(), n = nv - kRootDofs;
  if (out.rows() != nv || out.cols() != nv) out.resize(nv, nv);
  const M3 R = to_eigen(rotation);
  // Joints × joints: unchanged.
  out.bottomRightCorner(n, n) = H.bottomRightCorner(n, n);
  // Root × joints: each joint's column of linear and angular momentum turns with the figure.
  out.block(0, kRootDofs, 3, n).noalias() = R * H.block(0, kRootDofs, 3, n);
  out.block(3, kRootDofs, 3, n).noalias() = R * H.block(3, kRootDofs, 3, n);
  out.block(kRootDofs, 0, n, kRootDofs) = out.block(0, kRootDofs, kRootDofs, n).transpose();
  // Root × root: R A Rᵀ per 3 × 3 block; the lower triangle computed, the upper its mirror.
  const M3 lin = R * H.block<3, 3>(0, 0) * R.transpose();
  const M3 ang = R * H.block<3, 3>(3, 3) * R.transpose();
  const M3 cross = R * H.block<3, 3>(3, 0) * R.transpose();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c <= r; ++c) {
      out(r, c) = out(c, r) = lin(r, c);
      out(3 + r, 3 + c) = out(3 + c, 3 + r) = ang(r, c);
    }
  out.block<3, 3>(3, 0) = cross;
  out.block<3, 3>(0, 3) = cross.transpose();
}

}  // namespace kinedyn
