#pragma once
// The factorization of the floating-base mass matrix H (eq. 2.10) used by the impulse response:
// H = Lᵀ D L with L unit lower triangular, after Featherstone, "Efficient factorization of the
// joint-space inertia matrix for branched kinematic trees" (IJRR 24(6), 2005).
//
// Number the generalized coordinates so that each one's parent λ(k) < k: the root's six form a
// chain 0 ← 1 ← … ← 5, a joint's first DOF hangs from the last DOF of the nearest ancestor
// segment with DOFs (from 5 for the pelvis' children), its next DOFs from the one before.  H(i, k)
// can be nonzero only when one of i, k is an ancestor of the other in this tree (two limbs do not
// share inertia), and factorizing in reverse order along the ancestor chains creates no entry
// outside that pattern.  So the factorization costs Σ_k depth(k)² and a solve Σ_k depth(k) —
// ~10× less than a dense Cholesky for the 45 coordinates of the humanoid — with no fill-in.
// Only the entries on ancestor chains are read: the others are taken as zero (they are).
#include <Eigen/Core>
#include <vector>

#include "core/model/model.hpp"

namespace kinedyn {

struct InertiaFactorization {
  explicit InertiaFactorization(const Model& model);

  std::vector<int> parent;  // λ(k), -1 for coordinate 0
  Eigen::MatrixXd LD;       // D on its diagonal (L is kept in l[] only)
  // L row by row for the solves, contiguous: row k's entries are [row_begin[k], row_begin[k+1])
  // of (ancestor[], l[]), its ancestors from the nearest up; inverse_d = 1 / D.
  std::vector<int> row_begin, ancestor;
  std::vector<double> l, inverse_d;

  /// Factorizes H ((6 + n) × (6 + n), symmetric; its lower triangle is read).  Returns false
  /// when H is not positive definite (a pivot <= 0 or not finite).
  bool factorize(const Eigen::MatrixXd& H);

  /// x ← H⁻¹ x for one vector (after factorize).
  void solve_in_place(Eigen::Ref<Eigen::VectorXd> x) const;
};

}  // namespace kinedyn
